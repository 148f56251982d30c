//! # plasticity
//!
//! One job: the constitutive side of the noncoax study — symmetric 2D
//! tensors in Mandel form, the decomposition of any tensor into parts
//! coaxial (in-plane) and non-coaxial (out-of-plane) with a stress state,
//! and the multi-mechanism plastic flow rules that the study calibrates. A
//! finite-element or material-point code can take this crate alone and
//! evaluate the calibrated rule.
//!
//! It depends on no other crate of the workspace (no DEM, cell, probe or
//! calibration code), nor on rayon or faer: only nalgebra (conversions),
//! thiserror (error types) and, behind the `serde` feature, serde.
//!
//! Conventions (noncoax `docs/conventions.md`): tension and extension
//! positive; `p = −tr(σ)/2`, `s = σ + p·δ`, `q = sqrt(s:s/2)`, `η = q/p`;
//! Mandel vectors `[A11, A22, √2·A12]`; `<x> = max(x, 0)`.
//!
//! - [`tensor`]: [`Sym2`] (tensor components) and [`Mandel`] (Mandel vector),
//!   invariants, direction angles `α`.
//! - [`basis`]: the frame `(d̂, ŝ, q̂)` of a stress ([`StressBasis`]), the split
//!   `A = A_p + A_q`, [`Components`] `(A_d, A_s, A_q)`.
//! - [`tensor3`], [`basis3`]: the same in three dimensions — [`Sym3`] and
//!   [`Mandel6`] (`[A11, A22, A33, √2·A23, √2·A13, √2·A12]`), the principal
//!   frame of a stress ([`StressBasis3`]: `d̂, ŝ`, the Lode direction `ŵ`
//!   and the shears of the three principal planes), its split into coaxial
//!   and non-coaxial parts, with coinciding principal values handled.
//! - [`flow`]: the [`FlowRule`] trait, [`Compliance`], the general
//!   [`MultiMechanism`] rule and the calibrated [`NonCoaxialRule`]
//!   `dε_p = K1·N̂1·<M̂1:dσ> + K2·dσ_q`.
//! - [`flow3`]: the rule in three dimensions, [`SpaceRule`]: coaxial
//!   mechanisms on the principal frame and a 3×3 non-coaxial modulus over
//!   the principal planes.
//! - [`material3`]: the 3D rule as a material model, [`SpaceMaterial`],
//!   driven by strain increments with the consistent tangent of its zone.
//! - [`material`]: the rule as a material model, [`ElastoPlastic`] (an
//!   [`ElasticCompliance`] plus the rule), driven by stress increments or by
//!   strain increments (the stress increment, its [`Zone`] and the
//!   consistent tangent, a [`Stiffness`]), as a finite-element or
//!   material-point code drives it.
//! - [`path`]: a material model integrated along a stress path, with the
//!   parameters of one state or interpolated in `η` between states
//!   ([`path::EtaTable`]).
//! - [`directions`]: the stress-probe direction sets, on `(d̂, ŝ, q̂)` in
//!   the plane and on the principal frame in space ([`SpaceDesign`]).
//! - [`docs`]: the modelling choices (isotropic states, the compliance of a
//!   piecewise-linear rule, increments with `dσ_q < 0`).
//!
//! ```
//! use plasticity::{Components, FlowRule, NonCoaxialRule, StressBasis, Sym2};
//! let sigma = Sym2::new(-0.8, -1.2, 0.1);
//! let basis = StressBasis::of(&sigma)?;
//! // Split a stress increment into its coaxial and non-coaxial parts.
//! let dsigma = Sym2::new(1e-3, -2e-3, 5e-4);
//! let (in_plane, out_of_plane) = basis.split(&dsigma);
//! assert!((in_plane + out_of_plane - dsigma).norm() < 1e-18);
//! // Evaluate a calibrated rule (parameters in the (d̂, ŝ, q̂) frame).
//! let rule = NonCoaxialRule::new(
//!     2.0,
//!     0.5,
//!     Components::new(0.3, 1.0, 0.0),
//!     Components::new(0.1, 0.9, 0.4),
//! )?;
//! let de_p = rule.plastic_strain(&sigma, &dsigma)?;
//! assert!(de_p.is_finite());
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

pub mod basis;
pub mod basis3;
pub mod directions;
pub mod docs;
pub mod flow;
pub mod flow3;
pub mod material;
pub mod material3;
pub mod path;
pub mod tensor;
pub mod tensor3;

pub use basis::{BasisError, Components, ISOTROPY_THRESHOLD, StressBasis};
pub use basis3::{COINCIDENCE_THRESHOLD, Components3, Plane, StressBasis3};
pub use directions::{
    ProbeDirection, SpaceDesign, SpaceDirection, coaxial_sphere, probe_directions, space_directions,
};
pub use flow::{
    Compliance, FlowError, FlowRule, Mechanism, MechanismKind, MultiMechanism, NonCoaxialRule,
    QBranch, Stiffness,
};
pub use flow3::{SpaceMechanism, SpaceRule};
pub use material::{
    Candidate, ElasticCompliance, ElastoPlastic, MaterialError, SINGULAR_CONDITION,
    StrainIncrement, StressUpdate, Zone,
};
pub use material3::{SpaceMaterial, SpaceMaterialError, SpaceUpdate};
pub use tensor::{Mandel, SQRT_2, Sym2, axis_angle_between};
pub use tensor3::{Mandel6, Sym3};
