//! # statics
//!
//! Static solves of a stored state's contact network: its elastic tensor,
//! and its response to a small stress increment with contacts that slide
//! and open (the static probes, [`increment`]).
//!
//! The elastic tensor of a stored state by a static solve.
//!
//! With sliding suppressed, the response of a contact network to a small
//! increment of the cell strain is linear: the discs' fluctuating
//! displacements and rotations follow from the tangent stiffness matrix of
//! the network, and the stress increment from them. Condensing the discs'
//! unknowns on the cell strain gives the 3×3 Mandel stiffness
//! `D = K_εε − K_εu·K_uu⁻¹·K_uε` of the state, and its compliance
//! `C = D⁻¹`: the limit of the elastic twin of a stress probe for a
//! vanishing probe, computed in one sparse factorization instead of one
//! dynamic run per direction.
//!
//! The tangent is that of the engine's contact law (`dem_core::law`),
//! linearised at the state:
//! - the normal spring `k_n` and the tangential spring `k_t` with the lever
//!   arms `r − δ/2` of the dynamic law;
//! - the terms of the forces already carried: a loaded contact whose normal
//!   turns turns its normal force `f_n` and its tangential force `f_t` with
//!   it, and its lever arms change with the overlap;
//! - in the stress, the change of the branch vectors and of the cell area.
//!
//! These last terms make the tangent non-symmetric (the tangential force is
//! history, not the gradient of a potential), but only slightly: the sparse
//! Cholesky factorization of its symmetric part checks Hill's criterion of
//! stability (positive second-order work) and, by iterative refinement,
//! solves the whole system; where the criterion fails (a soft mode that the
//! carried forces soften further), or the refinement does not converge, a
//! sparse LU of the whole tangent solves it and the state is flagged. Discs with fewer than two contacts (rattlers, removed repeatedly)
//! carry no stiffness and are left out; the rigid translation of the whole
//! packing, the one remaining zero-stiffness mode, is removed by holding one
//! disc's fluctuation fixed (the result does not depend on which).

mod increment;
mod network;
mod solve;
pub mod spheres;
mod update;

// The networks of the integration tests, for the unit tests too.
#[cfg(test)]
#[allow(dead_code)]
#[path = "../tests/builders.rs"]
mod builders;

pub use increment::{BranchCounts, IncrementOptions, IncrementResponse, Outcome, stress_increment};
pub use network::{Branch, Law, Link, Network, NetworkOptions};
pub use solve::{ElasticTensor, Moduli, elastic_tensor, elastic_tensor_with};
pub use spheres::{SphereElastic, sphere_elastic_tensor};

use thiserror::Error;

/// Why a state has no elastic tensor.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum StaticError {
    /// No disc of the state has two contacts: there is no network.
    #[error("no contact network: {contacts} contacts, every disc a rattler")]
    NoNetwork {
        /// Contacts carrying force.
        contacts: usize,
    },
    /// The law cannot resist tangential displacement (`k_t = 0`), so disc
    /// rotations are free.
    #[error(
        "the contact law has no tangential stiffness (stiffness_ratio = 0): rotations are free"
    )]
    NoTangentialStiffness,
    /// The network has a mechanism or loses stability (the symmetric part of
    /// its tangent is not positive definite).
    #[error("the contact network is not stable: {0}")]
    Unstable(String),
    /// The solution does not satisfy the equations: the network has a
    /// mechanism (a numerically singular tangent).
    #[error(
        "the contact network has a mechanism (its tangent is singular): relative residual {residual:e}"
    )]
    Singular {
        /// `‖K·x − b‖/‖b‖` of the worst right-hand side.
        residual: f64,
    },
    /// The condensed stiffness `D` cannot be inverted.
    #[error("the condensed 3×3 stiffness is singular or not positive (determinant {det:e})")]
    CondensedSingular {
        /// Its determinant.
        det: f64,
    },
    /// A sparse factorization could not be set up.
    #[error("sparse factorization failed: {0}")]
    Factorization(String),
}
