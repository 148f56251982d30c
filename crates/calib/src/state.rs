//! The calibration of one stored state (`docs/physics.md`): the double-mechanism rule,
//! the constant-compliance fits, the bootstrap intervals and `K2` per bin of
//! loading.

use plasticity::{Components, NonCoaxialRule, StressBasis, Sym2};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::fits::{DirectionFit, LinearFit, SlopeFit, fit_flow_direction, fit_linear, fit_slope};
use crate::hinge::{HingeFit, fit_hinge, fit_hinge_exhaustive};
use crate::probe::{ProbeSet, Selection};
use crate::{FitError, RANK_TOLERANCE};

/// Plastic strains whose norm is at or below this fraction of the largest
/// total or elastic strain increment of the probes count as zero: they are
/// the rounding of `dε − dε_e`, not a response. A set whose in-plane plastic
/// strains are all negligible has no loading probes
/// ([`FitError::NoLoadingProbes`]).
pub const NEGLIGIBLE_STRAIN: f64 = 1e-10;

/// The fewest probes a state fit accepts: the number of parameters of the
/// loading mechanism and of the constant compliance's columns.
pub const MIN_PROBES: usize = 3;

/// Options of [`fit_state`] and [`fit_rule`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct FitOptions {
    /// Bootstrap resamples for the intervals (0: no intervals).
    pub bootstrap: usize,
    /// Seed of the bootstrap's random generator (ChaCha8).
    pub seed: u64,
    /// Confidence level of the intervals, in `(0, 1)`.
    pub confidence: f64,
    /// Fit the probes whose runs did not converge as well.
    pub use_unconverged: bool,
    /// Iteration cap of the hinge regression's descent (at least 1), which
    /// fits the bootstrap resamples; the point estimate is the exhaustive
    /// search, which has no cap.
    pub max_iterations: usize,
    /// Number of equal-width bins of the loading measure `<M̂1:dσ̂>` in
    /// `(0, 1]` for `K2` per bin (0: no bins; the unloading zone is always a
    /// bin of its own when bins are asked for).
    pub k2_bins: usize,
    /// Folds of the cross-validation over probe directions that scores
    /// every model on probes it was not fitted to (0: none; else at least
    /// 2).
    pub cv_folds: usize,
}

impl Default for FitOptions {
    fn default() -> FitOptions {
        FitOptions {
            bootstrap: 200,
            seed: 0x5eed,
            confidence: 0.95,
            use_unconverged: false,
            max_iterations: 100,
            k2_bins: 3,
            cv_folds: 5,
        }
    }
}

impl FitOptions {
    /// Checks the ranges of the options.
    pub fn validate(&self) -> Result<(), FitError> {
        if !(self.confidence > 0.0 && self.confidence < 1.0) {
            return Err(FitError::InvalidOption {
                name: "confidence",
                reason: "must lie strictly between 0 and 1",
            });
        }
        if self.max_iterations == 0 {
            return Err(FitError::InvalidOption {
                name: "max_iterations",
                reason: "must be at least 1",
            });
        }
        if self.cv_folds == 1 {
            return Err(FitError::InvalidOption {
                name: "cv_folds",
                reason: "must be 0 (no cross-validation) or at least 2",
            });
        }
        Ok(())
    }
}

/// Which form of the double-mechanism rule to fit. The main model is
/// [`RuleForm::NON_COAXIAL`]; the other two are the constrained forms the
/// classical comparison models need.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct RuleForm {
    /// Force the loading direction `M̂1` in-plane (`m1_q = 0`): out-of-plane
    /// stress increments then cause no in-plane plastic strain.
    pub m1_in_plane: bool,
    /// Fit the out-of-plane modulus `K2` (else `K2 = 0`).
    pub with_k2: bool,
}

