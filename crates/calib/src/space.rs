//! The calibration of the flow rule of a 3D state,
//! `dε_p = Σᵢ Kᵢ·N̂ᵢ·<M̂ᵢ:dσ̃> + K_q·dσ_q` (`plasticity::flow3`), from its
//! probes on the principal frame `(d̂, ŝ, ŵ, q̂₂₃, q̂₁₃, q̂₁₂)`.
//!
//! - **A coaxial mechanism** is fitted as in the plane: its flow direction
//!   `N̂` is the total-least-squares line of the coaxial plastic strains
//!   `(dε_p,d, dε_p,s, dε_p,w)`, signed so that the probes' projections on
//!   it sum to a positive number, and `g = K·M̂` the hinge regression of
//!   `y = N̂·dε_p` on `dσ̃` (six components, or the three coaxial ones for a
//!   form whose loading direction is coaxial), by the descent of
//!   [`crate::fit_hinge`] from its starts (in six unknowns no exhaustive
//!   search over zones is affordable).
//! - **A second mechanism** is fitted the same way to what the first leaves
//!   of the coaxial strains, and the two are then refitted in turn, each to
//!   the strains less the other's, until they settle (at most
//!   [`BACKFIT_ROUNDS`] rounds).
//! - **The non-coaxial moduli** `K_q` are the least squares of the plastic
//!   shears on the shear increments over every probe: all nine terms
//!   ([`NonCoaxialForm::Full`], fitted together with the shears `t` each
//!   mechanism's flow brings), one modulus for every plane
//!   ([`NonCoaxialForm::Scalar`]) or none.
//!
//! [`bootstrap_space`] resamples the probes for intervals of every
//! parameter.

use plasticity::flow3::loading_measure;
use plasticity::{SpaceMechanism, SpaceRule};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::hinge::{HingeStatus, hinge, hinge_from};
use crate::lstsq::{principal_axis_n, solve};
use crate::{FitError, NEGLIGIBLE_STRAIN};

/// The most rounds of refits of two coaxial mechanisms, each to the
/// strains less the other's; they end earlier where a round changes no
/// parameter by more than `1e-10` of its scale.
pub const BACKFIT_ROUNDS: usize = 100;

/// One probe of a 3D state on its principal frame: the achieved stress
/// increment and the plastic strain increment, each as
/// `(d, s, w, q₂₃, q₁₃, q₁₂)`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SpaceSample {
    /// `dσ` on the frame.
    pub dsigma: [f64; 6],
    /// `dε_p` on the frame.
    pub deps_p: [f64; 6],
}

/// The non-coaxial part of a form.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum NonCoaxialForm {
    /// `K_q = 0`: a coaxial rule.
    None,
    /// `K_q = K₂·I`: one modulus for the three planes.
    Scalar,
    /// All nine terms of `K_q`, the coupling between planes fitted.
    Full,
}

/// Which form of the 3D rule to fit.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct SpaceForm {
    /// Coaxial mechanisms, 1 or 2.
    pub mechanisms: usize,
    /// The loading directions have shear components (acting on `|dσ_qₖ|`);
    /// else they are coaxial.
    pub shear_loading: bool,
    /// The non-coaxial part.
    pub noncoaxial: NonCoaxialForm,
}

impl SpaceForm {
    /// The rule: one mechanism whose loading direction has shear parts,
    /// and the full `K_q`.
    pub const RULE: SpaceForm = SpaceForm {
        mechanisms: 1,
        shear_loading: true,
        noncoaxial: NonCoaxialForm::Full,
    };
    /// The same with two coaxial mechanisms.
    pub const TWO_MECHANISMS: SpaceForm = SpaceForm {
        mechanisms: 2,
        shear_loading: true,
        noncoaxial: NonCoaxialForm::Full,
    };
    /// Classical coaxial plasticity: one mechanism, coaxial loading
    /// direction, `K_q = 0`.
    pub const COAXIAL: SpaceForm = SpaceForm {
        mechanisms: 1,
        shear_loading: false,
        noncoaxial: NonCoaxialForm::None,
    };
    /// Tsutsumi & Hashiguchi's form in 3D: a coaxial loading direction (so
    /// that shear increments cause no coaxial plastic strain) and one
    /// non-coaxial modulus for every plane.
    pub const HASHIGUCHI: SpaceForm = SpaceForm {
        mechanisms: 1,
        shear_loading: false,
        noncoaxial: NonCoaxialForm::Scalar,
    };
}

