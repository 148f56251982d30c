//! # plasticity
//!
//! Symmetric 2D tensors in Mandel form, the decomposition of any tensor into
//! parts coaxial and non-coaxial with a stress state, and multi-mechanism
//! plastic flow rules — the constitutive side of the noncoax study, usable on
//! its own by a finite-element or material-point code.
//!
//! This crate depends on no DEM crate of the workspace, nor on rayon or faer.
//!
//! Conventions: tension and extension positive; `p = −tr(σ)/2`; Mandel
//! vectors `[A11, A22, √2·A12]`.

pub mod basis;
pub mod tensor;

pub use basis::{BasisError, Components, ISOTROPY_THRESHOLD, StressBasis};
pub use tensor::{Mandel, SQRT_2, Sym2};