impl RuleForm {
    /// `dε_p = K1·N̂1·<M̂1:dσ> + K2·dσ_q`, `M̂1` free.
    pub const NON_COAXIAL: RuleForm = RuleForm {
        m1_in_plane: false,
        with_k2: true,
    };
    /// The same with `M̂1` in-plane.
    pub const IN_PLANE_LOADING: RuleForm = RuleForm {
        m1_in_plane: true,
        with_k2: true,
    };
    /// A single coaxial mechanism: `M̂1` in-plane and `K2 = 0`.
    pub const COAXIAL: RuleForm = RuleForm {
        m1_in_plane: true,
        with_k2: false,
    };
}

/// A fitted double-mechanism rule and the reports of its three fits.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RuleFit {
    /// The form fitted.
    pub form: RuleForm,
    /// The rule (with `K2` clamped at 0 where the fitted slope is negative).
    pub rule: NonCoaxialRule,
    /// `N̂1` (total least squares).
    pub direction: DirectionFit,
    /// `g = K1·M̂1` (hinge regression on `y = N̂1:dε_p`).
    pub hinge: HingeFit,
    /// `K2` (slope of `dε_p:q̂` against `dσ:q̂`), `None` for a form without it.
    pub k2_fit: Option<SlopeFit>,
    /// The fitted `K2` before clamping (0 for a form without it).
    pub k2: f64,
}

/// Fits the double-mechanism rule of `form` to the probes of `set` (those
/// [`ProbeSet::selection`] picks).
///
/// `N̂1` is the total-least-squares direction of the in-plane plastic strains
/// ([`fit_flow_direction`]). `g = K1·M̂1` is the hinge regression of
/// `y = N̂1:dε_p` on the stress increments `x = (dσ_d, dσ_s, |dσ_q|)`, by
/// the exhaustive search over loading zones ([`fit_hinge_exhaustive`]: the
/// global minimum of its objective): the absolute value because the rule is
/// evaluated with `|dσ_q|` (the mirror symmetry of `plasticity`), so that
/// probes with a slightly negative achieved `dσ_q` are read as the rule
/// reads them. (A set whose in-plane plastic strains are all negligible,
/// [`NEGLIGIBLE_STRAIN`], has no loading probes.) `K2` is the slope through
/// the origin of `dε_p,q` against `dσ_q`. A negative fitted `K2` is reported as it is in
/// [`RuleFit::k2`] and clamped to 0 in the rule (a modulus is `≥ 0`).
pub fn fit_rule(set: &ProbeSet, form: RuleForm, opts: &FitOptions) -> Result<RuleFit, FitError> {
    opts.validate()?;
    let sel = set.selection(opts.use_unconverged)?;
    fit_rule_on(&sel, form, opts.max_iterations, None)
}

/// [`fit_rule`] on a selection. Without `warm`, the hinge regression is the
/// exhaustive search; with it (a bootstrap resample, started from the fit
/// of the whole set), the descent of [`fit_hinge`] from its starts and
/// `warm`, which is much cheaper and, started at the whole set's minimum,
/// ends at a minimum at least as low as that point's.
pub(crate) fn fit_rule_on(
    sel: &Selection,
    form: RuleForm,
    max_iterations: usize,
    warm: Option<Components>,
) -> Result<RuleFit, FitError> {
    if sel.len() < MIN_PROBES {
        return Err(FitError::TooFewProbes {
            fit: "state",
            needed: MIN_PROBES,
            got: sel.len(),
        });
    }
    let in_plane = sel
        .deps_p
        .iter()
        .map(|e| e.d.hypot(e.s))
        .fold(0.0_f64, f64::max);
    if in_plane <= NEGLIGIBLE_STRAIN * sel.strain_scale {
        return Err(FitError::NoLoadingProbes {
            loading: 0,
            needed: 1,
        });
    }
    let direction = fit_flow_direction(&sel.deps_p)?;
    let n1 = direction.n1;
    let y: Vec<f64> = sel.deps_p.iter().map(|e| n1.dot(e)).collect();
    let x: Vec<Components> = sel
        .dsigma
        .iter()
        .map(|s| Components::new(s.d, s.s, s.q.abs()))
        .collect();
    let hinge = match warm {
        None => fit_hinge_exhaustive(&x, &y, form.m1_in_plane)?,
        Some(_) => fit_hinge(&x, &y, form.m1_in_plane, max_iterations, warm)?,
    };
    let (k2_fit, k2) = if form.with_k2 {
        let all: Vec<usize> = (0..sel.len()).collect();
        let f = out_of_plane_slope("k2", sel, &all)?;
        let k = f.slope;
        (Some(f), k)
    } else {
        (None, 0.0)
    };
    if !(k2.is_finite() && hinge.k1.is_finite() && hinge.m1.norm().is_finite()) {
        return Err(FitError::NonFiniteResult {
            field: "k1, k2, m1",
        });
    }
    let rule = NonCoaxialRule::new(hinge.k1, k2.max(0.0), n1, hinge.m1)?;
    Ok(RuleFit {
        form,
        rule,
        direction,
        hinge,
        k2_fit,
        k2,
    })
}