/// The fit of one coaxial mechanism.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SpaceMechanismFit {
    /// The mechanism.
    pub mechanism: SpaceMechanism,
    /// Share of the squared coaxial strains (of what the mechanism was
    /// fitted to) along `N̂`.
    pub line_fraction: f64,
    /// Probes in its loading zone.
    pub n_loading: usize,
    /// How its hinge regression ended.
    pub status: HingeStatus,
}

/// A fitted 3D rule.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SpaceRuleFit {
    /// The form fitted.
    pub form: SpaceForm,
    /// The rule.
    pub rule: SpaceRule,
    /// Each mechanism's fit.
    pub mechanisms: Vec<SpaceMechanismFit>,
    /// Probes fitted.
    pub n: usize,
}

/// The mechanism of the hinge regression `y ≈ <g·x>` along `n`, `x` the
/// loading measures, or the coaxial part of them only.
fn mechanism(
    x: &[[f64; 6]],
    strains: &[[f64; 3]],
    shear_loading: bool,
    max_iterations: usize,
    warm: Option<&SpaceMechanism>,
) -> Result<SpaceMechanismFit, FitError> {
    let (mut n, sv) = principal_axis_n("n", strains)?.ok_or(FitError::NoLoadingProbes {
        loading: 0,
        needed: 1,
    })?;
    let along = |e: &[f64; 3]| n[0] * e[0] + n[1] * e[1] + n[2] * e[2];
    if strains.iter().map(along).sum::<f64>() < 0.0 {
        n = n.map(|v| -v);
    }
    let y: Vec<f64> = strains
        .iter()
        .map(|e| n[0] * e[0] + n[1] * e[1] + n[2] * e[2])
        .collect();
    let total: f64 = sv.iter().map(|s| s * s).sum();
    let line_fraction = if total > 0.0 {
        sv[0] * sv[0] / total
    } else {
        1.0
    };
    // From a warm start alone where one is given and its zone holds
    // enough probes; else from every start of the descent.
    fn run<const N: usize>(
        x: &[[f64; N]],
        y: &[f64],
        max_iterations: usize,
        warm: Option<[f64; N]>,
    ) -> Result<crate::hinge::Run<N>, FitError> {
        match warm.map(|w| hinge_from(x, y, max_iterations, w)) {
            Some(Ok(r)) => Ok(r),
            _ => hinge(x, y, max_iterations, warm),
        }
    }
    let (g, mask, status): ([f64; 6], Vec<bool>, HingeStatus) = if shear_loading {
        let w = warm.map(|m| m.m.map(|v| v * m.k));
        let run = run::<6>(x, &y, max_iterations, w)?;
        (run.g, run.mask, run.status)
    } else {
        let xs: Vec<[f64; 3]> = x.iter().map(|a| [a[0], a[1], a[2]]).collect();
        let w = warm.map(|m| [m.m[0] * m.k, m.m[1] * m.k, m.m[2] * m.k]);
        let run = run::<3>(&xs, &y, max_iterations, w)?;
        let g = run.g;
        ([g[0], g[1], g[2], 0.0, 0.0, 0.0], run.mask, run.status)
    };
    let k = g.iter().map(|v| v * v).sum::<f64>().sqrt();
    if !(k.is_finite() && k > 0.0) {
        return Err(FitError::NonFiniteResult { field: "k, m" });
    }
    Ok(SpaceMechanismFit {
        mechanism: SpaceMechanism {
            k,
            n,
            m: g.map(|v| v / k + 0.0),
            t: [0.0; 3],
        },
        line_fraction,
        n_loading: mask.iter().filter(|&&a| a).count(),
        status,
    })
}

/// The coaxial strains of `samples` less the mechanisms `others`' share.
fn coaxial_less(samples: &[SpaceSample], others: &[&SpaceMechanism]) -> Vec<[f64; 3]> {
    samples
        .iter()
        .map(|s| {
            let mut e = [s.deps_p[0], s.deps_p[1], s.deps_p[2]];
            for m in others {
                let l = m.k * m.loading(&s.dsigma).max(0.0);
                for (v, n) in e.iter_mut().zip(m.n) {
                    *v -= l * n;
                }
            }
            e
        })
        .collect()
}

