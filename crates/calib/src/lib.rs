//! # calib
//!
//! One job: turn the probe results of a stored state into the parameters of
//! the double-mechanism flow rule of the source study (`docs/physics.md`),
//! `dε_p = K1·N̂1·<M̂1:dσ> + K2·dσ_q`, with goodness of fit and bootstrap
//! intervals, plus the constant-compliance fits that measure incremental
//! (non-)linearity of the plastic and of the elastic response.
//!
//! It depends on `plasticity` (tensors, the frame `(d̂, ŝ, q̂)`, the rule it
//! fits), faer (least squares), rand/rand_chacha (seeded bootstrap and
//! synthetic noise), serde and thiserror. It depends on no DEM, cell or
//! probe crate: the caller reads the probe tables and hands over
//! [`ProbeSet`]s. It is the only crate of the workspace that depends on
//! faer, and only its private module `lstsq` speaks to faer: every fit goes
//! through the thin SVD there, with rank and conditioning checked.
//!
//! - [`ProbeSample`], [`ProbeSet`]: the probe results, in absolute tensor
//!   components; [`ProbeSet::selection`] picks and checks the probes a fit uses.
//! - [`fit_state`] → [`StateFit`]: the whole calibration of a state;
//!   [`FitRow`] is its row of `fits.json`.
//! - [`fit_rule`] with a [`RuleForm`]: the rule alone, also in the
//!   constrained forms of the comparison models (`M̂1` in-plane, `K2 = 0`).
//! - The building blocks: [`fit_flow_direction`] (`N̂1`, total least
//!   squares), [`fit_hinge`] (`g = K1·M̂1`, hinge regression with the loading
//!   zone found by the fit, ending with an exact search over loading zones), [`fit_slope`] (`K2`), [`fit_linear`] (constant
//!   compliance, also the engine's elastic-linearity check).
//! - [`space`]: the same for a 3D state, [`space::fit_space_rule`] with a
//!   [`space::SpaceForm`] (one or two coaxial mechanisms, the non-coaxial
//!   moduli of the three principal planes) and its bootstrap.
//! - [`synthetic`]: probe sets generated from known parameters.
//!
//! Every degenerate input is a [`FitError`] naming what is wrong (too few
//! probes, no loading probes, collinear directions, a non-finite value);
//! degeneracies that leave a usable result (a hinge regression whose minimum
//! lies on a kink, or that reached its iteration cap, an undefined R², failed bootstrap resamples) are data in the
//! reports. Nothing panics on data, and nothing returns NaN.

mod error;
mod fits;
mod hinge;
mod lstsq;
mod probe;
mod row;
pub mod space;
mod state;
pub mod synthetic;

pub use error::FitError;
pub use fits::{DirectionFit, LinearFit, SlopeFit, fit_flow_direction, fit_linear, fit_slope};
pub use hinge::{HingeFit, HingeStatus, fit_hinge, fit_hinge_exhaustive, fit_hinge_from};
pub use lstsq::RANK_TOLERANCE;
pub use probe::{ProbeSample, ProbeSet, Selection};
pub use row::{FitFailure, FitRow, K2BinRow, Parameter};
pub use state::{
    Bootstrap, FitOptions, Intervals, K2Bin, MIN_PROBES, NEGLIGIBLE_STRAIN, RuleFit, RuleForm,
    StateFit, Zone, fit_in_plane_ring, fit_rule, fit_state,
};
