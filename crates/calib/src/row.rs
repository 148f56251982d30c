//! The rows of `fits.json`.

use plasticity::{FlowError, NonCoaxialRule};
use serde::{Deserialize, Serialize};

use crate::FitError;
use crate::hinge::HingeStatus;
use crate::state::{StateFit, Zone};

/// One row of `fits.json`: the fitted parameters of a state, compliances
/// made dimensionless by the stiffness scale `k̄ = E·r̄` (`docs/conventions.md`), with
/// their bootstrap intervals (`[low, high]` under the same key with `_ci`
/// appended) and the goodness of the fits.
///
/// Every number is finite; what is undefined is `null` (`None`): an R² of
/// data that do not vary, the intervals without a bootstrap, the `η` of a
/// state without compression.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FitRow {
    /// The state's name.
    pub state: String,
    /// Its stress ratio `η = q/p`, from its stress.
    pub eta: Option<f64>,
    /// `K1·k̄`.
    pub k1_kbar: f64,
    /// Interval of `K1·k̄`.
    pub k1_kbar_ci: Option<[f64; 2]>,
    /// `K2·k̄` as fitted (a negative slope is shown as it is; the rule uses 0).
    pub k2_kbar: f64,
    /// Interval of `K2·k̄`.
    pub k2_kbar_ci: Option<[f64; 2]>,
    /// `K2/K1`, the significance of non-coaxiality.
    pub k2_over_k1: f64,
    /// Interval of `K2/K1`.
    pub k2_over_k1_ci: Option<[f64; 2]>,
    /// `M̂1` as `[d, s, q]`.
    pub m1: [f64; 3],
    /// Intervals of its components.
    pub m1_ci: Option<[[f64; 2]; 3]>,
    /// `N̂1` as `[d, s, q]` (`q = 0`).
    pub n1: [f64; 3],
    /// Intervals of its components.
    pub n1_ci: Option<[[f64; 2]; 3]>,
    /// R² of the `K1` (hinge) fit of `N̂1:dε_p`.
    pub r2_in_plane: Option<f64>,
    /// R² of the `K2` fit of `dε_p:q̂`.
    pub r2_out_of_plane: Option<f64>,
    /// Probes in the set.
    pub n_probes: usize,
    /// Probes whose runs converged.
    pub n_converged: usize,
    /// R² of the constant-compliance fit of the elastic twins.
    pub elastic_r2: Option<f64>,
    /// Asymmetry `|C − Cᵀ|/(2|C|)` of that compliance.
    pub elastic_asymmetry: Option<f64>,
    /// Probes fitted (converged, not null).
    pub n_used: usize,
    /// Probes in the loading zone found by the hinge regression.
    pub n_loading: usize,
    /// How the hinge regression ended.
    pub hinge_status: HingeStatus,
    /// The zones whose minimum its exhaustive search computed (the others
    /// were ruled out by a lower bound).
    pub hinge_iterations: usize,
    /// Share of the in-plane plastic strain along `N̂1` (total least squares).
    pub n1_line_fraction: f64,
    /// R² of the constant plastic compliance (incremental linearity).
    pub linear_r2: Option<f64>,
    /// Relative RMS deviation from the constant plastic compliance.
    pub linear_relative_rms: Option<f64>,
    /// Bootstrap resamples drawn (0 without a bootstrap).
    pub bootstrap_resamples: usize,
    /// Bootstrap resamples whose fit failed.
    pub bootstrap_failed: usize,
    /// `K2·k̄` per bin of loading `<M̂1:dσ̂>` (the unloading zone first).
    pub k2_bins: Vec<K2BinRow>,
}

/// A fitted parameter of a [`FitRow`], addressed by name: its key in
/// `fits.json` and the tables derived from it, its label, its value and its
/// bootstrap interval in a row.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Parameter {
    /// `K1·k̄`.
    K1,
    /// `K2·k̄`.
    K2,
    /// `K2/K1`.
    K2OverK1,
    /// `M̂1·d̂`.
    M1D,
    /// `M̂1·ŝ`.
    M1S,
    /// `M̂1·q̂`.
    M1Q,
    /// `N̂1·d̂`.
    N1D,
    /// `N̂1·ŝ`.
    N1S,
}