/// The non-coaxial part of `form` over `samples`: `K_q` and, for the full
/// form, the shears `t` of each mechanism's flow, fitted together (the
/// plastic shears on the mechanisms' loading `Kᵢ<M̂ᵢ:dσ̃>` and the shear
/// increments), so that the shears a mechanism's flow brings are not read
/// as coupling between planes.
fn noncoaxial(
    samples: &[SpaceSample],
    form: NonCoaxialForm,
    mechanisms: &mut [SpaceMechanismFit],
) -> Result<[[f64; 3]; 3], FitError> {
    let xq: Vec<[f64; 3]> = samples
        .iter()
        .map(|s| [s.dsigma[3], s.dsigma[4], s.dsigma[5]])
        .collect();
    let yq: Vec<[f64; 3]> = samples
        .iter()
        .map(|s| [s.deps_p[3], s.deps_p[4], s.deps_p[5]])
        .collect();
    let lambda = |m: &SpaceMechanism, s: &SpaceSample| m.k * m.loading(&s.dsigma).max(0.0);
    Ok(match form {
        NonCoaxialForm::None => [[0.0; 3]; 3],
        NonCoaxialForm::Scalar => {
            let (mut xy, mut xx) = (0.0, 0.0);
            for (x, y) in xq.iter().zip(&yq) {
                for k in 0..3 {
                    xy += x[k] * y[k];
                    xx += x[k] * x[k];
                }
            }
            if xx <= 0.0 {
                return Err(FitError::RankDeficient {
                    fit: "kq",
                    rank: 0,
                    needed: 1,
                });
            }
            let k = xy / xx;
            [[k, 0.0, 0.0], [0.0, k, 0.0], [0.0, 0.0, k]]
        }
        NonCoaxialForm::Full => {
            // Row i: yq_i = [λ…, xq_i]·X; K_q = the last three rows of X,
            // transposed, and t of mechanism m its row m.
            fn joint<const N: usize>(
                samples: &[SpaceSample],
                xq: &[[f64; 3]],
                yq: &[[f64; 3]],
                mechs: &mut [SpaceMechanismFit],
                lambda: impl Fn(&SpaceMechanism, &SpaceSample) -> f64,
            ) -> Result<[[f64; 3]; 3], FitError> {
                let l = N - 3;
                let a: Vec<[f64; N]> = samples
                    .iter()
                    .zip(xq)
                    .map(|(s, x)| {
                        std::array::from_fn(|c| {
                            if c < l {
                                lambda(&mechs[c].mechanism, s)
                            } else {
                                x[c - l]
                            }
                        })
                    })
                    .collect();
                let x = solve::<N, 3>("kq", &a, yq)?.x;
                for (c, m) in mechs.iter_mut().enumerate() {
                    m.mechanism.t = x[c];
                }
                Ok(std::array::from_fn(|j| {
                    std::array::from_fn(|k| x[l + k][j])
                }))
            }
            match mechanisms.len() {
                1 => joint::<4>(samples, &xq, &yq, mechanisms, lambda)?,
                _ => joint::<5>(samples, &xq, &yq, mechanisms, lambda)?,
            }
        }
    })
}

