//! # baselines
//!
//! One job: the classical alternatives to the study's non-coaxial flow rule
//! (`docs/physics.md`), each calibrated on the same probes and scored by the same
//! error measure as the main model, side by side, per state.
//!
//! - [`CoaxialRule`]: classical single-mechanism plasticity, `M̂1` and `N̂1`
//!   in-plane, `K2 = 0`.
//! - [`HashiguchiRule`]: Tsutsumi & Hashiguchi (2005) as the source paper
//!   characterises it: the two terms of the non-coaxial rule with `M̂1`
//!   forced in-plane.
//! - [`DoubleShearing`]: the relation `dε1 + dε2 = A·(dε1 − dε2)·cos 2δ`
//!   (Mehrabadi & Cowin 1978); not a flow rule, see its docs for how it is
//!   scored.
//! - [`score`]: the relative RMS error of predicted against measured plastic
//!   strain increments, over all probes and split into in-plane and
//!   out-of-plane probes; [`cross_validate`] the same error out of sample,
//!   each probe predicted by the model calibrated on the other folds of
//!   probe directions; [`compare`] calibrates and scores all four models of
//!   a state into [`BaselineRow`]s (`baselines.json`), in sample and out of
//!   sample.
//!
//! - [`space`]: the same comparison at a 3D state (the rule with one and
//!   with two coaxial mechanisms, coaxial plasticity, Tsutsumi &
//!   Hashiguchi), [`space::compare_space`].
//!
//! It depends on `plasticity` (tensors, the [`FlowRule`] trait the rules
//! implement) and `calib` (probe sets and the least-squares fits: the
//! constrained forms of the rule and the slope through the origin), with
//! serde and thiserror. It never depends on faer (only `calib` and
//! `elastic` do, each in one file), nor on any DEM, cell or probe crate.

mod coaxial;
mod double_shearing;
mod hashiguchi;
pub mod space;

pub use coaxial::CoaxialRule;
pub use double_shearing::{DoubleShearing, principal_sides};
pub use hashiguchi::HashiguchiRule;

use calib::{FitError, FitOptions, ProbeSample, ProbeSet, RuleFit, RuleForm, fit_rule};
use plasticity::{Components, FlowError, FlowRule, NonCoaxialRule, StressBasis, Sym2};
use serde::{Deserialize, Serialize};

/// Why a comparison model could not be built, calibrated or scored.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum BaselineError {
    /// The calibration failed (too few probes, no loading probes, collinear
    /// directions, a non-finite probe, an isotropic state, …).
    #[error(transparent)]
    Fit(#[from] FitError),
    /// A rule could not be built or evaluated.
    #[error(transparent)]
    Flow(#[from] FlowError),
    /// A model with an in-plane loading direction was given an `M̂1` with a
    /// `q̂` component.
    #[error("loading direction `m1` must be in-plane for this model, but its q̂ component is {q:e}")]
    OutOfPlaneLoadingDirection {
        /// The `q̂` component given.
        q: f64,
    },
    /// A coaxial rule was asked for with a non-zero `K2`.
    #[error("a coaxial rule has K2 = 0, got {k2:e}")]
    NonZeroK2 {
        /// The `K2` given.
        k2: f64,
    },
    /// A parameter is NaN or infinite.
    #[error("parameter `{name}` is not finite")]
    NonFiniteParameter {
        /// The parameter.
        name: &'static str,
    },
}

/// `m1` if its `q` component is zero, else an error.
fn in_plane_direction(m1: Components) -> Result<Components, BaselineError> {
    if m1.q == 0.0 {
        Ok(m1)
    } else {
        Err(BaselineError::OutOfPlaneLoadingDirection { q: m1.q })
    }
}

/// A calibrated model and the report of its fit.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Calibrated<M, F = RuleFit> {
    /// The model.
    pub model: M,
    /// The fit that gave it.
    pub fit: F,
}