/// The slope of `dε_p,q` against `dσ_q` over the probes `idx` of `sel`,
/// refused as rank deficient where no probe has an out-of-plane stress
/// increment above [`RANK_TOLERANCE`] times the largest increment (a single
/// column has no scale of its own to judge its rank by).
fn out_of_plane_slope(
    fit: &'static str,
    sel: &Selection,
    idx: &[usize],
) -> Result<SlopeFit, FitError> {
    let xq: Vec<f64> = idx.iter().map(|&i| sel.dsigma[i].q).collect();
    let yq: Vec<f64> = idx.iter().map(|&i| sel.deps_p[i].q).collect();
    let scale = idx
        .iter()
        .map(|&i| sel.dsigma[i].norm())
        .fold(0.0_f64, f64::max);
    let qmax = xq.iter().map(|v| v.abs()).fold(0.0_f64, f64::max);
    if qmax <= RANK_TOLERANCE * scale {
        return Err(FitError::RankDeficient {
            fit,
            rank: 0,
            needed: 1,
        });
    }
    fit_slope(fit, &xq, &yq)
}

/// Which part of the probes a [`K2Bin`] holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Zone {
    /// Probes outside the loading zone found by the hinge regression.
    Unloading,
    /// Probes in it.
    Loading,
}

/// `K2` fitted on the probes of one bin of the loading measure
/// `λ = <M̂1:dσ̂>` (the optional extension: incremental non-linearity of the
/// out-of-plane mechanism).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct K2Bin {
    /// Unloading zone (`λ = 0`) or a loading bin.
    pub zone: Zone,
    /// Lower edge of `λ` (exclusive for loading bins).
    pub lo: f64,
    /// Upper edge of `λ` (inclusive).
    pub hi: f64,
    /// Probes in the bin.
    pub n: usize,
    /// The slope `K2` in the bin, `None` where the bin has no probe with an
    /// out-of-plane stress increment.
    pub k2: Option<f64>,
    /// Its R².
    pub r2: Option<f64>,
}

/// The bootstrap intervals `[low, high]` of the parameters.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Intervals {
    /// `K1`.
    pub k1: [f64; 2],
    /// `K2` (unclamped).
    pub k2: [f64; 2],
    /// `K2/K1`.
    pub k2_over_k1: [f64; 2],
    /// Components `d, s, q` of `M̂1`.
    pub m1: [[f64; 2]; 3],
    /// Components `d, s, q` of `N̂1`.
    pub n1: [[f64; 2]; 3],
}

/// The bootstrap over probes.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Bootstrap {
    /// Resamples drawn.
    pub resamples: usize,
    /// Resamples whose fit failed (too few loading probes, rank deficient),
    /// left out of the intervals.
    pub failed: usize,
    /// The seed.
    pub seed: u64,
    /// The confidence level.
    pub confidence: f64,
    /// The percentile intervals, `None` where fewer than two resamples gave
    /// a fit.
    pub intervals: Option<Intervals>,
}