impl Parameter {
    /// Every parameter, in the order of the tables.
    pub const ALL: [Parameter; 8] = [
        Parameter::K1,
        Parameter::K2,
        Parameter::K2OverK1,
        Parameter::M1D,
        Parameter::M1S,
        Parameter::M1Q,
        Parameter::N1D,
        Parameter::N1S,
    ];

    /// Its key: the field of [`FitRow`] (`k1_kbar`, …) or the component of
    /// a direction (`m1_d`, …).
    pub const fn key(self) -> &'static str {
        match self {
            Parameter::K1 => "k1_kbar",
            Parameter::K2 => "k2_kbar",
            Parameter::K2OverK1 => "k2_over_k1",
            Parameter::M1D => "m1_d",
            Parameter::M1S => "m1_s",
            Parameter::M1Q => "m1_q",
            Parameter::N1D => "n1_d",
            Parameter::N1S => "n1_s",
        }
    }

    /// Its label in tables and figures.
    pub const fn label(self) -> &'static str {
        match self {
            Parameter::K1 => "K1·k̄",
            Parameter::K2 => "K2·k̄",
            Parameter::K2OverK1 => "K2/K1",
            Parameter::M1D => "M̂1 d̂",
            Parameter::M1S => "M̂1 ŝ",
            Parameter::M1Q => "M̂1 q̂",
            Parameter::N1D => "N̂1 d̂",
            Parameter::N1S => "N̂1 ŝ",
        }
    }

    /// Its value in `row`.
    pub fn value(self, row: &FitRow) -> f64 {
        match self {
            Parameter::K1 => row.k1_kbar,
            Parameter::K2 => row.k2_kbar,
            Parameter::K2OverK1 => row.k2_over_k1,
            Parameter::M1D => row.m1[0],
            Parameter::M1S => row.m1[1],
            Parameter::M1Q => row.m1[2],
            Parameter::N1D => row.n1[0],
            Parameter::N1S => row.n1[1],
        }
    }

    /// Its bootstrap interval in `row` (none without a bootstrap).
    pub fn interval(self, row: &FitRow) -> Option<[f64; 2]> {
        let part = |ci: Option<[[f64; 2]; 3]>, k: usize| ci.map(|c| c[k]);
        match self {
            Parameter::K1 => row.k1_kbar_ci,
            Parameter::K2 => row.k2_kbar_ci,
            Parameter::K2OverK1 => row.k2_over_k1_ci,
            Parameter::M1D => part(row.m1_ci, 0),
            Parameter::M1S => part(row.m1_ci, 1),
            Parameter::M1Q => part(row.m1_ci, 2),
            Parameter::N1D => part(row.n1_ci, 0),
            Parameter::N1S => part(row.n1_ci, 1),
        }
    }
}

/// `K2·k̄` in one bin of loading (see [`crate::K2Bin`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct K2BinRow {
    /// Unloading zone or a loading bin.
    pub zone: Zone,
    /// Lower edge of `<M̂1:dσ̂>`.
    pub lo: f64,
    /// Upper edge.
    pub hi: f64,
    /// Probes in the bin.
    pub n: usize,
    /// `K2·k̄` in the bin.
    pub k2_kbar: Option<f64>,
    /// R² of the bin's fit.
    pub r2: Option<f64>,
}

impl FitRow {
    /// The flow rule this row stores, its moduli divided by the stiffness
    /// scale `kbar` it was written with ([`NonCoaxialRule::from_scaled`]).
    pub fn rule(&self, kbar: f64) -> Result<NonCoaxialRule, FlowError> {
        NonCoaxialRule::from_scaled(kbar, self.k1_kbar, self.k2_kbar, self.n1, self.m1)
    }