/// Anything that predicts the plastic strain increment of a probe: the flow
/// rules from the stress increment, double shearing from the measured
/// deviatoric plastic strain.
pub trait Predictor {
    /// The predicted plastic strain increment of `sample` at the state
    /// `basis` (the frame of the state's stress `sigma`).
    fn predict(
        &self,
        sigma: &Sym2,
        basis: &StressBasis,
        sample: &ProbeSample,
    ) -> Result<Sym2, BaselineError>;
}

/// Any [`FlowRule`] as a [`Predictor`]: `dε_p = rule(σ, dσ)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RulePredictor<R>(pub R);

impl<R: FlowRule> Predictor for RulePredictor<R> {
    fn predict(
        &self,
        sigma: &Sym2,
        _basis: &StressBasis,
        sample: &ProbeSample,
    ) -> Result<Sym2, BaselineError> {
        Ok(self.0.plastic_strain(sigma, &sample.dsigma)?)
    }
}

macro_rules! rule_predictor {
    ($($t:ty),+) => {$(
        impl Predictor for $t {
            fn predict(
                &self,
                sigma: &Sym2,
                _basis: &StressBasis,
                sample: &ProbeSample,
            ) -> Result<Sym2, BaselineError> {
                Ok(self.plastic_strain(sigma, &sample.dsigma)?)
            }
        }
    )+};
}

rule_predictor!(NonCoaxialRule, CoaxialRule, HashiguchiRule);

impl Predictor for DoubleShearing {
    fn predict(
        &self,
        _sigma: &Sym2,
        basis: &StressBasis,
        sample: &ProbeSample,
    ) -> Result<Sym2, BaselineError> {
        Ok(self.predict_in(basis, &sample.deps_p()))
    }
}

/// A probe is *in-plane* when its measured stress increment has
/// `|dσ_q| ≤ IN_PLANE_TOLERANCE·|dσ|`, *out-of-plane* otherwise.
///
/// `0.05` (an elevation below about 2.9°) puts the ring `φ = 0` of the probe set
/// in-plane whatever small rotation the servo control leaves in the
/// achieved increment, and the next ring (`φ = 15°`, `sin φ ≈ 0.26`) and
/// above out-of-plane.
pub const IN_PLANE_TOLERANCE: f64 = 0.05;

/// The error of a model on the probes of a state: the relative RMS error
/// `sqrt(Σ|dε_p,pred − dε_p,meas|² / Σ|dε_p,meas|²)` (tensor norms) over a
/// group of probes. A group without probes, or whose measured plastic
/// strains are all zero, has no error (`None`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Score {
    /// Over all probes.
    pub rms_all: Option<f64>,
    /// Over the in-plane probes ([`IN_PLANE_TOLERANCE`]).
    pub rms_in_plane: Option<f64>,
    /// Over the out-of-plane probes.
    pub rms_out_of_plane: Option<f64>,
    /// Probes scored.
    pub n_all: usize,
    /// In-plane probes.
    pub n_in: usize,
    /// Out-of-plane probes.
    pub n_out: usize,
}

/// [`score_with`] on the probes that [`FitOptions::default`] fits (the
/// converged ones).
pub fn score<P: Predictor + ?Sized>(predictor: &P, set: &ProbeSet) -> Result<Score, BaselineError> {
    score_with(predictor, set, false)
}

/// Scores `predictor` on the probes of `set` that a fit uses
/// ([`ProbeSet::selection`]: converged, or all with `use_unconverged`; null
/// probes left out; a non-finite used probe is an error).
pub fn score_with<P: Predictor + ?Sized>(
    predictor: &P,
    set: &ProbeSet,
    use_unconverged: bool,
) -> Result<Score, BaselineError> {
    let sel = set.selection(use_unconverged)?;
    let mut sums = Sums::default();
    for (k, &i) in sel.indices.iter().enumerate() {
        sums.add(predictor, set, &sel.basis, i, &sel.dsigma[k])?;
    }
    Ok(sums.score())
}

/// The sums of a [`Score`]: `(Σ|error|², Σ|measured|², count)` for the
/// in-plane and the out-of-plane probes.
#[derive(Debug, Default, Clone, Copy)]
struct Sums([(f64, f64, usize); 2]);