/// Fits the rule of `form` to `samples` (every one of them; pick the
/// converged probes before). `warm`, the fit of a larger set of the same
/// state, adds its loading directions as starts of the hinge regressions
/// (the bootstrap's resamples start there).
///
/// Errors: [`FitError::TooFewProbes`] (fewer than six probes),
/// [`FitError::NonFinite`], [`FitError::NoLoadingProbes`] (no coaxial
/// plastic strain above [`NEGLIGIBLE_STRAIN`] of the largest strain, or no
/// zone of enough independent probes), [`FitError::RankDeficient`]
/// (directions that do not span the loading measures, or no shear probe
/// for `K_q`), [`FitError::InvalidOption`] (a form of other than one or two
/// mechanisms).
pub fn fit_space_rule(
    samples: &[SpaceSample],
    form: SpaceForm,
    max_iterations: usize,
    warm: Option<&SpaceRule>,
) -> Result<SpaceRuleFit, FitError> {
    if !(1..=2).contains(&form.mechanisms) {
        return Err(FitError::InvalidOption {
            name: "mechanisms",
            reason: "a 3D rule is fitted with one or two coaxial mechanisms",
        });
    }
    if samples.len() < 6 {
        return Err(FitError::TooFewProbes {
            fit: "space",
            needed: 6,
            got: samples.len(),
        });
    }
    if let Some(index) = samples.iter().position(|s| {
        !(s.dsigma.iter().all(|v| v.is_finite()) && s.deps_p.iter().all(|v| v.is_finite()))
    }) {
        return Err(FitError::NonFinite {
            index,
            field: "dsigma, deps_p",
        });
    }
    let scale = samples
        .iter()
        .flat_map(|s| s.deps_p)
        .fold(0.0_f64, |m, v| m.max(v.abs()));
    let coaxial = samples
        .iter()
        .map(|s| s.deps_p[..3].iter().map(|v| v * v).sum::<f64>().sqrt())
        .fold(0.0_f64, f64::max);
    if coaxial <= NEGLIGIBLE_STRAIN * scale || scale == 0.0 {
        return Err(FitError::NoLoadingProbes {
            loading: 0,
            needed: 1,
        });
    }
    let x: Vec<[f64; 6]> = samples.iter().map(|s| loading_measure(&s.dsigma)).collect();
    let warm_of = |i: usize| warm.and_then(|w| w.mechanisms.get(i));
    let first = mechanism(
        &x,
        &coaxial_less(samples, &[]),
        form.shear_loading,
        max_iterations,
        warm_of(0),
    )?;
    let mut fits = vec![first];
    if form.mechanisms == 2 {
        let second = mechanism(
            &x,
            &coaxial_less(samples, &[&fits[0].mechanism]),
            form.shear_loading,
            max_iterations,
            warm_of(1),
        )?;
        fits.push(second);
        for _ in 0..BACKFIT_ROUNDS {
            let before = parameters_of(&fits);
            for i in 0..2 {
                let other = fits[1 - i].mechanism;
                let start = fits[i].mechanism;
                fits[i] = mechanism(
                    &x,
                    &coaxial_less(samples, &[&other]),
                    form.shear_loading,
                    max_iterations,
                    Some(&start),
                )?;
            }
            let after = parameters_of(&fits);
            let moved = before
                .iter()
                .zip(&after)
                .map(|(a, b)| (a - b).abs() / a.abs().max(1.0))
                .fold(0.0_f64, f64::max);
            if moved <= 1e-10 {
                break;
            }
        }
    }
    let kq = noncoaxial(samples, form.noncoaxial, &mut fits)?;
    if !kq.iter().flatten().all(|v| v.is_finite()) {
        return Err(FitError::NonFiniteResult { field: "kq" });
    }
    Ok(SpaceRuleFit {
        form,
        rule: SpaceRule {
            mechanisms: fits.iter().map(|f| f.mechanism).collect(),
            kq,
        },
        mechanisms: fits,
        n: samples.len(),
    })
}

fn parameters_of(fits: &[SpaceMechanismFit]) -> Vec<f64> {
    parameters(&SpaceRule {
        mechanisms: fits.iter().map(|f| f.mechanism).collect(),
        kq: [[0.0; 3]; 3],
    })
}

/// The parameters of a fitted rule as one flat list, in the order of
/// [`parameter_names`]: `K`, `N̂`, `M̂` and `t` of each mechanism, then the
/// nine terms of `K_q` by rows.
pub fn parameters(rule: &SpaceRule) -> Vec<f64> {
    let mut out = Vec::new();
    for m in &rule.mechanisms {
        out.push(m.k);
        out.extend(m.n);
        out.extend(m.m);
        out.extend(m.t);
    }
    out.extend(rule.kq.iter().flatten());
    out
}

/// The names of [`parameters`] for `mechanisms` mechanisms.
pub fn parameter_names(mechanisms: usize) -> Vec<String> {
    let mut out = Vec::new();
    // The first mechanism is "1", the second "1b": K2 is the non-coaxial
    // modulus, in 3D as in the plane (the diagonal of K_q).
    for i in ["1", "1b"].into_iter().take(mechanisms) {
        out.push(format!("k{i}"));
        for c in ["d", "s", "w"] {
            out.push(format!("n{i}_{c}"));
        }
        for c in ["d", "s", "w", "q23", "q13", "q12"] {
            out.push(format!("m{i}_{c}"));
        }
        for c in ["q23", "q13", "q12"] {
            out.push(format!("t{i}_{c}"));
        }
    }
    for j in ["23", "13", "12"] {
        for k in ["23", "13", "12"] {
            out.push(format!("kq_{j}_{k}"));
        }
    }
    out
}

/// Percentile intervals of every parameter of a fit from resamples of its
/// probes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SpaceBootstrap {
    /// Resamples asked for.
    pub resamples: usize,
    /// Resamples that could be fitted.
    pub fitted: usize,
    /// Confidence level.
    pub confidence: f64,
    /// Per parameter of [`parameters`]: `[low, high]` (none where no
    /// resample could be fitted).
    pub intervals: Vec<Option<[f64; 2]>>,
}

