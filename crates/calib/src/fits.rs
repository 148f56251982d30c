//! The building blocks of the calibration: the principal direction of the
//! in-plane plastic strains, the hinge regression of the loading mechanism,
//! the slope through the origin and the constant-compliance fit.
//!
//! **R².** Every report gives `R² = 1 − SSR/SST` with `SST` the sum of
//! squares about the mean of the fitted quantity (summed over components for
//! vector data), the stricter of the two conventions for a fit through the
//! origin. It is `None` where `SST = 0` (nothing to explain), never NaN.

use plasticity::{Compliance, Components, Sym2};
use serde::{Deserialize, Serialize};

use crate::FitError;
use crate::lstsq::{self, solve};

/// `1 − ssr/sst`, or `None` where `sst` is zero.
pub(crate) fn r_squared(ssr: f64, sst: f64) -> Option<f64> {
    let r2 = 1.0 - ssr / sst;
    (sst > 0.0 && r2.is_finite()).then_some(r2)
}

/// Sum of squares of `y` about its mean.
fn centred_ss(y: &[f64]) -> f64 {
    if y.is_empty() {
        return 0.0;
    }
    let mean = y.iter().sum::<f64>() / y.len() as f64;
    y.iter().map(|v| (v - mean).powi(2)).sum()
}

fn check_finite(values: &[f64], field: &'static str) -> Result<(), FitError> {
    match values.iter().position(|v| !v.is_finite()) {
        Some(index) => Err(FitError::NonFinite { index, field }),
        None => Ok(()),
    }
}

/// The flow direction `N̂1`: the total-least-squares line through the origin
/// of the in-plane plastic strains `(dε_d, dε_s)`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct DirectionFit {
    /// `N̂1` in the frame `(d̂, ŝ, q̂)`: unit, in-plane (`q = 0`), signed so
    /// that the projections `N̂1:dε_p` of the probes sum to a positive value
    /// (a loading mechanism produces strain along `+N̂1` only, so this is the
    /// sense in which loading gives positive strain).
    pub n1: Components,
    /// Singular values `σ1 ≥ σ2` of the `n × 2` matrix of in-plane plastic
    /// strains: `σ1²` is the sum of squared projections on the line, `σ2²`
    /// the sum of squared distances from it.
    pub singular_values: [f64; 2],
    /// `σ1²/(σ1² + σ2²)`: the share of the in-plane plastic strain (squared)
    /// that lies along the line, 1 when every strain is parallel to `N̂1`.
    pub line_fraction: f64,
    /// RMS distance of the strains from the line, `σ2/√n`.
    pub rms_distance: f64,
    /// False where the projections sum to exactly zero, so that the sense of
    /// `N̂1` is not determined by the data (it is then the SVD's).
    pub signed: bool,
    /// Number of probes.
    pub n: usize,
}

/// Fits [`DirectionFit`] to in-plane plastic strains (frame components; the
/// `q` components are ignored).
///
/// Errors: [`FitError::NonFinite`] for a non-finite strain (index into
/// `strains`, field `deps_p`); [`FitError::NoLoadingProbes`] where every
/// in-plane plastic strain is zero (no probe loaded the mechanism).
pub fn fit_flow_direction(strains: &[Components]) -> Result<DirectionFit, FitError> {
    if let Some(index) = strains
        .iter()
        .position(|e| !(e.d.is_finite() && e.s.is_finite()))
    {
        return Err(FitError::NonFinite {
            index,
            field: "deps_p",
        });
    }
    let points: Vec<[f64; 2]> = strains.iter().map(|e| [e.d, e.s]).collect();
    let axis = lstsq::principal_axis("n1", &points)?.ok_or(FitError::NoLoadingProbes {
        loading: 0,
        needed: 1,
    })?;
    let [mut a, mut b] = axis.direction;
    let sum: f64 = points.iter().map(|p| a * p[0] + b * p[1]).sum();
    if sum < 0.0 {
        (a, b) = (-a, -b);
    }
    let [s1, s2] = axis.singular_values;
    let total = s1 * s1 + s2 * s2;
    Ok(DirectionFit {
        n1: Components::new(a + 0.0, b + 0.0, 0.0),
        singular_values: axis.singular_values,
        line_fraction: if total > 0.0 { s1 * s1 / total } else { 1.0 },
        rms_distance: s2 / (points.len() as f64).sqrt(),
        signed: sum != 0.0,
        n: points.len(),
    })
}