/// The calibration of one state.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StateFit {
    /// The state's name.
    pub state: String,
    /// Its stress.
    pub sigma: Sym2,
    /// Its stress ratio `η = q/p` (`None` where `p ≤ 0`).
    pub eta: Option<f64>,
    /// Its frame `(d̂, ŝ, q̂)`.
    pub basis: StressBasis,
    /// Probes in the set.
    pub n_probes: usize,
    /// Probes whose runs converged.
    pub n_converged: usize,
    /// Indices (into the set) of the probes fitted.
    pub used: Vec<usize>,
    /// The fitted rule `dε_p = K1·N̂1·<M̂1:dσ> + K2·dσ_q` and its fits.
    pub rule_fit: RuleFit,
    /// `K2/K1` (unclamped `K2`).
    pub k2_over_k1: f64,
    /// The constant compliance fitted to the plastic strains of all used
    /// probes, and the deviations from it.
    pub linear: LinearFit,
    /// The constant compliance fitted to the elastic twins (the engine's
    /// elastic-linearity check: R² near 1, asymmetry near 0).
    pub elastic: LinearFit,
    /// `K2` per bin of loading (empty where no bins were asked for).
    pub k2_bins: Vec<K2Bin>,
    /// The bootstrap (`None` with `bootstrap = 0`).
    pub bootstrap: Option<Bootstrap>,
}

impl StateFit {
    /// The fitted rule.
    pub fn rule(&self) -> &NonCoaxialRule {
        &self.rule_fit.rule
    }
    /// `K1`.
    pub fn k1(&self) -> f64 {
        self.rule_fit.hinge.k1
    }
    /// `K2` as fitted (not clamped).
    pub fn k2(&self) -> f64 {
        self.rule_fit.k2
    }
    /// `M̂1` (frame components).
    pub fn m1(&self) -> Components {
        self.rule_fit.hinge.m1
    }
    /// `N̂1` (frame components).
    pub fn n1(&self) -> Components {
        self.rule_fit.direction.n1
    }
}

/// Calibrates one state: the non-coaxial rule ([`fit_rule`] with
/// [`RuleForm::NON_COAXIAL`]), the constant compliances of the plastic and
/// of the elastic strains ([`fit_linear`]), `K2` per bin of loading and the
/// bootstrap intervals.
///
/// **Bootstrap.** `opts.bootstrap` resamples of the used probes, drawn with
/// replacement by a ChaCha8 generator seeded with `opts.seed`, are each
/// fitted like the full set (the hinge also started from the full-set `g`);
/// the interval of each parameter is the pair of percentiles
/// `(1 ∓ confidence)/2` (linear interpolation between order statistics).
/// Failed resamples are counted and left out.
///
/// Errors: see [`FitError`]; every degenerate input (too few probes, no
/// loading probe, collinear or coplanar directions, a non-finite value, an
/// isotropic state) is an error, never a panic or NaN.
pub fn fit_state(set: &ProbeSet, opts: &FitOptions) -> Result<StateFit, FitError> {
    opts.validate()?;
    let sel = set.selection(opts.use_unconverged)?;
    let rule = fit_rule_on(&sel, RuleForm::NON_COAXIAL, opts.max_iterations, None)?;
    let k2_over_k1 = rule.k2 / rule.hinge.k1;
    if !k2_over_k1.is_finite() {
        return Err(FitError::NonFiniteResult {
            field: "k2_over_k1",
        });
    }
    let samples: Vec<_> = sel.indices.iter().map(|&i| set.samples[i]).collect();
    let dsigma: Vec<Sym2> = samples.iter().map(|s| s.dsigma).collect();
    let deps_p: Vec<Sym2> = samples.iter().map(|s| s.deps_p()).collect();
    let deps_e: Vec<Sym2> = samples.iter().map(|s| s.deps_e).collect();
    let linear = fit_linear(&dsigma, &deps_p)?;
    let elastic = fit_linear(&dsigma, &deps_e)?;
    if !(linear.compliance.is_finite() && elastic.compliance.is_finite()) {
        return Err(FitError::NonFiniteResult {
            field: "linear compliance",
        });
    }
    let k2_bins = bins(&sel, &rule, opts.k2_bins);
    let bootstrap = (opts.bootstrap > 0).then(|| bootstrap(&sel, &rule, opts));
    Ok(StateFit {
        state: set.state.clone(),
        sigma: set.sigma,
        eta: set.sigma.eta(),
        basis: sel.basis,
        n_probes: set.samples.len(),
        n_converged: set.n_converged(),
        used: sel.indices.clone(),
        rule_fit: rule,
        k2_over_k1,
        linear,
        elastic,
        k2_bins,
        bootstrap,
    })
}