/// Refits `full`'s form to `resamples` resamples of `samples` drawn with
/// replacement (ChaCha8 from `seed`), each started from `full`'s rule, and
/// gives the percentile interval of every parameter at `confidence`.
pub fn bootstrap_space(
    samples: &[SpaceSample],
    full: &SpaceRuleFit,
    resamples: usize,
    seed: u64,
    confidence: f64,
    max_iterations: usize,
) -> SpaceBootstrap {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let n = samples.len();
    let mut draws: Vec<Vec<f64>> = Vec::new();
    let mut pick = Vec::with_capacity(n);
    for _ in 0..resamples {
        pick.clear();
        pick.extend((0..n).map(|_| samples[rng.random_range(0..n)]));
        if let Ok(f) = fit_space_rule(&pick, full.form, max_iterations, Some(&full.rule)) {
            draws.push(parameters(&f.rule));
        }
    }
    let count = parameters(&full.rule).len();
    let tail = (1.0 - confidence) / 2.0;
    let intervals = (0..count)
        .map(|k| {
            let mut v: Vec<f64> = draws.iter().map(|d| d[k]).collect();
            v.sort_by(f64::total_cmp);
            if v.is_empty() {
                return None;
            }
            let at = |p: f64| v[((p * (v.len() - 1) as f64).round() as usize).min(v.len() - 1)];
            Some([at(tail), at(1.0 - tail)])
        })
        .collect();
    SpaceBootstrap {
        resamples,
        fitted: draws.len(),
        confidence,
        intervals,
    }
}

/// The calibration of one 3D state (a row of a 3D run's `RUN/fits.json`):
/// the rule with the number of coaxial mechanisms of lower out-of-sample
/// error, in the stiffness units `K·k̄/d̄` (stresses read as `σ·d̄/k̄`, so
/// that 2D and 3D numbers read alike), with intervals.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SpaceFitRow {
    /// State.
    pub state: String,
    /// Its stress ratio `q/p`.
    pub eta: f64,
    /// Probes fitted.
    pub n: usize,
    /// `k̄/d̄`, the unit the moduli are divided by.
    pub stiffness_unit: f64,
    /// Coaxial mechanisms of the rule: the count of lower out-of-sample
    /// error (one unless two do better).
    pub mechanisms: usize,
    /// The out-of-sample relative error of the rule with one and with two
    /// mechanisms (none where not cross-validated or not fitted).
    pub cv_error: [Option<f64>; 2],
    /// The rule, moduli in `k̄/d̄`.
    pub rule: SpaceRule,
    /// Each mechanism's fit.
    pub fits: Vec<SpaceMechanismFit>,
    /// The parameters' names ([`parameter_names`]).
    pub names: Vec<String>,
    /// Their values ([`parameters`]), moduli in `k̄/d̄`.
    pub values: Vec<f64>,
    /// Their bootstrap intervals, moduli in `k̄/d̄`.
    pub intervals: SpaceBootstrap,
    /// `K_q`'s diagonal over `K1`: the significance of each plane's
    /// non-coaxial flow.
    pub k2_over_k1: [f64; 3],
    /// The largest off-diagonal term of `K_q` over the mean of its
    /// diagonal: the coupling between planes.
    pub coupling: f64,
    /// Off-diagonal terms whose interval excludes zero.
    pub coupled_terms: Vec<String>,
}

/// The `folds`-fold cross-validation of `form` over the directions: probe
/// `j` is in fold `j mod folds`, and each fold's probes are given to
/// `visit` with the rule fitted to the other folds' (every probe once, by
/// a rule that never saw it).
pub fn cross_validate_with(
    samples: &[SpaceSample],
    form: SpaceForm,
    folds: usize,
    max_iterations: usize,
    mut visit: impl FnMut(&SpaceRule, &SpaceSample),
) -> Result<(), FitError> {
    if folds < 2 {
        return Err(FitError::InvalidOption {
            name: "cv_folds",
            reason: "a cross-validation has at least 2 folds",
        });
    }
    for f in 0..folds {
        let train: Vec<SpaceSample> = samples
            .iter()
            .enumerate()
            .filter(|(j, _)| j % folds != f)
            .map(|(_, s)| *s)
            .collect();
        let fit = fit_space_rule(&train, form, max_iterations, None)?;
        for s in samples.iter().skip(f).step_by(folds) {
            visit(&fit.rule, s);
        }
    }
    Ok(())
}