impl Sums {
    /// Adds the probe `i` of `set` (`ds` its stress increment in the frame
    /// `basis`), predicted by `predictor`.
    fn add<P: Predictor + ?Sized>(
        &mut self,
        predictor: &P,
        set: &ProbeSet,
        basis: &StressBasis,
        i: usize,
        ds: &Components,
    ) -> Result<(), BaselineError> {
        let sample = &set.samples[i];
        let pred = predictor.predict(&set.sigma, basis, sample)?;
        if !pred.is_finite() {
            return Err(FitError::NonFiniteResult {
                field: "prediction",
            }
            .into());
        }
        let meas = sample.deps_p();
        let group = usize::from(ds.q.abs() > IN_PLANE_TOLERANCE * ds.norm());
        let a = &mut self.0[group];
        a.0 += (pred - meas).norm().powi(2);
        a.1 += meas.norm().powi(2);
        a.2 += 1;
        Ok(())
    }

    fn score(&self) -> Score {
        let rel = |e: f64, m: f64, n: usize| {
            let r = (e / m).sqrt();
            (n > 0 && m > 0.0 && r.is_finite()).then_some(r)
        };
        let [(ei, mi, ni), (eo, mo, no)] = self.0;
        Score {
            rms_all: rel(ei + eo, mi + mo, ni + no),
            rms_in_plane: rel(ei, mi, ni),
            rms_out_of_plane: rel(eo, mo, no),
            n_all: ni + no,
            n_in: ni,
            n_out: no,
        }
    }
}

/// The out-of-sample error of a model: a `k`-fold cross-validation over the
/// probe directions. The probes a fit uses are dealt into `k` folds in the
/// order of the probe table (probe `j` of them into fold `j mod k`, so that
/// every fold holds directions of every ring, spread round each ring);
/// for each fold the model is calibrated on the probes of the other folds
/// and predicts the fold's probes, and the predictions of all folds are
/// scored together by the measure of [`Score`]. Each probe is thus
/// predicted by a model that never saw it, which the in-sample score cannot
/// say: there, a model with more parameters never scores worse.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CrossValidated {
    /// Folds `k`.
    pub folds: usize,
    /// Folds whose other probes could not be calibrated (too few loading
    /// probes, …): their probes are left out of the score.
    pub failed_folds: usize,
    /// The error over the predicted probes (flattened in JSON: `rms_all`,
    /// `n_in`, …).
    #[serde(flatten)]
    pub score: Score,
}

/// The `k`-fold cross-validated error ([`CrossValidated`]) of the model
/// that `calibrate` fits to a probe set, on the probes of `set` that a fit
/// uses (`use_unconverged` as in [`score_with`]). `k` is at least 2 (else
/// [`FitError::InvalidOption`]); a set with fewer used probes than folds
/// has folds of none, which are left out.
pub fn cross_validate<P, F>(
    set: &ProbeSet,
    folds: usize,
    use_unconverged: bool,
    calibrate: F,
) -> Result<CrossValidated, BaselineError>
where
    P: Predictor,
    F: Fn(&ProbeSet) -> Result<P, BaselineError>,
{
    if folds < 2 {
        return Err(FitError::InvalidOption {
            name: "cv_folds",
            reason: "must be at least 2",
        }
        .into());
    }
    let sel = set.selection(use_unconverged)?;
    let mut sums = Sums::default();
    let mut failed = 0;
    for fold in 0..folds {
        let held: Vec<usize> = (fold..sel.len()).step_by(folds).collect();
        if held.is_empty() {
            continue;
        }
        let out: std::collections::HashSet<usize> = held.iter().map(|&k| sel.indices[k]).collect();
        let training = ProbeSet::new(
            set.state.clone(),
            set.sigma,
            set.samples
                .iter()
                .enumerate()
                .filter(|(i, _)| !out.contains(i))
                .map(|(_, s)| *s)
                .collect(),
        );
        let Ok(model) = calibrate(&training) else {
            failed += 1;
            continue;
        };
        for &k in &held {
            sums.add(&model, set, &sel.basis, sel.indices[k], &sel.dsigma[k])?;
        }
    }
    Ok(CrossValidated {
        folds,
        failed_folds: failed,
        score: sums.score(),
    })
}