/// `K1·M̂1` as the in-plane probes alone give it: the hinge of `N̂1:dε_p`
/// (with the `N̂1` of the default fit, from every used probe) over the used
/// probes with `in_ring` set (those with `dσ_q = 0`) gives `K1·M̂1_d` and
/// `K1·M̂1_s`; the probe `pole` (a pure `dσ_q`), where given and used, gives
/// `K1·M̂1_q = N̂1:dε_p/|dσ_q|`, and without it `M̂1_q` is 0. `in_ring` has
/// one flag per probe of `set`. This is the reading of the source's Fig. 6,
/// where a straight line fits the in-plane probes; beside the default fit
/// it shows how much of `K1` the out-of-plane probes carry.
pub fn fit_in_plane_ring(
    set: &ProbeSet,
    in_ring: &[bool],
    pole: Option<usize>,
    use_unconverged: bool,
) -> Result<Components, FitError> {
    if in_ring.len() != set.samples.len() {
        return Err(FitError::InvalidOption {
            name: "in_ring",
            reason: "must have one flag per probe of the set",
        });
    }
    let sel = set.selection(use_unconverged)?;
    let n1 = fit_flow_direction(&sel.deps_p)?.n1;
    let ring: Vec<usize> = (0..sel.len())
        .filter(|&k| in_ring[sel.indices[k]])
        .collect();
    if ring.len() < MIN_PROBES {
        return Err(FitError::TooFewProbes {
            fit: "in-plane ring",
            needed: MIN_PROBES,
            got: ring.len(),
        });
    }
    let x: Vec<Components> = ring
        .iter()
        .map(|&k| {
            let s = sel.dsigma[k];
            Components::new(s.d, s.s, 0.0)
        })
        .collect();
    let y: Vec<f64> = ring.iter().map(|&k| n1.dot(&sel.deps_p[k])).collect();
    let h = fit_hinge_exhaustive(&x, &y, true)?;
    let gq = pole
        .and_then(|p| sel.indices.iter().position(|&i| i == p))
        .map_or(0.0, |k| n1.dot(&sel.deps_p[k]) / sel.dsigma[k].q.abs());
    Ok(Components::new(h.g.d, h.g.s, gq))
}

/// `K2` per bin of `λ = <M̂1:dσ̂>`: the unloading zone of the fit, then
/// `count` equal bins of `(0, 1]`.
fn bins(sel: &Selection, fit: &RuleFit, count: usize) -> Vec<K2Bin> {
    if count == 0 {
        return Vec::new();
    }
    let m1 = fit.hinge.m1;
    let lambda: Vec<f64> = sel
        .dsigma
        .iter()
        .map(|s| {
            let x = Components::new(s.d, s.s, s.q.abs());
            (m1.dot(&x) / x.norm()).clamp(0.0, 1.0)
        })
        .collect();
    let fit_bin = |zone: Zone, lo: f64, hi: f64, member: &dyn Fn(usize) -> bool| {
        let idx: Vec<usize> = (0..sel.len()).filter(|&i| member(i)).collect();
        let f = out_of_plane_slope("k2_bin", sel, &idx).ok();
        K2Bin {
            zone,
            lo,
            hi,
            n: idx.len(),
            k2: f.as_ref().map(|f| f.slope),
            r2: f.and_then(|f| f.r2),
        }
    };
    let loading = &fit.hinge.loading;
    let mut out = vec![fit_bin(Zone::Unloading, 0.0, 0.0, &|i| !loading[i])];
    let width = 1.0 / count as f64;
    for b in 0..count {
        let (lo, hi) = (
            b as f64 * width,
            if b + 1 == count {
                1.0
            } else {
                (b + 1) as f64 * width
            },
        );
        let first = b == 0;
        out.push(fit_bin(Zone::Loading, lo, hi, &|i| {
            loading[i] && (lambda[i] > lo || (first && lambda[i] >= lo)) && lambda[i] <= hi
        }));
    }
    out
}