/// The relative out-of-sample error `sqrt(Σ|dε_p,pred − dε_p|²/Σ|dε_p|²)`
/// of `form` ([`cross_validate_with`]).
pub fn cross_validated_error(
    samples: &[SpaceSample],
    form: SpaceForm,
    folds: usize,
    max_iterations: usize,
) -> Result<f64, FitError> {
    let (mut e, mut m) = (0.0, 0.0);
    cross_validate_with(samples, form, folds, max_iterations, |rule, s| {
        let p = rule.on_frame(&s.dsigma);
        e += (0..6).map(|k| (p[k] - s.deps_p[k]).powi(2)).sum::<f64>();
        m += s.deps_p.iter().map(|v| v * v).sum::<f64>();
    })?;
    Ok((e / m).sqrt())
}

/// The whole calibration of a 3D state: the rule with one and with two
/// coaxial mechanisms, the count of lower out-of-sample error over
/// `opts.cv_folds` folds kept (one without cross-validation, or where two
/// cannot be fitted), its bootstrap intervals, all in `k̄/d̄`
/// (`stiffness_unit`).
pub fn fit_space_state(
    state: &str,
    eta: f64,
    samples: &[SpaceSample],
    stiffness_unit: f64,
    opts: &crate::FitOptions,
) -> Result<SpaceFitRow, FitError> {
    opts.validate()?;
    let one = fit_space_rule(samples, SpaceForm::RULE, opts.max_iterations, None)?;
    let two = fit_space_rule(
        samples,
        SpaceForm::TWO_MECHANISMS,
        opts.max_iterations,
        None,
    );
    let cv = |form| {
        (opts.cv_folds >= 2)
            .then(|| cross_validated_error(samples, form, opts.cv_folds, opts.max_iterations).ok())
            .flatten()
    };
    let cv_error = [cv(SpaceForm::RULE), cv(SpaceForm::TWO_MECHANISMS)];
    let chosen = match (&two, cv_error) {
        (Ok(t), [Some(a), Some(b)]) if b < a => t.clone(),
        _ => one,
    };
    let boot = bootstrap_space(
        samples,
        &chosen,
        opts.bootstrap,
        opts.seed,
        opts.confidence,
        opts.max_iterations,
    );
    let names = parameter_names(chosen.form.mechanisms);
    let scaled = |name: &str, v: f64| {
        if name.starts_with('k') {
            v * stiffness_unit
        } else {
            v
        }
    };
    let values: Vec<f64> = names
        .iter()
        .zip(parameters(&chosen.rule))
        .map(|(n, v)| scaled(n, v))
        .collect();
    let intervals = SpaceBootstrap {
        intervals: names
            .iter()
            .zip(&boot.intervals)
            .map(|(n, iv)| iv.map(|[a, b]| [scaled(n, a), scaled(n, b)]))
            .collect(),
        ..boot
    };
    let mut rule = chosen.rule.clone();
    for m in &mut rule.mechanisms {
        m.k *= stiffness_unit;
    }
    for v in rule.kq.iter_mut().flatten() {
        *v *= stiffness_unit;
    }
    let k1 = rule.mechanisms[0].k;
    let diag = [rule.kq[0][0], rule.kq[1][1], rule.kq[2][2]];
    let mean = diag.iter().map(|v| v.abs()).sum::<f64>() / 3.0;
    let mut off = 0.0_f64;
    let mut coupled_terms = Vec::new();
    for j in 0..3 {
        for k in 0..3 {
            if j == k {
                continue;
            }
            off = off.max(rule.kq[j][k].abs());
            let at = names.len() - 9 + 3 * j + k;
            if let Some([lo, hi]) = intervals.intervals[at] {
                if lo > 0.0 || hi < 0.0 {
                    coupled_terms.push(names[at].clone());
                }
            }
        }
    }
    Ok(SpaceFitRow {
        state: state.to_owned(),
        eta,
        n: samples.len(),
        stiffness_unit,
        mechanisms: chosen.form.mechanisms,
        cv_error,
        fits: chosen.mechanisms,
        names,
        values,
        intervals,
        k2_over_k1: diag.map(|d| d / k1),
        coupling: if mean > 0.0 { off / mean } else { 0.0 },
        coupled_terms,
        rule,
    })
}