/// How a hinge regression ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum HingeStatus {
    /// The loading zone is self-consistent: the least-squares `g` of the
    /// probes in the zone puts exactly those probes in the zone. `g` is then
    /// a stationary point of the hinge objective.
    Converged,
    /// The loading zone came back to an assignment seen before without
    /// settling. This is what happens when the minimum of the objective lies
    /// on a kink, with a probe exactly on the boundary of the zone: no
    /// self-consistent zone exists, and the zone flips that probe in and out
    /// while the objective still decreases by ever smaller amounts. The
    /// iterate kept is the best one (the objective never increases), which
    /// is then within the last decrease of the minimum.
    Cycling,
    /// No step along the refit direction lowers the objective although the
    /// zone is not self-consistent (a minimum at a kink of the objective);
    /// the current iterate is kept.
    Stalled,
    /// The iteration cap was reached; the best iterate is kept.
    MaxIterations,
}

/// The loading mechanism `y ≈ <g·x>` fitted by hinge regression.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct HingeFit {
    /// The fitted `g = K1·M̂1` (frame components; `q = 0` where `M̂1` was
    /// forced in-plane).
    pub g: Components,
    /// `K1 = |g|`.
    pub k1: f64,
    /// `M̂1 = g/|g|`.
    pub m1: Components,
    /// Per probe: in the loading zone `g·x > 0` found by the fit.
    pub loading: Vec<bool>,
    /// Number of probes in the loading zone.
    pub n_loading: usize,
    /// R² of the fit (`None` where the `y` do not vary).
    pub r2: Option<f64>,
    /// Residuals `y − <g·x>` per probe.
    pub residuals: Vec<f64>,
    /// RMS of the residuals.
    pub rms_residual: f64,
    /// Condition number of the loading-zone design at the end.
    pub condition: f64,
    /// Iterations of the run kept.
    pub iterations: usize,
    /// How the iteration ended.
    pub status: HingeStatus,
    /// Number of probes.
    pub n: usize,
}

/// Fits `y_i ≈ <g·x_i>` (Macaulay bracket) for `g`, the loading zone
/// `{g·x > 0}` being found by the fit itself.
///
/// With `in_plane`, only the `d` and `s` components of `x` enter (a loading
/// direction forced in-plane, `g.q = 0`).
///
/// **Algorithm** (iterated assignment with backtracking). The objective is
/// `S(g) = Σ (y_i − <g·x_i>)²`. From a start `g`, repeat: take the zone
/// `A = {i : g·x_i > 0}`; solve the linear least squares of `y` on `x` over
/// `A` (faer SVD, rank checked) for `g_A`. If the zone of `g_A` is `A`
/// again, stop: converged. Otherwise step from `g` towards `g_A`, halving the
/// step until `S` decreases (the objective never increases); if no step of
/// at least `2⁻³⁰` decreases it, stop: stalled. If the zone returns to one
/// seen before, stop: cycling. After `max_iterations`, stop. Three starts are
/// run and the one with the lowest `S` kept: the least squares over all
/// probes (this is where collinear directions are refused), over the probes
/// with `y > 0` (the sign of `y` only initialises the zone; the fit then
/// moves it), and `warm` if given.
///
/// Errors: [`FitError::TooFewProbes`] (fewer probes than parameters),
/// [`FitError::RankDeficient`] (`x` do not span the parameter space:
/// collinear or coplanar directions), [`FitError::NoLoadingProbes`] (no run
/// found a zone with enough independent probes, or `g = 0`),
/// [`FitError::NonFinite`], [`FitError::LengthMismatch`].
pub fn fit_hinge(
    x: &[Components],
    y: &[f64],
    in_plane: bool,
    max_iterations: usize,
    warm: Option<Components>,
) -> Result<HingeFit, FitError> {
    if x.len() != y.len() {
        return Err(FitError::LengthMismatch {
            dsigma: x.len(),
            deps: y.len(),
        });
    }
    if max_iterations == 0 {
        return Err(FitError::InvalidOption {
            name: "max_iterations",
            reason: "must be at least 1",
        });
    }
    check_finite(y, "y")?;
    if let Some(index) = x
        .iter()
        .position(|c| !c.to_array().iter().all(|v| v.is_finite()))
    {
        return Err(FitError::NonFinite { index, field: "x" });
    }
    if in_plane {
        let xs: Vec<[f64; 2]> = x.iter().map(|c| [c.d, c.s]).collect();
        let run = hinge(&xs, y, max_iterations, warm.map(|w| [w.d, w.s]))?;
        Ok(run.into_fit(|g| Components::new(g[0], g[1], 0.0), y))
    } else {
        let xs: Vec<[f64; 3]> = x.iter().map(Components::to_array).collect();
        let run = hinge(&xs, y, max_iterations, warm.map(|w| w.to_array()))?;
        Ok(run.into_fit(|g| Components::new(g[0], g[1], g[2]), y))
    }
}