/// The percentile `p ∈ [0, 1]` of sorted values (linear interpolation).
fn percentile(sorted: &[f64], p: f64) -> f64 {
    let h = p * (sorted.len() - 1) as f64;
    let lo = h.floor() as usize;
    let hi = (lo + 1).min(sorted.len() - 1);
    sorted[lo] + (h - lo as f64) * (sorted[hi] - sorted[lo])
}

fn bootstrap(sel: &Selection, full: &RuleFit, opts: &FitOptions) -> Bootstrap {
    let mut rng = ChaCha8Rng::seed_from_u64(opts.seed);
    let n = sel.len();
    // Nine series: k1, k2, k2/k1, m1 (d, s, q), n1 (d, s, q); n1.q is 0 by construction.
    let mut series: Vec<Vec<f64>> = (0..9).map(|_| Vec::with_capacity(opts.bootstrap)).collect();
    let mut failed = 0;
    for _ in 0..opts.bootstrap {
        let picks: Vec<usize> = (0..n).map(|_| rng.random_range(0..n)).collect();
        let re = sel.resample(&picks);
        match fit_rule_on(&re, full.form, opts.max_iterations, Some(full.hinge.g)) {
            Ok(f) => {
                let ratio = f.k2 / f.hinge.k1;
                if !ratio.is_finite() {
                    failed += 1;
                    continue;
                }
                let (m, d) = (f.hinge.m1, f.direction.n1);
                for (s, v) in series
                    .iter_mut()
                    .zip([f.hinge.k1, f.k2, ratio, m.d, m.s, m.q, d.d, d.s, d.q])
                {
                    s.push(v);
                }
            }
            Err(_) => failed += 1,
        }
    }
    let intervals = (series[0].len() >= 2).then(|| {
        let a = (1.0 - opts.confidence) / 2.0;
        let iv: Vec<[f64; 2]> = series
            .iter_mut()
            .map(|s| {
                s.sort_by(f64::total_cmp);
                [percentile(s, a), percentile(s, 1.0 - a)]
            })
            .collect();
        Intervals {
            k1: iv[0],
            k2: iv[1],
            k2_over_k1: iv[2],
            m1: [iv[3], iv[4], iv[5]],
            n1: [iv[6], iv[7], iv[8]],
        }
    });
    Bootstrap {
        resamples: opts.bootstrap,
        failed,
        seed: opts.seed,
        confidence: opts.confidence,
        intervals,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn percentiles_interpolate() {
        let v = [1.0, 2.0, 3.0, 4.0, 5.0];
        assert_eq!(percentile(&v, 0.0), 1.0);
        assert_eq!(percentile(&v, 1.0), 5.0);
        assert_eq!(percentile(&v, 0.5), 3.0);
        assert!((percentile(&v, 0.125) - 1.5).abs() < 1e-15);
    }

    #[test]
    fn options_are_checked() {
        let bad = FitOptions {
            confidence: 1.0,
            ..FitOptions::default()
        };
        assert!(matches!(
            bad.validate(),
            Err(FitError::InvalidOption {
                name: "confidence",
                ..
            })
        ));
        let nan = FitOptions {
            confidence: f64::NAN,
            ..FitOptions::default()
        };
        assert!(nan.validate().is_err());
        let zero = FitOptions {
            max_iterations: 0,
            ..FitOptions::default()
        };
        assert!(zero.validate().is_err());
        assert!(FitOptions::default().validate().is_ok());
    }
}