    /// The row of a state fit, compliances scaled by `kbar = E·r̄` (finite,
    /// `> 0`, else [`FitError::InvalidOption`]). A value that comes out
    /// non-finite is [`FitError::NonFiniteResult`], so that a row always
    /// serialises to valid JSON.
    pub fn new(fit: &StateFit, kbar: f64) -> Result<FitRow, FitError> {
        if !(kbar.is_finite() && kbar > 0.0) {
            return Err(FitError::InvalidOption {
                name: "kbar",
                reason: "must be finite and positive",
            });
        }
        let iv = fit.bootstrap.as_ref().and_then(|b| b.intervals);
        let scale = |v: [f64; 2]| [v[0] * kbar, v[1] * kbar];
        let row = FitRow {
            state: fit.state.clone(),
            eta: fit.eta,
            k1_kbar: fit.k1() * kbar,
            k1_kbar_ci: iv.map(|i| scale(i.k1)),
            k2_kbar: fit.k2() * kbar,
            k2_kbar_ci: iv.map(|i| scale(i.k2)),
            k2_over_k1: fit.k2_over_k1,
            k2_over_k1_ci: iv.map(|i| i.k2_over_k1),
            m1: fit.m1().to_array(),
            m1_ci: iv.map(|i| i.m1),
            n1: fit.n1().to_array(),
            n1_ci: iv.map(|i| i.n1),
            r2_in_plane: fit.rule_fit.hinge.r2,
            r2_out_of_plane: fit.rule_fit.k2_fit.as_ref().and_then(|f| f.r2),
            n_probes: fit.n_probes,
            n_converged: fit.n_converged,
            elastic_r2: fit.elastic.r2,
            elastic_asymmetry: fit.elastic.asymmetry,
            n_used: fit.used.len(),
            n_loading: fit.rule_fit.hinge.n_loading,
            hinge_status: fit.rule_fit.hinge.status,
            hinge_iterations: fit.rule_fit.hinge.iterations,
            n1_line_fraction: fit.rule_fit.direction.line_fraction,
            linear_r2: fit.linear.r2,
            linear_relative_rms: fit.linear.relative_rms,
            bootstrap_resamples: fit.bootstrap.map_or(0, |b| b.resamples),
            bootstrap_failed: fit.bootstrap.map_or(0, |b| b.failed),
            k2_bins: fit
                .k2_bins
                .iter()
                .map(|b| K2BinRow {
                    zone: b.zone,
                    lo: b.lo,
                    hi: b.hi,
                    n: b.n,
                    k2_kbar: b.k2.map(|k| k * kbar),
                    r2: b.r2,
                })
                .collect(),
        };
        row.check_finite()?;
        Ok(row)
    }

    fn check_finite(&self) -> Result<(), FitError> {
        let opt = |v: Option<f64>| v.unwrap_or(0.0);
        let ci = |v: Option<[f64; 2]>| v.unwrap_or([0.0; 2]);
        let ci3 = |v: Option<[[f64; 2]; 3]>| v.unwrap_or([[0.0; 2]; 3]);
        let fields: [(&'static str, Vec<f64>); 17] = [
            ("eta", vec![opt(self.eta)]),
            ("k1_kbar", vec![self.k1_kbar]),
            ("k1_kbar_ci", ci(self.k1_kbar_ci).to_vec()),
            ("k2_kbar", vec![self.k2_kbar]),
            ("k2_kbar_ci", ci(self.k2_kbar_ci).to_vec()),
            ("k2_over_k1", vec![self.k2_over_k1]),
            ("k2_over_k1_ci", ci(self.k2_over_k1_ci).to_vec()),
            ("m1", self.m1.to_vec()),
            ("m1_ci", ci3(self.m1_ci).concat()),
            ("n1", self.n1.to_vec()),
            ("n1_ci", ci3(self.n1_ci).concat()),
            ("r2_in_plane", vec![opt(self.r2_in_plane)]),
            ("r2_out_of_plane", vec![opt(self.r2_out_of_plane)]),
            (
                "elastic_r2",
                vec![opt(self.elastic_r2), opt(self.elastic_asymmetry)],
            ),
            (
                "linear",
                vec![opt(self.linear_r2), opt(self.linear_relative_rms)],
            ),
            ("n1_line_fraction", vec![self.n1_line_fraction]),
            (
                "k2_bins",
                self.k2_bins
                    .iter()
                    .flat_map(|b| [opt(b.k2_kbar), opt(b.r2)])
                    .collect(),
            ),
        ];
        match fields
            .iter()
            .find(|(_, v)| v.iter().any(|x| !x.is_finite()))
        {
            Some((field, _)) => Err(FitError::NonFiniteResult { field }),
            None => Ok(()),
        }
    }
}

/// A state that could not be fitted, as the fit stage records it (`fit-errors.json` of a run).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FitFailure {
    /// The state.
    pub state: String,
    /// Its stress ratio.
    pub eta: f64,
    /// Why (a degenerate or too small probe set, an isotropic state, …).
    pub error: String,
}