fn dot<const N: usize>(a: &[f64; N], b: &[f64; N]) -> f64 {
    a.iter().zip(b).map(|(p, q)| p * q).sum()
}

/// One run of the hinge iteration.
struct Run<const N: usize> {
    g: [f64; N],
    objective: f64,
    condition: f64,
    iterations: usize,
    status: HingeStatus,
    mask: Vec<bool>,
    residuals: Vec<f64>,
}

impl<const N: usize> Run<N> {
    fn into_fit(self, to_components: impl Fn([f64; N]) -> Components, y: &[f64]) -> HingeFit {
        let g = to_components(self.g);
        let k1 = g.norm();
        // g ≠ 0 is checked by `hinge`.
        let m1 = g * (1.0 / k1);
        let n_loading = self.mask.iter().filter(|&&a| a).count();
        let n = y.len();
        HingeFit {
            g,
            k1,
            m1,
            loading: self.mask,
            n_loading,
            r2: r_squared(self.objective, centred_ss(y)),
            residuals: self.residuals,
            rms_residual: (self.objective / n as f64).sqrt(),
            condition: self.condition,
            iterations: self.iterations,
            status: self.status,
            n,
        }
    }
}

fn hinge<const N: usize>(
    x: &[[f64; N]],
    y: &[f64],
    max_iterations: usize,
    warm: Option<[f64; N]>,
) -> Result<Run<N>, FitError> {
    let n = x.len();
    if n < N {
        return Err(FitError::TooFewProbes {
            fit: "hinge",
            needed: N,
            got: n,
        });
    }
    let yy: Vec<[f64; 1]> = y.iter().map(|&v| [v]).collect();
    let col = |s: lstsq::Solution<N, 1>| -> [f64; N] { std::array::from_fn(|j| s.x[j][0]) };
    let mut starts = vec![col(solve("hinge", x, &yy)?)];
    let (xp, yp): (Vec<[f64; N]>, Vec<[f64; 1]>) = x
        .iter()
        .zip(&yy)
        .filter(|(_, v)| v[0] > 0.0)
        .map(|(a, b)| (*a, *b))
        .unzip();
    if let Ok(s) = solve("hinge", &xp, &yp) {
        starts.push(col(s));
    }
    starts.extend(warm);
    let mut best: Option<Run<N>> = None;
    let mut largest_zone = 0;
    for g0 in starts {
        match iterate(x, y, g0, max_iterations) {
            Ok(run) => {
                let better = best.as_ref().is_none_or(|b| {
                    run.objective < b.objective
                        || (run.objective == b.objective
                            && run.status == HingeStatus::Converged
                            && b.status != HingeStatus::Converged)
                });
                if better {
                    best = Some(run);
                }
            }
            Err(zone) => largest_zone = largest_zone.max(zone),
        }
    }
    let no_loading = FitError::NoLoadingProbes {
        loading: largest_zone,
        needed: N,
    };
    let mut best = best.ok_or(no_loading)?;
    if best.g.iter().all(|&v| v == 0.0) {
        return Err(FitError::NoLoadingProbes {
            loading: 0,
            needed: N,
        });
    }
    best.residuals = x
        .iter()
        .zip(y)
        .map(|(xi, yi)| yi - dot(&best.g, xi).max(0.0))
        .collect();
    Ok(best)
}