/// The four models compared.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Model {
    /// The study's non-coaxial double-mechanism rule (`calib`).
    NonCoaxial,
    /// [`CoaxialRule`].
    Coaxial,
    /// [`HashiguchiRule`].
    Hashiguchi,
    /// [`DoubleShearing`].
    DoubleShearing,
}

impl Model {
    /// All four, in the order of the table.
    pub const ALL: [Model; 4] = [
        Model::NonCoaxial,
        Model::Coaxial,
        Model::Hashiguchi,
        Model::DoubleShearing,
    ];

    /// The name in `baselines.json`: `non-coaxial`, `coaxial`, `hashiguchi`,
    /// `double-shearing`.
    pub fn name(self) -> &'static str {
        match self {
            Model::NonCoaxial => "non-coaxial",
            Model::Coaxial => "coaxial",
            Model::Hashiguchi => "hashiguchi",
            Model::DoubleShearing => "double-shearing",
        }
    }
}

/// One row of `baselines.json`: a model at a state, its score and its
/// fitted parameters (compliances times `k̄ = E·r̄`). Parameters a model does
/// not have are `null`; every number is finite.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BaselineRow {
    /// The state's name.
    pub state: String,
    /// Its stress ratio `η = q/p` (`None` where `p ≤ 0`).
    pub eta: Option<f64>,
    /// The model.
    pub model: Model,
    /// Its in-sample errors, on the probes it was fitted to (flattened into
    /// the row in JSON: `rms_all`, `n_in`, …).
    #[serde(flatten)]
    pub score: Score,
    /// Its out-of-sample errors, by cross-validation over the probe
    /// directions (`None` with `cv_folds = 0`, and in older files).
    #[serde(default)]
    pub cross_validated: Option<CrossValidated>,
    /// `K1·k̄` (flow rules).
    pub k1_kbar: Option<f64>,
    /// `K2·k̄` (the rule's, clamped at 0; 0 for the coaxial rule).
    pub k2_kbar: Option<f64>,
    /// `M̂1` as `[d, s, q]` (flow rules).
    pub m1: Option<[f64; 3]>,
    /// `N̂1` as `[d, s, q]` (flow rules).
    pub n1: Option<[f64; 3]>,
    /// `A` (double shearing).
    pub a: Option<f64>,
    /// R² of the model's in-plane fit: the hinge fit of `K1` for the rules,
    /// the relation `dε_d = A·dε_s` for double shearing.
    pub r2_in_plane: Option<f64>,
    /// R² of the `K2` fit (rules with `K2`).
    pub r2_out_of_plane: Option<f64>,
}

impl BaselineRow {
    /// The flow rule of a rule model's row (the coaxial rule's `K2` is 0),
    /// its moduli divided by the stiffness scale `kbar` it was written with
    /// ([`NonCoaxialRule::from_scaled`]); `None` for double shearing, which
    /// is not a flow rule, or a row that makes no valid rule.
    pub fn rule(&self, kbar: f64) -> Option<NonCoaxialRule> {
        NonCoaxialRule::from_scaled(kbar, self.k1_kbar?, self.k2_kbar?, self.n1?, self.m1?).ok()
    }

    fn new(set: &ProbeSet, model: Model, score: Score) -> BaselineRow {
        BaselineRow {
            state: set.state.clone(),
            eta: set.sigma.eta(),
            model,
            score,
            cross_validated: None,
            k1_kbar: None,
            k2_kbar: None,
            m1: None,
            n1: None,
            a: None,
            r2_in_plane: None,
            r2_out_of_plane: None,
        }
    }

