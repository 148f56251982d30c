//! The errors of the calibration.

use plasticity::{BasisError, FlowError};

/// Why a fit could not be made. Each variant names the fit, probe or option
/// at fault. Degeneracies that still leave a usable result (a hinge
/// regression whose minimum lies on a kink or that reached its iteration
/// cap, a bootstrap with failed resamples, an
/// undefined R²) are not errors: they are reported as data in the fit's
/// report.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum FitError {
    /// Fewer probes than the fit has unknowns.
    #[error("fit `{fit}` needs at least {needed} probes, got {got}")]
    TooFewProbes {
        /// The fit (`linear`, `hinge`, `k2`, `state`, …).
        fit: &'static str,
        /// The minimum number of probes.
        needed: usize,
        /// The number given (after excluding unconverged and null probes).
        got: usize,
    },
    /// No probe loads the plastic mechanism: the in-plane plastic strains are
    /// all zero, or the loading zone found by the hinge regression holds
    /// fewer probes (or fewer independent directions) than the regression
    /// has parameters. An all-unloading probe set gives this.
    #[error(
        "no loading probes: {loading} probes in the loading zone, at least {needed} independent ones needed to fit M̂1 and K1"
    )]
    NoLoadingProbes {
        /// Probes found in the loading zone (0 where no probe produced
        /// in-plane plastic strain).
        loading: usize,
        /// The number of parameters of the regression.
        needed: usize,
    },
    /// The design of a least-squares fit does not determine its parameters:
    /// the probe directions are collinear or coplanar (in the components the
    /// fit uses).
    #[error(
        "fit `{fit}` is rank deficient: the probe directions span {rank} of the {needed} dimensions it needs (collinear or coplanar directions)"
    )]
    RankDeficient {
        /// The fit.
        fit: &'static str,
        /// The numerical rank of its design.
        rank: usize,
        /// The number of parameters.
        needed: usize,
    },
    /// A probe holds a NaN or infinite value.
    #[error("probe {index}: `{field}` is not finite")]
    NonFinite {
        /// Index of the probe in the probe set (or in the slices given).
        index: usize,
        /// The field (`dsigma`, `deps`, `deps_e`).
        field: &'static str,
    },
    /// Two slices that pair probe by probe differ in length.
    #[error("{dsigma} stress increments but {deps} strain increments")]
    LengthMismatch {
        /// Number of stress increments.
        dsigma: usize,
        /// Number of strain increments.
        deps: usize,
    },
    /// The frame `(d̂, ŝ, q̂)` of the state's stress is undefined (isotropic
    /// or non-finite stress).
    #[error("stress basis of the state: {0}")]
    Basis(#[from] BasisError),
    /// The fitted parameters do not make a valid flow rule.
    #[error("fitted rule: {0}")]
    Flow(#[from] FlowError),
    /// The singular value decomposition did not converge.
    #[error("fit `{fit}`: the singular value decomposition did not converge")]
    NoConvergence {
        /// The fit.
        fit: &'static str,
    },
    /// An option or argument is out of its range.
    #[error("`{name}` {reason}")]
    InvalidOption {
        /// The option or argument.
        name: &'static str,
        /// What it must be.
        reason: &'static str,
    },
    /// A result came out non-finite (overflow of a ratio of extreme values).
    #[error("result `{field}` is not finite")]
    NonFiniteResult {
        /// The result.
        field: &'static str,
    },
}