/// The iteration from `g0`; `Err(zone size)` where a zone has too few
/// probes or independent directions to refit.
fn iterate<const N: usize>(
    x: &[[f64; N]],
    y: &[f64],
    g0: [f64; N],
    max_iterations: usize,
) -> Result<Run<N>, usize> {
    let mask_of = |g: &[f64; N]| -> Vec<bool> { x.iter().map(|xi| dot(g, xi) > 0.0).collect() };
    let objective = |g: &[f64; N]| -> f64 {
        x.iter()
            .zip(y)
            .map(|(xi, yi)| (yi - dot(g, xi).max(0.0)).powi(2))
            .sum()
    };
    let refit = |mask: &[bool]| -> Result<lstsq::Solution<N, 1>, usize> {
        let (xa, ya): (Vec<[f64; N]>, Vec<[f64; 1]>) = x
            .iter()
            .zip(y)
            .zip(mask)
            .filter(|(_, a)| **a)
            .map(|((xi, yi), _)| (*xi, [*yi]))
            .unzip();
        solve("hinge", &xa, &ya).map_err(|_| xa.len())
    };
    let mut g = g0;
    let mut s = objective(&g);
    let mut mask = mask_of(&g);
    let mut seen: Vec<Vec<bool>> = vec![mask.clone()];
    let mut condition = f64::NAN;
    for it in 1..=max_iterations {
        let sol = refit(&mask)?;
        condition = sol.condition;
        let g_a: [f64; N] = std::array::from_fn(|j| sol.x[j][0]);
        let mask_a = mask_of(&g_a);
        if mask_a == mask {
            return Ok(Run {
                g: g_a,
                objective: objective(&g_a),
                condition,
                iterations: it,
                status: HingeStatus::Converged,
                mask,
                residuals: Vec::new(),
            });
        }
        // Backtracking towards g_A until the objective decreases.
        let mut t = 1.0;
        let next = loop {
            let gt: [f64; N] = std::array::from_fn(|j| g[j] + t * (g_a[j] - g[j]));
            let st = objective(&gt);
            if st < s {
                break Some((gt, st));
            }
            t *= 0.5;
            if t < 2f64.powi(-30) {
                break None;
            }
        };
        let Some((gt, st)) = next else {
            return Ok(Run {
                g,
                objective: s,
                condition,
                iterations: it,
                status: HingeStatus::Stalled,
                mask,
                residuals: Vec::new(),
            });
        };
        (g, s) = (gt, st);
        mask = mask_of(&g);
        if seen.contains(&mask) {
            return Ok(Run {
                g,
                objective: s,
                condition,
                iterations: it,
                status: HingeStatus::Cycling,
                mask,
                residuals: Vec::new(),
            });
        }
        seen.push(mask.clone());
    }
    Ok(Run {
        g,
        objective: s,
        condition,
        iterations: max_iterations,
        status: HingeStatus::MaxIterations,
        mask,
        residuals: Vec::new(),
    })
}

/// A slope through the origin, `y ≈ k·x`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SlopeFit {
    /// The slope `k`.
    pub slope: f64,
    /// R² (`None` where the `y` do not vary).
    pub r2: Option<f64>,
    /// Residuals `y − k·x` per point.
    pub residuals: Vec<f64>,
    /// RMS of the residuals.
    pub rms_residual: f64,
    /// Number of points.
    pub n: usize,
}

/// The least-squares slope through the origin of `y` against `x` (faer), the
/// fit named `fit` in errors.
///
/// Errors: [`FitError::LengthMismatch`], [`FitError::NonFinite`] (field `x`
/// or `y`), [`FitError::TooFewProbes`] (no point),
/// [`FitError::RankDeficient`] (every `x` is zero).
pub fn fit_slope(fit: &'static str, x: &[f64], y: &[f64]) -> Result<SlopeFit, FitError> {
    if x.len() != y.len() {
        return Err(FitError::LengthMismatch {
            dsigma: x.len(),
            deps: y.len(),
        });
    }
    check_finite(x, "x")?;
    check_finite(y, "y")?;
    let a: Vec<[f64; 1]> = x.iter().map(|&v| [v]).collect();
    let b: Vec<[f64; 1]> = y.iter().map(|&v| [v]).collect();
    let slope = solve(fit, &a, &b)?.x[0][0];
    let residuals: Vec<f64> = x.iter().zip(y).map(|(xi, yi)| yi - slope * xi).collect();
    let ssr: f64 = residuals.iter().map(|r| r * r).sum();
    Ok(SlopeFit {
        slope,
        r2: r_squared(ssr, centred_ss(y)),
        rms_residual: (ssr / x.len() as f64).sqrt(),
        residuals,
        n: x.len(),
    })
}