    fn with_rule(mut self, fit: &RuleFit, kbar: f64) -> BaselineRow {
        let r = &fit.rule;
        self.k1_kbar = Some(r.k1() * kbar);
        self.k2_kbar = Some(r.k2() * kbar);
        self.m1 = Some(r.m1().to_array());
        self.n1 = Some(r.n1().to_array());
        self.r2_in_plane = fit.hinge.r2;
        self.r2_out_of_plane = fit.k2_fit.as_ref().and_then(|f| f.r2);
        self
    }

    fn is_finite(&self) -> bool {
        let o = |v: Option<f64>| v.is_none_or(f64::is_finite);
        let o3 = |v: Option<[f64; 3]>| v.is_none_or(|a| a.iter().all(|x| x.is_finite()));
        let cv = self.cross_validated.map(|c| c.score);
        [
            self.eta,
            self.score.rms_all,
            self.score.rms_in_plane,
            self.score.rms_out_of_plane,
            cv.and_then(|c| c.rms_all),
            cv.and_then(|c| c.rms_in_plane),
            cv.and_then(|c| c.rms_out_of_plane),
            self.k1_kbar,
            self.k2_kbar,
            self.a,
            self.r2_in_plane,
            self.r2_out_of_plane,
        ]
        .into_iter()
        .all(o)
            && o3(self.m1)
            && o3(self.n1)
    }
}

/// Calibrates the four models of [`Model::ALL`] on the probes of `set` and
/// scores them identically ([`score_with`] on the probes the fits use, and
/// out of sample by [`cross_validate`] with `opts.cv_folds` folds),
/// parameters scaled by `kbar = E·r̄` (finite, `> 0`). The non-coaxial rule
/// is `calib`'s point estimate ([`fit_rule`] with
/// [`RuleForm::NON_COAXIAL`]; no bootstrap is needed for scoring).
pub fn compare(
    set: &ProbeSet,
    kbar: f64,
    opts: &FitOptions,
) -> Result<Vec<BaselineRow>, BaselineError> {
    if !(kbar.is_finite() && kbar > 0.0) {
        return Err(FitError::InvalidOption {
            name: "kbar",
            reason: "must be finite and positive",
        }
        .into());
    }
    let uc = opts.use_unconverged;
    let main = fit_rule(set, RuleForm::NON_COAXIAL, opts)?;
    let coax = CoaxialRule::calibrate_with(set, opts)?;
    let hash = HashiguchiRule::calibrate_with(set, opts)?;
    let ds = DoubleShearing::calibrate_with(set, opts)?;
    let mut ds_row = BaselineRow::new(set, Model::DoubleShearing, score_with(&ds.model, set, uc)?);
    ds_row.a = Some(ds.model.a());
    ds_row.r2_in_plane = ds.fit.r2;
    let mut rows = vec![
        BaselineRow::new(set, Model::NonCoaxial, score_with(&main.rule, set, uc)?)
            .with_rule(&main, kbar),
        BaselineRow::new(set, Model::Coaxial, score_with(&coax.model, set, uc)?)
            .with_rule(&coax.fit, kbar),
        BaselineRow::new(set, Model::Hashiguchi, score_with(&hash.model, set, uc)?)
            .with_rule(&hash.fit, kbar),
        ds_row,
    ];
    if opts.cv_folds > 0 {
        let k = opts.cv_folds;
        let cv = [
            cross_validate(set, k, uc, |s| {
                Ok(fit_rule(s, RuleForm::NON_COAXIAL, opts)?.rule)
            })?,
            cross_validate(set, k, uc, |s| {
                Ok(CoaxialRule::calibrate_with(s, opts)?.model)
            })?,
            cross_validate(set, k, uc, |s| {
                Ok(HashiguchiRule::calibrate_with(s, opts)?.model)
            })?,
            cross_validate(set, k, uc, |s| {
                Ok(DoubleShearing::calibrate_with(s, opts)?.model)
            })?,
        ];
        for (row, c) in rows.iter_mut().zip(cv) {
            row.cross_validated = Some(c);
        }
    }
    if rows.iter().all(BaselineRow::is_finite) {
        Ok(rows)
    } else {
        Err(FitError::NonFiniteResult {
            field: "baseline row",
        }
        .into())
    }
}