/// A constant compliance `C` fitted to probes: `dε ≈ C·dσ` on Mandel
/// vectors (the incrementally linear model), and the deviations
/// from it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LinearFit {
    /// The fitted compliance (Mandel components).
    pub compliance: Compliance,
    /// R² over all three Mandel components (`None` where the strains do not
    /// vary).
    pub r2: Option<f64>,
    /// `|C − Cᵀ|/(2·|C|)`, 0 for a symmetric compliance (`None` for `C = 0`).
    pub asymmetry: Option<f64>,
    /// Deviations `dε − C·dσ` per probe (Mandel components): the incremental
    /// non-linearity.
    pub residuals: Vec<[f64; 3]>,
    /// `sqrt(Σ|dε − C·dσ|² / Σ|dε|²)` (`None` where every strain is zero).
    pub relative_rms: Option<f64>,
    /// The largest `|dε − C·dσ|` relative to the RMS of `|dε|` (`None` where
    /// every strain is zero).
    pub max_relative_deviation: Option<f64>,
    /// Condition number of the stress-increment design.
    pub condition: f64,
    /// Number of probes.
    pub n: usize,
}

/// Fits the constant compliance `C` with `deps ≈ C·dsigma` (Mandel vectors)
/// by least squares over all pairs (faer SVD).
///
/// Errors: [`FitError::LengthMismatch`]; [`FitError::NonFinite`] naming the
/// index and `dsigma` or `deps`; [`FitError::TooFewProbes`] below 3 probes;
/// [`FitError::RankDeficient`] where the stress increments do not span the
/// three Mandel dimensions.
///
/// ```
/// use calib::fit_linear;
/// use plasticity::{Compliance, Sym2};
/// let c = Compliance::new([[2.0, -0.5, 0.0], [-0.5, 2.0, 0.0], [0.0, 0.0, 2.5]]);
/// let ds: Vec<Sym2> = (0..8)
///     .map(|i| Sym2::new((i as f64).sin(), (i as f64 * 2.1).cos(), 0.3 * (i as f64 - 3.0)))
///     .collect();
/// let de: Vec<Sym2> = ds.iter().map(|d| c.apply(d)).collect();
/// let fit = fit_linear(&ds, &de)?;
/// assert!((fit.compliance - c).norm() < 1e-12);
/// assert!(fit.r2.unwrap() > 1.0 - 1e-12);
/// assert!(fit.asymmetry.unwrap() < 1e-12);
/// # Ok::<(), calib::FitError>(())
/// ```
pub fn fit_linear(dsigma: &[Sym2], deps: &[Sym2]) -> Result<LinearFit, FitError> {
    if dsigma.len() != deps.len() {
        return Err(FitError::LengthMismatch {
            dsigma: dsigma.len(),
            deps: deps.len(),
        });
    }
    for (index, (s, e)) in dsigma.iter().zip(deps).enumerate() {
        if !s.is_finite() {
            return Err(FitError::NonFinite {
                index,
                field: "dsigma",
            });
        }
        if !e.is_finite() {
            return Err(FitError::NonFinite {
                index,
                field: "deps",
            });
        }
    }
    let a: Vec<[f64; 3]> = dsigma.iter().map(|s| s.mandel().0).collect();
    let b: Vec<[f64; 3]> = deps.iter().map(|e| e.mandel().0).collect();
    let sol = solve("linear", &a, &b)?;
    // dεᵀ = dσᵀ·X, so C = Xᵀ.
    let compliance = Compliance::new(std::array::from_fn(|i| {
        std::array::from_fn(|j| sol.x[j][i])
    }));
    let residuals: Vec<[f64; 3]> = dsigma
        .iter()
        .zip(deps)
        .map(|(s, e)| (e.mandel() - compliance.apply_mandel(&s.mandel())).0)
        .collect();
    let n = dsigma.len();
    let ssr: f64 = residuals.iter().flatten().map(|r| r * r).sum();
    let sst: f64 = (0..3)
        .map(|k| centred_ss(&b.iter().map(|v| v[k]).collect::<Vec<_>>()))
        .sum();
    let ss: f64 = b.iter().flatten().map(|v| v * v).sum();
    let rms = (ss / n as f64).sqrt();
    let max_dev = residuals
        .iter()
        .map(|r| r[0].hypot(r[1]).hypot(r[2]))
        .fold(0.0_f64, f64::max);
    Ok(LinearFit {
        compliance,
        r2: r_squared(ssr, sst),
        asymmetry: compliance.asymmetry(),
        relative_rms: (ss > 0.0).then(|| (ssr / ss).sqrt()),
        max_relative_deviation: (rms > 0.0).then(|| max_dev / rms),
        residuals,
        condition: sol.condition,
        n,
    })
}
