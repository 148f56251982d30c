//! The hinge regression of the loading mechanism: `y ≈ <g·x>` (Macaulay
//! bracket) with the loading zone `{g·x > 0}` found by the fit itself.
//!
//! **The objective.** `S(g) = Σ (y_i − <g·x_i>)²` is continuous, and on the
//! region of each *loading zone* `A` (the cone of the `g` with `g·x_i > 0`
//! exactly for `i ∈ A`) it equals the quadratic
//! `S_A(g) = Σ_{i∈A} (y_i − g·x_i)² + Σ_{i∉A} y_i²`. Its minimum is the
//! least, over the zones, of the minimum of `S_A` on the closure of the
//! zone's region. Two things make that harder than a least squares:
//!
//! - The minimum need not be a stationary point of any `S_A`. A probe with
//!   `y_i < 0` gives `S` a convex kink on the plane `g·x_i = 0`, and the
//!   minimum can lie on it. Then neither zone, with the probe nor without
//!   it, is self-consistent: the least squares of the zone with the probe
//!   puts it outside, the one without puts it inside, and an iteration that
//!   only refits zones flips the probe in and out for ever.
//! - `S` is not convex (a probe with `y_i > 0` gives a concave kink), so it
//!   can have several local minima, and which one a descent finds depends
//!   on where it starts.
//!
//! The fit therefore ends with an exact search over zones (the second phase
//! of [`fit_hinge`]), which stops only where no neighbouring zone has a
//! lower minimum, and it runs from several starts.

use plasticity::Components;
use serde::{Deserialize, Serialize};

use crate::FitError;
use crate::fits::{centred_ss, check_finite, r_squared};
use crate::lstsq::{self, solve};

/// How a hinge regression ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum HingeStatus {
    /// The minimum is inside its loading zone (no probe on the boundary
    /// `g·x = 0`): the least squares of the zone's probes puts exactly those
    /// probes in the zone, and `g` is a stationary point, a local minimum,
    /// of the objective.
    Converged,
    /// The minimum lies on the boundary of its loading zone, with probes
    /// exactly on `g·x = 0` (a kink of the objective), and no neighbouring
    /// zone — the same zone with any of those probes moved across the
    /// boundary — has a lower minimum: a local minimum all the same.
    /// (Files written before this check existed said `cycling` or `stalled`
    /// for such ends, unchecked; they read as this status.)
    #[serde(alias = "cycling", alias = "stalled")]
    Boundary,
    /// The iteration cap was reached before a minimum was verified; the
    /// lowest iterate is kept.
    MaxIterations,
}

impl HingeStatus {
    /// Whether the run verified that it ended at a local minimum.
    pub fn is_minimum(self) -> bool {
        matches!(self, HingeStatus::Converged | HingeStatus::Boundary)
    }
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
    /// Per probe: in the loading zone `g·x > 0` of the fitted `g`.
    pub loading: Vec<bool>,
    /// Number of probes in the loading zone.
    pub n_loading: usize,
    /// R² of the fit (`None` where the `y` do not vary).
    pub r2: Option<f64>,
    /// Residuals `y − <g·x>` per probe.
    pub residuals: Vec<f64>,
    /// RMS of the residuals.
    pub rms_residual: f64,
    /// The objective `S = Σ (y − <g·x>)²` at the fitted `g`.
    #[serde(default)]
    pub objective: f64,
    /// Condition number of the loading-zone design at the end.
    pub condition: f64,
    /// Iterations of the run kept (refits and zone moves).
    pub iterations: usize,
    /// How the iteration ended.
    pub status: HingeStatus,
    /// Number of probes.
    pub n: usize,
}

/// Fits `y_i ≈ <g·x_i>` (Macaulay bracket) for `g`, the loading zone
/// `{g·x > 0}` being found by the fit itself (see the module's page for the
/// shape of the objective `S(g) = Σ (y_i − <g·x_i>)²`).
///
/// With `in_plane`, only the `d` and `s` components of `x` enter (a loading
/// direction forced in-plane, `g.q = 0`).
///
/// **Algorithm.** From a start `g`, two phases; every iteration of either
/// lowers `S` and counts towards `max_iterations`.
///
/// 1. *Refits*, which move many probes across the boundary at once: take the
///    zone `A = {i : g·x_i > 0}` and solve the least squares of `y` on `x`
///    over `A` (faer SVD, rank checked) for `g_A`. If the zone of `g_A` is
///    `A`, move to `g_A` and end the phase. Otherwise step from `g` towards
///    `g_A`, halving the step until `S` decreases. The phase also ends when
///    no step of at least `2⁻³⁰` decreases `S`, when the zone returns to one
///    seen before, or when the new zone has too few independent probes.
/// 2. *Zone search*, exact: minimise `S_A` over the closure of the current
///    zone's region (a convex quadratic programme in two or three unknowns
///    with one linear constraint per probe, solved by a primal active-set
///    method on the same SVD least squares). A minimum with no probe on the
///    boundary is a stationary point of `S`: [`HingeStatus::Converged`].
///    Otherwise compare the neighbouring zones, the current one with some of
///    the probes on the boundary moved across it (every combination of up
///    to eight such probes; beyond eight, each alone and all together): move
///    to the one with the lowest minimum if it is lower by more than a
///    relative `1e-12`, and repeat; if none is, the minimum lies on a kink:
///    [`HingeStatus::Boundary`].
///
/// Three starts are run and the lowest `S` kept (on a tie, a verified
/// minimum before the iteration cap): the least squares over all probes
/// (this is where collinear directions are refused), over the probes with
/// `y > 0` (the sign of `y` only initialises the zone; the fit then moves
/// it), and `warm` if given. Zones with fewer independent probes than
/// parameters are never entered.
///
/// Errors: [`FitError::TooFewProbes`] (fewer probes than parameters),
/// [`FitError::RankDeficient`] (`x` do not span the parameter space:
/// collinear or coplanar directions), [`FitError::NoLoadingProbes`] (no run
/// found a zone with enough independent probes, or `g = 0`),
/// [`FitError::NonFinite`], [`FitError::LengthMismatch`],
/// [`FitError::InvalidOption`] (`max_iterations = 0`).
pub fn fit_hinge(
    x: &[Components],
    y: &[f64],
    in_plane: bool,
    max_iterations: usize,
    warm: Option<Components>,
) -> Result<HingeFit, FitError> {
    check_input(x, y, max_iterations)?;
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

/// The run of [`fit_hinge`] from the single start `start` alone (no other
/// start is tried): the local minimum that this start's descent reaches.
/// Where the objective has several local minima, different starts can give
/// different fits; [`fit_hinge`] keeps the lowest of its starts.
///
/// Errors: those of [`fit_hinge`]; [`FitError::NoLoadingProbes`] also where
/// the start's own zone has too few independent probes.
pub fn fit_hinge_from(
    x: &[Components],
    y: &[f64],
    in_plane: bool,
    max_iterations: usize,
    start: Components,
) -> Result<HingeFit, FitError> {
    check_input(x, y, max_iterations)?;
    if in_plane {
        let xs: Vec<[f64; 2]> = x.iter().map(|c| [c.d, c.s]).collect();
        let run = hinge_from(&xs, y, max_iterations, [start.d, start.s])?;
        Ok(run.into_fit(|g| Components::new(g[0], g[1], 0.0), y))
    } else {
        let xs: Vec<[f64; 3]> = x.iter().map(Components::to_array).collect();
        let run = hinge_from(&xs, y, max_iterations, start.to_array())?;
        Ok(run.into_fit(|g| Components::new(g[0], g[1], g[2]), y))
    }
}

fn check_input(x: &[Components], y: &[f64], max_iterations: usize) -> Result<(), FitError> {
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
    Ok(())
}

fn dot<const N: usize>(a: &[f64; N], b: &[f64; N]) -> f64 {
    a.iter().zip(b).map(|(p, q)| p * q).sum()
}

fn norm<const N: usize>(a: &[f64; N]) -> f64 {
    dot(a, a).sqrt()
}

/// One run of the hinge iteration.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Run<const N: usize> {
    pub(crate) g: [f64; N],
    pub(crate) objective: f64,
    pub(crate) condition: f64,
    pub(crate) iterations: usize,
    pub(crate) status: HingeStatus,
    pub(crate) mask: Vec<bool>,
    residuals: Vec<f64>,
}

impl<const N: usize> Run<N> {
    fn into_fit(self, to_components: impl Fn([f64; N]) -> Components, y: &[f64]) -> HingeFit {
        let g = to_components(self.g);
        let k1 = g.norm();
        // g ≠ 0 is checked by `finish`.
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
            objective: self.objective,
            condition: self.condition,
            iterations: self.iterations,
            status: self.status,
            n,
        }
    }

    /// Whether this run is to be kept rather than `other`: a lower
    /// objective, or the same with a verified minimum against an unverified
    /// one, or an interior minimum against one on a kink.
    fn better_than(&self, other: &Run<N>) -> bool {
        let rank = |s: HingeStatus| match s {
            HingeStatus::Converged => 0,
            HingeStatus::Boundary => 1,
            HingeStatus::MaxIterations => 2,
        };
        self.objective < other.objective
            || (self.objective == other.objective && rank(self.status) < rank(other.status))
    }
}

/// The starts of [`fit_hinge`], in order: least squares over all probes,
/// over the probes with `y > 0` (where that design has full rank), `warm`.
pub(crate) fn starts<const N: usize>(
    x: &[[f64; N]],
    y: &[f64],
    warm: Option<[f64; N]>,
) -> Result<Vec<[f64; N]>, FitError> {
    if x.len() < N {
        return Err(FitError::TooFewProbes {
            fit: "hinge",
            needed: N,
            got: x.len(),
        });
    }
    let yy: Vec<[f64; 1]> = y.iter().map(|&v| [v]).collect();
    let col = |s: lstsq::Solution<N, 1>| -> [f64; N] { std::array::from_fn(|j| s.x[j][0]) };
    let mut out = vec![col(solve("hinge", x, &yy)?)];
    let (xp, yp): (Vec<[f64; N]>, Vec<[f64; 1]>) = x
        .iter()
        .zip(&yy)
        .filter(|(_, v)| v[0] > 0.0)
        .map(|(a, b)| (*a, *b))
        .unzip();
    if let Ok(s) = solve("hinge", &xp, &yp) {
        out.push(col(s));
    }
    out.extend(warm);
    Ok(out)
}

pub(crate) fn hinge<const N: usize>(
    x: &[[f64; N]],
    y: &[f64],
    max_iterations: usize,
    warm: Option<[f64; N]>,
) -> Result<Run<N>, FitError> {
    let mut best: Option<Run<N>> = None;
    let mut largest_zone = 0;
    for g0 in starts(x, y, warm)? {
        match iterate(x, y, g0, max_iterations) {
            Ok(run) => {
                if best.as_ref().is_none_or(|b| run.better_than(b)) {
                    best = Some(run);
                }
            }
            Err(zone) => largest_zone = largest_zone.max(zone),
        }
    }
    let best = best.ok_or(FitError::NoLoadingProbes {
        loading: largest_zone,
        needed: N,
    })?;
    finish(best, x, y)
}

/// The descent of [`hinge`] from `start` alone (no other start), for a
/// refit near a known minimum.
pub(crate) fn hinge_from<const N: usize>(
    x: &[[f64; N]],
    y: &[f64],
    max_iterations: usize,
    start: [f64; N],
) -> Result<Run<N>, FitError> {
    let run = iterate(x, y, start, max_iterations).map_err(|zone| FitError::NoLoadingProbes {
        loading: zone,
        needed: N,
    })?;
    finish(run, x, y)
}

/// Refuses `g = 0` and fills in the residuals.
fn finish<const N: usize>(mut run: Run<N>, x: &[[f64; N]], y: &[f64]) -> Result<Run<N>, FitError> {
    if run.g.iter().all(|&v| v == 0.0) {
        return Err(FitError::NoLoadingProbes {
            loading: 0,
            needed: N,
        });
    }
    run.residuals = x
        .iter()
        .zip(y)
        .map(|(xi, yi)| yi - dot(&run.g, xi).max(0.0))
        .collect();
    Ok(run)
}

/// The data of a hinge regression and the pieces of its search.
pub(crate) struct Problem<'a, const N: usize> {
    pub(crate) x: &'a [[f64; N]],
    pub(crate) y: &'a [f64],
}

/// A probe counts as on the boundary `g·x = 0` where `|g·x|` is at most
/// this fraction of `|g|·|x|`.
const ON_BOUNDARY: f64 = 1e-9;

/// The refits of the local search step towards each zone's least squares,
/// halving the step up to this many times until the objective decreases.
const BACKTRACK_HALVINGS: i32 = 30;

/// Up to this many probes on the boundary, every combination of them is
/// moved across it in the search of neighbouring zones.
const ALL_COMBINATIONS: usize = 8;

impl<const N: usize> Problem<'_, N> {
    /// The zone `{i : g·x_i > 0}`.
    pub(crate) fn mask(&self, g: &[f64; N]) -> Vec<bool> {
        self.x.iter().map(|xi| dot(g, xi) > 0.0).collect()
    }

    /// `S(g)`.
    pub(crate) fn objective(&self, g: &[f64; N]) -> f64 {
        self.x
            .iter()
            .zip(self.y)
            .map(|(xi, yi)| (yi - dot(g, xi).max(0.0)).powi(2))
            .sum()
    }

    /// The first of the points `g + t·(target − g)`, `t = 1, 1/2, …,
    /// 2^−BACKTRACK_HALVINGS`, whose objective is below `s` (the objective
    /// at `g`), with that objective; `None` where none of them lowers it.
    fn backtrack(&self, g: &[f64; N], target: &[f64; N], s: f64) -> Option<([f64; N], f64)> {
        (0..=BACKTRACK_HALVINGS).find_map(|h| {
            let t = 0.5f64.powi(h);
            let gt: [f64; N] = std::array::from_fn(|j| g[j] + t * (target[j] - g[j]));
            let st = self.objective(&gt);
            (st < s).then_some((gt, st))
        })
    }

    /// The least squares of the zone's probes: `g_A` and the condition
    /// number of the zone's design, or `Err(zone size)` where the zone has
    /// too few independent probes.
    fn refit(&self, zone: &[bool]) -> Result<([f64; N], f64), usize> {
        let (xa, ya): (Vec<[f64; N]>, Vec<[f64; 1]>) = self
            .x
            .iter()
            .zip(self.y)
            .zip(zone)
            .filter(|(_, a)| **a)
            .map(|((xi, yi), _)| (*xi, [*yi]))
            .unzip();
        let s = solve("hinge", &xa, &ya).map_err(|_| xa.len())?;
        Ok((std::array::from_fn(|j| s.x[j][0]), s.condition))
    }

    /// The probes on the boundary `g·x = 0` ([`ON_BOUNDARY`]). A probe with
    /// `x = 0` (a pure `dσ_q` probe of an in-plane fit) is on no boundary:
    /// it is outside every zone and makes no kink.
    pub(crate) fn boundary(&self, g: &[f64; N]) -> Vec<usize> {
        let gn = norm(g);
        (0..self.x.len())
            .filter(|&i| {
                let xn = norm(&self.x[i]);
                xn > 0.0 && dot(g, &self.x[i]).abs() <= ON_BOUNDARY * gn * xn
            })
            .collect()
    }

    /// The minimum of `S_A` (the zone's quadratic) on `{g : g·x_j = 0, j ∈
    /// on}` (the `x_j` independent), or `Err(zone size)` where the zone's
    /// design restricted to that subspace has too few independent probes.
    fn constrained_lstsq(&self, zone: &[bool], on: &[usize]) -> Result<[f64; N], usize> {
        // Orthonormal bases of span{x_j} (q) and of its complement (z).
        let mut q: Vec<[f64; N]> = Vec::new();
        let project_out = |v: &mut [f64; N], basis: &[[f64; N]]| {
            for b in basis {
                let c = dot(v, b);
                for (vk, bk) in v.iter_mut().zip(b) {
                    *vk -= c * bk;
                }
            }
        };
        for &j in on {
            let mut v = self.x[j];
            project_out(&mut v, &q);
            let n = norm(&v);
            if n > 1e-10 * norm(&self.x[j]) {
                q.push(v.map(|c| c / n));
            }
        }
        let mut z: Vec<[f64; N]> = Vec::new();
        while q.len() + z.len() < N {
            let next = (0..N)
                .map(|k| {
                    let mut e = [0.0; N];
                    e[k] = 1.0;
                    project_out(&mut e, &q);
                    project_out(&mut e, &z);
                    e
                })
                .max_by(|a, b| norm(a).total_cmp(&norm(b)))
                .expect("N > 0");
            let n = norm(&next);
            z.push(next.map(|c| c / n));
        }
        if z.is_empty() {
            return Ok([0.0; N]);
        }
        let r = z.len();
        let mut rows = Vec::new();
        let mut rhs = Vec::new();
        for (i, _) in zone.iter().enumerate().filter(|(_, a)| **a) {
            rows.extend(z.iter().map(|zk| dot(&self.x[i], zk)));
            rhs.push(self.y[i]);
        }
        let (h, _) = lstsq::solve_rows("hinge", &rows, r, &rhs).map_err(|_| rhs.len())?;
        let mut g = [0.0; N];
        for (hk, zk) in h.iter().zip(&z) {
            for (gj, zj) in g.iter_mut().zip(zk) {
                *gj += hk * zj;
            }
        }
        Ok(g)
    }

    /// The minimum of the zone's quadratic `S_A` over the closure of the
    /// zone's region `{g : g·x_i ≥ 0 for i ∈ A, ≤ 0 otherwise}`, by a
    /// primal active-set method from `g0`, a point of that closure.
    /// `Err(zone size)` where the zone has too few independent probes.
    pub(crate) fn zone_minimum(&self, zone: &[bool], g0: [f64; N]) -> Result<[f64; N], usize> {
        let n = self.x.len();
        let side = |i: usize| if zone[i] { 1.0 } else { -1.0 };
        // The scale of the gradient, against which a multiplier counts as
        // negative.
        let scale: f64 = (0..n)
            .filter(|&i| zone[i])
            .map(|i| norm(&self.x[i]) * self.y[i].abs())
            .sum();
        // The start is moved along its ray (which stays in the closure) to
        // the length of the zone's least squares: from a start far longer
        // than the minimum (a unit vector of `zones` where `g` is of order
        // 1e-8, with x in Pa and strains of 1e-6) the path's rounding would
        // be relative to the start, not to the minimum.
        let free = self.constrained_lstsq(zone, &[])?;
        let (g0n, freen) = (norm(&g0), norm(&free));
        let mut g = if g0n > 0.0 && freen > 0.0 {
            g0.map(|v| v * (freen / g0n))
        } else {
            g0
        };
        let mut on: Vec<usize> = Vec::new();
        // An active-set method visits each working set at most once; the cap
        // only guards against rounding.
        for _ in 0..4 * (n + N) + 8 {
            let target = if on.is_empty() {
                free
            } else {
                self.constrained_lstsq(zone, &on)?
            };
            let step: [f64; N] = std::array::from_fn(|j| target[j] - g[j]);
            if norm(&step) <= 1e-13 * norm(&target).max(norm(&g)) {
                g = target;
                match self.negative_multiplier(zone, &on, &g, scale) {
                    Some(k) => {
                        on.remove(k);
                        continue;
                    }
                    None => return Ok(g),
                }
            }
            // The longest feasible part of the step.
            let sn = norm(&step);
            let mut alpha = 1.0;
            let mut blocking = None;
            for i in (0..n).filter(|i| !on.contains(i)) {
                let rate = side(i) * dot(&self.x[i], &step);
                if rate < -1e-12 * norm(&self.x[i]) * sn {
                    let room = (side(i) * dot(&self.x[i], &g)).max(0.0);
                    let a = room / -rate;
                    if a < alpha {
                        alpha = a;
                        blocking = Some(i);
                    }
                }
            }
            for (gj, sj) in g.iter_mut().zip(&step) {
                *gj += alpha * sj;
            }
            if let Some(i) = blocking {
                on.push(i);
            }
        }
        Ok(g)
    }

    /// The position in `on` of the constraint with the most negative
    /// Lagrange multiplier at `g` (the minimum of `S_A` with those
    /// constraints held), if any is negative beyond rounding.
    fn negative_multiplier(
        &self,
        zone: &[bool],
        on: &[usize],
        g: &[f64; N],
        scale: f64,
    ) -> Option<usize> {
        if on.is_empty() {
            return None;
        }
        // ∇S_A = 2 Σ_{i∈A} (g·x_i − y_i) x_i = Σ_{j∈on} λ_j s_j x_j.
        let mut grad = [0.0; N];
        for i in (0..self.x.len()).filter(|&i| zone[i]) {
            let r = 2.0 * (dot(g, &self.x[i]) - self.y[i]);
            for (gk, xk) in grad.iter_mut().zip(&self.x[i]) {
                *gk += r * xk;
            }
        }
        let w = on.len();
        let mut design = vec![0.0; N * w];
        for (c, &j) in on.iter().enumerate() {
            let s = if zone[j] { 1.0 } else { -1.0 };
            for k in 0..N {
                design[k * w + c] = s * self.x[j][k];
            }
        }
        let (lambda, _) = lstsq::solve_rows("hinge", &design, w, &grad).ok()?;
        let (k, v) = lambda
            .iter()
            .zip(on)
            .map(|(l, &j)| l * norm(&self.x[j]))
            .enumerate()
            .min_by(|a, b| a.1.total_cmp(&b.1))?;
        (v < -1e-9 * scale).then_some(k)
    }

    /// The neighbouring zones of `zone` at `g`: `zone` with a non-empty
    /// combination of the probes on the boundary moved across it.
    fn neighbours(&self, zone: &[bool], g: &[f64; N]) -> Vec<Vec<bool>> {
        let on = self.boundary(g);
        let flips: Vec<Vec<usize>> = if on.len() <= ALL_COMBINATIONS {
            (1..1usize << on.len())
                .map(|bits| {
                    on.iter()
                        .enumerate()
                        .filter(|(k, _)| bits >> k & 1 == 1)
                        .map(|(_, &i)| i)
                        .collect()
                })
                .collect()
        } else {
            on.iter()
                .map(|&i| vec![i])
                .chain(std::iter::once(on.clone()))
                .collect()
        };
        flips
            .into_iter()
            .map(|f| {
                let mut z = zone.to_vec();
                for i in f {
                    z[i] = !z[i];
                }
                z
            })
            .collect()
    }
}

/// Fits like [`fit_hinge`], by an exhaustive search: the minimum of the
/// zone's quadratic over its region's closure ([`fit_hinge`]'s zone search)
/// for every loading zone that some `g` makes, which gives the global
/// minimum of the objective whatever the starts.
///
/// **The zones.** The planes `g·x_i = 0` cut the unit sphere of `g` into
/// cells, one per zone; every cell has a vertex `±x_i × x_j`, and around a
/// vertex the cells are the sectors between the traces of the planes
/// through it (four where two planes cross, more where several do, as the
/// in-plane probes' planes do at `q̂`). Each zone is found as such a sector
/// at a vertex, which is also a point of its closure to start from. There
/// are at most `n(n − 1) + 2` zones for `n` probes in three components
/// (`2n` in two), about 23,000 for 151 probes; the zones are visited in the
/// order of the least squares of their probes, a lower bound of their
/// minimum, and the search stops where that bound reaches the best minimum
/// found.
///
/// The status is [`HingeStatus::Converged`] for a minimum inside its zone,
/// [`HingeStatus::Boundary`] for one on a kink; `iterations` counts the
/// zones whose minimum was computed. Errors: those of [`fit_hinge`]
/// (`max_iterations` does not apply).
pub fn fit_hinge_exhaustive(
    x: &[Components],
    y: &[f64],
    in_plane: bool,
) -> Result<HingeFit, FitError> {
    check_input(x, y, 1)?;
    if in_plane {
        let xs: Vec<[f64; 2]> = x.iter().map(|c| [c.d, c.s]).collect();
        let run = exhaustive(&xs, y)?;
        Ok(run.into_fit(|g| Components::new(g[0], g[1], 0.0), y))
    } else {
        let xs: Vec<[f64; 3]> = x.iter().map(Components::to_array).collect();
        let run = exhaustive(&xs, y)?;
        Ok(run.into_fit(|g| Components::new(g[0], g[1], g[2]), y))
    }
}

fn cross(a: &[f64; 3], b: &[f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// Every loading zone that some `g` makes, each as a bit set (bit `i` of
/// word `i / 64` for probe `i`) with a point of its region's closure (see
/// [`fit_hinge_exhaustive`]). Directions in two components are read as
/// three with `x_q = 0`: their planes all contain the third axis, the one
/// vertex, around which the sectors are the arcs of the circle.
pub(crate) fn zones<const N: usize>(x: &[[f64; N]]) -> Vec<(Vec<u64>, [f64; N])> {
    const PARALLEL: f64 = 1e-12;
    let e: Vec<[f64; 3]> = x
        .iter()
        .map(|xi| std::array::from_fn(|k| if k < N { xi[k] } else { 0.0 }))
        .collect();
    let n = e.len();
    let words = n.div_ceil(64);
    let len: Vec<f64> = e.iter().map(norm).collect();
    let live: Vec<usize> = (0..n).filter(|&i| len[i] > 0.0).collect();
    let mut done = vec![false; n * n];
    let mut seen = std::collections::HashSet::new();
    let mut out = Vec::new();
    for (a, &i) in live.iter().enumerate() {
        for &j in &live[a + 1..] {
            if done[i * n + j] {
                continue;
            }
            let v = cross(&e[i], &e[j]);
            let vn = norm(&v);
            if vn <= PARALLEL * len[i] * len[j] {
                continue;
            }
            let w0 = v.map(|c| c / vn);
            // The planes through this vertex (and through its antipode).
            let through: Vec<usize> = live
                .iter()
                .copied()
                .filter(|&k| dot(&e[k], &w0).abs() <= PARALLEL * len[k])
                .collect();
            for &k in &through {
                for &l in &through {
                    done[k * n + l] = true;
                }
            }
            // A tangent basis at the vertex, and the angles in it where the
            // traces of the planes through the vertex cross.
            let pick = if w0[0].abs() < 0.9 {
                [1.0, 0.0, 0.0]
            } else {
                [0.0, 1.0, 0.0]
            };
            let t1 = {
                let c = cross(&w0, &pick);
                let cn = norm(&c);
                c.map(|v| v / cn)
            };
            let t2 = cross(&w0, &t1);
            let half = std::f64::consts::FRAC_PI_2;
            let mut angles: Vec<f64> = through
                .iter()
                .flat_map(|&k| {
                    let phi = dot(&e[k], &t2).atan2(dot(&e[k], &t1));
                    [phi - half, phi + half]
                })
                .map(|t| t.rem_euclid(std::f64::consts::TAU))
                .collect();
            angles.sort_by(f64::total_cmp);
            angles.dedup_by(|b, a| *b - *a <= 1e-12);
            for sgn in [1.0, -1.0] {
                let w = w0.map(|c| sgn * c);
                let mut base = vec![0u64; words];
                for (k, ek) in e.iter().enumerate() {
                    if dot(ek, &w) > 0.0 {
                        base[k / 64] |= 1 << (k % 64);
                    }
                }
                for (s, &lo) in angles.iter().enumerate() {
                    let hi = angles
                        .get(s + 1)
                        .copied()
                        .unwrap_or(angles[0] + std::f64::consts::TAU);
                    let mid = 0.5 * (lo + hi);
                    let u: [f64; 3] =
                        std::array::from_fn(|k| sgn * (mid.cos() * t1[k] + mid.sin() * t2[k]));
                    let mut zone = base.clone();
                    for &k in &through {
                        if dot(&e[k], &u) > 0.0 {
                            zone[k / 64] |= 1 << (k % 64);
                        } else {
                            zone[k / 64] &= !(1 << (k % 64));
                        }
                    }
                    if seen.insert(zone.clone()) {
                        out.push((zone, std::array::from_fn(|k| w[k])));
                    }
                }
            }
        }
    }
    out
}

fn exhaustive<const N: usize>(x: &[[f64; N]], y: &[f64]) -> Result<Run<N>, FitError> {
    // The least squares over all probes refuses collinear or coplanar
    // directions with the error of `fit_hinge`.
    starts(x, y, None)?;
    let p = Problem { x, y };
    let n = x.len();
    let total: f64 = y.iter().map(|v| v * v).sum();
    let mut bounded: Vec<(f64, Vec<u64>, [f64; N])> = zones(x)
        .into_iter()
        .map(|(bits, g0)| (zone_bound(x, y, &bits, total), bits, g0))
        .collect();
    bounded.sort_by(|a, b| a.0.total_cmp(&b.0));
    // The bounds come from normal equations, whose rounding is far below
    // this margin.
    let margin = 1e-9 * total;
    let mut best: Option<([f64; N], f64, Vec<bool>)> = None;
    let mut visited = 0;
    for (bound, bits, g0) in bounded {
        if best.as_ref().is_some_and(|b| bound - margin >= b.1) {
            break;
        }
        visited += 1;
        let zone: Vec<bool> = (0..n).map(|i| bits[i / 64] >> (i % 64) & 1 == 1).collect();
        let Ok(g) = p.zone_minimum(&zone, g0) else {
            continue;
        };
        let objective = p.objective(&g);
        if best.as_ref().is_none_or(|b| objective < b.1) {
            best = Some((g, objective, zone));
        }
    }
    let (g, objective, zone) = best.ok_or(FitError::NoLoadingProbes {
        loading: 0,
        needed: N,
    })?;
    let run = Run {
        g,
        objective,
        condition: p.refit(&zone).map_or(f64::INFINITY, |r| r.1),
        iterations: visited,
        status: if p.boundary(&g).is_empty() {
            HingeStatus::Converged
        } else {
            HingeStatus::Boundary
        },
        mask: p.mask(&g),
        residuals: Vec::new(),
    };
    finish(run, x, y)
}

/// A lower bound of a zone's minimum: the least squares of its probes,
/// `Σ_{i∉A} y_i² + min_g Σ_{i∈A} (y_i − g·x_i)²`, from the normal equations
/// (a bound needs no more accuracy than the margin it is used with);
/// `−∞` where they are nearly singular, so that such a zone is always
/// examined (and refused by its rank-checked least squares if it must be).
fn zone_bound<const N: usize>(x: &[[f64; N]], y: &[f64], bits: &[u64], total: f64) -> f64 {
    let mut h = [[0.0; N]; N];
    let mut b = [0.0; N];
    let mut c = 0.0;
    for (w, &word) in bits.iter().enumerate() {
        let mut rest = word;
        while rest != 0 {
            let i = w * 64 + rest.trailing_zeros() as usize;
            rest &= rest - 1;
            let xi = &x[i];
            for j in 0..N {
                b[j] += xi[j] * y[i];
                for k in 0..=j {
                    h[j][k] += xi[j] * xi[k];
                }
            }
            c += y[i] * y[i];
        }
    }
    // Cholesky H = L·Lᵀ, then bᵀH⁻¹b = |L⁻¹b|².
    let trace: f64 = (0..N).map(|j| h[j][j]).sum();
    let mut l = [[0.0; N]; N];
    for j in 0..N {
        for k in 0..=j {
            let s: f64 = h[j][k] - (0..k).map(|m| l[j][m] * l[k][m]).sum::<f64>();
            if j == k {
                if s <= 1e-12 * trace {
                    return f64::NEG_INFINITY;
                }
                l[j][j] = s.sqrt();
            } else {
                l[j][k] = s / l[k][k];
            }
        }
    }
    let mut z = [0.0; N];
    for j in 0..N {
        z[j] = (b[j] - (0..j).map(|m| l[j][m] * z[m]).sum::<f64>()) / l[j][j];
    }
    total - c + (c - dot(&z, &z)).max(0.0)
}

/// The run from `g0`; `Err(zone size)` where the start's zone has too few
/// probes or independent directions to refit.
pub(crate) fn iterate<const N: usize>(
    x: &[[f64; N]],
    y: &[f64],
    g0: [f64; N],
    max_iterations: usize,
) -> Result<Run<N>, usize> {
    let p = Problem { x, y };
    let mut g = g0;
    let mut s = p.objective(&g);
    let mut zone = p.mask(&g);
    // A start on the boundary of probes (a minimum found before, as a warm
    // start) may make a zone too small to refit without them; the zone with
    // them holds the start in its closure too.
    let mut refit = match p.refit(&zone) {
        Ok(r) => r,
        Err(small) => {
            for i in p.boundary(&g) {
                zone[i] = true;
            }
            p.refit(&zone).map_err(|_| small)?
        }
    };
    let mut seen: Vec<Vec<bool>> = vec![zone.clone()];
    let mut it = 0;
    let end =
        |g: [f64; N], zone: &[bool], it: usize, status: HingeStatus| -> Result<Run<N>, usize> {
            Ok(Run {
                g,
                objective: p.objective(&g),
                condition: p.refit(zone)?.1,
                iterations: it,
                status,
                mask: p.mask(&g),
                residuals: Vec::new(),
            })
        };

    // Phase 1: refits.
    loop {
        if it == max_iterations {
            return end(g, &zone, it, HingeStatus::MaxIterations);
        }
        it += 1;
        let g_a = refit.0;
        if p.mask(&g_a) == zone {
            g = g_a;
            break;
        }
        // Backtracking towards g_A until the objective decreases.
        let Some((gt, st)) = p.backtrack(&g, &g_a, s) else {
            break;
        };
        let zt = p.mask(&gt);
        let Ok(rt) = p.refit(&zt) else { break };
        (g, s, zone, refit) = (gt, st, zt, rt);
        if seen.contains(&zone) {
            break;
        }
        seen.push(zone.clone());
    }

    // Phase 2: the exact search over zones.
    loop {
        g = p.zone_minimum(&zone, g)?;
        let s = p.objective(&g);
        if p.boundary(&g).is_empty() {
            return end(g, &zone, it, HingeStatus::Converged);
        }
        if it == max_iterations {
            return end(g, &zone, it, HingeStatus::MaxIterations);
        }
        it += 1;
        let mut best: Option<(Vec<bool>, [f64; N], f64)> = None;
        for z in p.neighbours(&zone, &g) {
            if let Ok(gz) = p.zone_minimum(&z, g) {
                let sz = p.objective(&gz);
                if best.as_ref().is_none_or(|b| sz < b.2) {
                    best = Some((z, gz, sz));
                }
            }
        }
        match best {
            Some((z, gz, sz)) if sz < s * (1.0 - 1e-12) => (zone, g) = (z, gz),
            _ => return end(g, &zone, it, HingeStatus::Boundary),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// Solves the square system `m·v = r` by Gaussian elimination with
    /// partial pivoting; `None` where it is singular.
    fn gauss(mut m: Vec<Vec<f64>>, mut r: Vec<f64>) -> Option<Vec<f64>> {
        let n = r.len();
        let scale = m.iter().flatten().fold(0.0_f64, |a, v| a.max(v.abs()));
        for c in 0..n {
            let p = (c..n).max_by(|&a, &b| m[a][c].abs().total_cmp(&m[b][c].abs()))?;
            if m[p][c].abs() <= 1e-12 * scale {
                return None;
            }
            m.swap(c, p);
            r.swap(c, p);
            let pivot = m[c].clone();
            for i in c + 1..n {
                let f = m[i][c] / pivot[c];
                for (mij, pj) in m[i][c..].iter_mut().zip(&pivot[c..]) {
                    *mij -= f * pj;
                }
                r[i] -= f * r[c];
            }
        }
        let mut v = vec![0.0; n];
        for c in (0..n).rev() {
            let s: f64 = (c + 1..n).map(|j| m[c][j] * v[j]).sum();
            v[c] = (r[c] - s) / m[c][c];
        }
        Some(v)
    }

    /// The minimum of the zone's quadratic over the closure of its region,
    /// by brute force: the least objective over every face of the region,
    /// each the zone's least squares with a set of at most `N − 1` probes
    /// held on the boundary `g·x = 0` (from the KKT system), kept where it
    /// lies in the closure. `None` where the zone has too few independent
    /// probes or its region is empty.
    fn zone_brute<const N: usize>(x: &[[f64; N]], y: &[f64], zone: &[bool]) -> Option<f64> {
        let n = x.len();
        let mut h = [[0.0; N]; N];
        let mut b = [0.0; N];
        for i in (0..n).filter(|&i| zone[i]) {
            for j in 0..N {
                b[j] += x[i][j] * y[i];
                for k in 0..N {
                    h[j][k] += x[i][j] * x[i][k];
                }
            }
        }
        let zone_rows = zone.iter().filter(|&&a| a).count();
        let p = Problem { x, y };
        let mut best: Option<f64> = None;
        let mut faces: Vec<Vec<usize>> = vec![vec![]];
        for k in 1..N {
            let mut next = Vec::new();
            for f in faces.iter().filter(|f| f.len() == k - 1) {
                let from = f.last().map_or(0, |&l| l + 1);
                for j in from..n {
                    let mut g = f.clone();
                    g.push(j);
                    next.push(g);
                }
            }
            faces.extend(next);
        }
        if zone_rows < N {
            return None;
        }
        for face in faces {
            let m = N + face.len();
            let mut kkt = vec![vec![0.0; m]; m];
            let mut r = vec![0.0; m];
            for j in 0..N {
                kkt[j][..N].copy_from_slice(&h[j]);
                r[j] = b[j];
            }
            for (c, &f) in face.iter().enumerate() {
                for j in 0..N {
                    kkt[j][N + c] = x[f][j];
                    kkt[N + c][j] = x[f][j];
                }
            }
            let Some(v) = gauss(kkt, r) else { continue };
            let g: [f64; N] = std::array::from_fn(|j| v[j]);
            let gn = norm(&g);
            let inside = (0..n).all(|i| {
                let t = dot(&g, &x[i]);
                let tol = 1e-9 * gn * norm(&x[i]);
                if zone[i] { t >= -tol } else { t <= tol }
            });
            if inside && gn > 0.0 {
                let s = p.objective(&g);
                best = Some(best.map_or(s, |b: f64| b.min(s)));
            }
        }
        best
    }

    /// The minimum of the hinge objective over every loading zone (all
    /// `2ⁿ` of them) with enough independent probes, and at `g = 0`.
    fn brute_force<const N: usize>(x: &[[f64; N]], y: &[f64]) -> f64 {
        let n = x.len();
        (0..1u32 << n)
            .filter_map(|bits| {
                let zone: Vec<bool> = (0..n).map(|i| bits >> i & 1 == 1).collect();
                zone_brute(x, y, &zone)
            })
            .fold(y.iter().map(|v| v * v).sum(), f64::min)
    }

    /// A small random problem: `n` directions in `[-1, 1]^N`, `y` the
    /// hinge of a random `g` plus uniform noise of amplitude `noise`, so
    /// that kinks and several local minima are common.
    fn problem<const N: usize>(n: usize, seed: u64, noise: f64) -> (Vec<[f64; N]>, Vec<f64>) {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut unit = || -> [f64; N] { std::array::from_fn(|_| rng.random::<f64>() * 2.0 - 1.0) };
        let g: [f64; N] = unit();
        let x: Vec<[f64; N]> = (0..n).map(|_| unit()).collect();
        let y = x
            .iter()
            .map(|xi| dot(&g, xi).max(0.0) + noise * (rng.random::<f64>() - 0.5))
            .collect();
        (x, y)
    }

    /// The small problems of the tests: 150 seeds each of 8 probes in two
    /// components and 7 in three, at a noise of 0.1 and 0.6.
    fn small<const N: usize>() -> impl Iterator<Item = (u64, Vec<[f64; N]>, Vec<f64>)> {
        let n = if N == 2 { 8 } else { 7 };
        (0..150u64).flat_map(move |seed| {
            [0.1, 0.6].map(|noise| {
                let (x, y) = problem::<N>(n, seed, noise);
                (seed, x, y)
            })
        })
    }

    fn close(a: f64, b: f64, y: &[f64]) -> bool {
        (a - b).abs() <= 1e-9 * y.iter().map(|v| v * v).sum::<f64>()
    }

    /// `S(g)` is not above the brute-force minimum of any zone whose region's
    /// closure holds `g`: the zone of `g` with any combination of the
    /// probes on its boundary moved across (the neighbouring zones).
    fn assert_not_above_neighbours<const N: usize>(x: &[[f64; N]], y: &[f64], g: &[f64; N]) {
        let p = Problem { x, y };
        let s = p.objective(g);
        let on: Vec<usize> = (0..x.len())
            .filter(|&i| dot(g, &x[i]).abs() <= 1e-7 * norm(g) * norm(&x[i]))
            .collect();
        assert!(on.len() <= 10, "{} probes on the boundary", on.len());
        for bits in 0..1usize << on.len() {
            let mut zone = p.mask(g);
            for (k, &i) in on.iter().enumerate() {
                if bits >> k & 1 == 1 {
                    zone[i] = !zone[i];
                }
            }
            if let Some(m) = zone_brute(x, y, &zone) {
                assert!(
                    s <= m + 1e-9 * s.max(1e-300) + 1e-15,
                    "S = {s} above {m} of a neighbouring zone"
                );
            }
        }
    }

    fn exhaustive_equals_brute_force<const N: usize>() {
        let mut boundary = 0;
        for (seed, x, y) in small::<N>() {
            let bf = brute_force(&x, &y);
            let at_zero: f64 = y.iter().map(|v| v * v).sum();
            match exhaustive(&x, &y) {
                Ok(fit) => {
                    assert!(
                        close(fit.objective, bf, &y),
                        "N = {N}, seed {seed}: {} against {bf}",
                        fit.objective
                    );
                    assert!(fit.status.is_minimum());
                    boundary += usize::from(fit.status == HingeStatus::Boundary);
                    // The zones examined before the bounds stopped the search.
                    let examined = fit.iterations;
                    assert!(
                        examined >= 1 && examined <= zones(&x).len(),
                        "N = {N}, seed {seed}: {examined} zones examined"
                    );
                }
                // No zone can be fitted, or none does better than g = 0.
                Err(FitError::NoLoadingProbes { .. }) => {
                    assert!(bf >= at_zero * (1.0 - 1e-9), "N = {N}, seed {seed}")
                }
                Err(e) => panic!("N = {N}, seed {seed}: {e}"),
            }
        }
        // The kinks the search exists for are common in these problems.
        println!("N = {N}: {boundary} of 300 minima on a kink");
        assert!(boundary > 20, "{boundary} minima on a kink");
    }

    #[test]
    fn the_exhaustive_search_equals_a_brute_force_search_over_zones() {
        exhaustive_equals_brute_force::<2>();
        exhaustive_equals_brute_force::<3>();
    }

    #[test]
    fn every_zone_a_direction_makes_is_enumerated() {
        for seed in 0..20 {
            let (x, _) = problem::<3>(9, seed, 0.0);
            let n = check_zones(&x, 20_000, seed);
            // At most n(n − 1) + 2 cells for n planes in general position.
            assert!(n <= 9 * 8 + 2, "seed {seed}: {n}");
        }
        // Two components: the 2n arcs of the circle.
        let (x, _) = problem::<2>(6, 3, 0.0);
        assert_eq!(zones(&x).len(), 12);
    }

    /// The zones of `x` against the zones of random directions `g`: each
    /// zone once, every sampled zone enumerated, each zone's point in the
    /// closure of its region. Returns the number of zones.
    fn check_zones<const N: usize>(x: &[[f64; N]], samples: usize, seed: u64) -> usize {
        let all = zones(x);
        let found: std::collections::HashSet<Vec<u64>> = all.iter().map(|z| z.0.clone()).collect();
        assert_eq!(found.len(), all.len(), "each zone once");
        let y = vec![0.0; x.len()];
        let p = Problem { x, y: &y };
        let bits = |m: Vec<bool>| {
            let mut w = vec![0u64; m.len().div_ceil(64)];
            for (i, &b) in m.iter().enumerate() {
                w[i / 64] |= u64::from(b) << (i % 64);
            }
            w
        };
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        for _ in 0..samples {
            let g: [f64; N] = std::array::from_fn(|_| rng.random::<f64>() * 2.0 - 1.0);
            assert!(found.contains(&bits(p.mask(&g))), "zone of {g:?} missing");
        }
        for (zone, g0) in &all {
            for (i, xi) in x.iter().enumerate() {
                let (t, tol) = (dot(g0, xi), 1e-12 * norm(g0) * norm(xi));
                let inside = zone[i / 64] >> (i % 64) & 1 == 1;
                assert!(if inside { t >= -tol } else { t <= tol }, "probe {i}");
            }
        }
        all.len()
    }

    #[test]
    fn every_zone_of_a_structured_probe_plan_is_enumerated() {
        // Directions on a grid of the sphere, as probe plans lay them out:
        // the poles and the axes, twelve meridians through the poles
        // (each a great circle whose planes all meet in one vertex, some of
        // them on an axis), antipodal pairs (one plane twice), a repeated
        // direction, a zero one; 64 probes and more, so two words of bits.
        let mut x: Vec<[f64; 3]> = vec![
            [0.0, 0.0, 1.0],
            [0.0, 0.0, -1.0],
            [0.0; 3],
            // Exactly in the plane of the last two axes: a vertex exactly
            // on the first axis.
            [0.0, 1.0, 0.0],
            [0.0, 0.6, 0.8],
        ];
        for lat in [-60.0f64, -30.0, 0.0, 30.0, 60.0] {
            for lon in (0..12).map(|k| 30.0 * k as f64) {
                let (la, lo) = (lat.to_radians(), lon.to_radians());
                x.push([la.cos() * lo.cos(), la.cos() * lo.sin(), la.sin()]);
            }
        }
        for lat in [-80.0f64, 80.0] {
            for lon in (0..6).map(|k| 15.0 + 60.0 * k as f64) {
                let (la, lo) = (lat.to_radians(), lon.to_radians());
                x.push([la.cos() * lo.cos(), la.cos() * lo.sin(), la.sin()]);
            }
        }
        x.push(x[5]);
        assert!(x.len() > 64);
        let n = check_zones(&x, 20_000, 1);
        assert!(n > 100, "{n} zones");
        // Lengths spread over twelve decades change no zone.
        let scaled: Vec<[f64; 3]> = x
            .iter()
            .enumerate()
            .map(|(i, v)| v.map(|c| c * if i % 2 == 0 { 1e6 } else { 1e-6 }))
            .collect();
        assert_eq!(check_zones(&scaled, 20_000, 1), n);
        // The same in the plane of the first two components: six lines, so
        // twelve arcs, whatever the repeats and the zero.
        let mut x2: Vec<[f64; 2]> = (0..12)
            .map(|k| {
                let t = (30.0 * k as f64).to_radians();
                [t.cos(), t.sin()]
            })
            .collect();
        x2.extend([[0.0, 0.0], [1.0, 0.0], [0.0, 3.0]]);
        assert_eq!(check_zones(&x2, 5_000, 2), 12);
        // Three components, all probes in the plane of two axes (one
        // component zero in each): the planes all meet on the third axis, the
        // one vertex, around which the zones are again twelve arcs.
        for zero in 0..3 {
            let x3: Vec<[f64; 3]> = x2
                .iter()
                .map(|&[a, b]| {
                    let mut v = [a, b, b - a];
                    v[zero] = 0.0;
                    v
                })
                .collect();
            // A linear map of the plane's directions: still six lines.
            assert_eq!(check_zones(&x3, 5_000, 3), 12, "component {zero} zero");
        }
    }

    /// One probe `x = 1`, `y = 1`: `S(g) = (1 − max(g, 0))²`.
    const ONE_PROBE: Problem<'static, 1> = Problem {
        x: &[[1.0]],
        y: &[1.0],
    };

    #[test]
    fn backtracking_takes_the_longest_step_that_lowers_the_objective() {
        let p = ONE_PROBE;
        let g = [0.9];
        let s = p.objective(&g);
        // From g = 0.9, a point lowers S exactly when it lies in (0.9, 1.1):
        // towards a target 0.2·0.999·2^k beyond g, the step 2^−k is the
        // first that does.
        for k in 0..=BACKTRACK_HALVINGS + 1 {
            let target = [g[0] + 0.2 * 0.999 * 2f64.powi(k)];
            let found = p.backtrack(&g, &target, s);
            if k > BACKTRACK_HALVINGS {
                assert_eq!(found, None, "no step of at least 2^−{BACKTRACK_HALVINGS}");
                continue;
            }
            let (gt, st) = found.unwrap_or_else(|| panic!("k = {k}: no step found"));
            let t = 0.5f64.powi(k);
            assert_eq!(gt, [g[0] + t * (target[0] - g[0])], "k = {k}");
            assert_eq!(st, p.objective(&gt), "k = {k}");
            assert!(st < s && (gt[0] - 1.0).abs() < 0.1, "k = {k}: {gt:?}");
        }
        // A target in the interval is taken whole.
        assert_eq!(p.backtrack(&g, &[1.05], s).map(|r| r.0), Some([1.05]));
    }

    #[test]
    fn backtracking_refuses_a_step_that_only_keeps_the_objective() {
        let p = ONE_PROBE;
        // Both points unload the probe: S = 1 along the whole segment.
        assert_eq!(p.backtrack(&[-1.0], &[-2.0], 1.0), None);
        // At the minimum, every step raises S or keeps it.
        assert_eq!(p.backtrack(&[1.0], &[1.5], 0.0), None);
        // The objective given is the one to beat: a point at 0 beats 1.
        assert_eq!(p.backtrack(&[1.0], &[1.5], 1.0), Some(([1.5], 0.25)));
    }

    #[test]
    fn every_start_ends_at_a_local_minimum() {
        fn check<const N: usize>() {
            for (seed, x, y) in small::<N>() {
                for g0 in starts(&x, &y, None).unwrap() {
                    let Ok(run) = iterate(&x, &y, g0, 100) else {
                        continue;
                    };
                    assert!(run.status.is_minimum(), "seed {seed}: {:?}", run.status);
                    assert!(run.objective >= brute_force(&x, &y) - 1e-12);
                    assert_not_above_neighbours(&x, &y, &run.g);
                }
            }
        }
        check::<2>();
        check::<3>();
    }

    #[test]
    fn a_search_stopped_by_its_cap_says_so_after_exactly_that_many_iterations() {
        // Every run that took n > 1 iterations, run again with a cap of
        // m < n: it stops at m, reporting the cap, in either phase.
        let mut capped = [0usize; 2];
        for (seed, x, y) in small::<3>() {
            for g0 in starts(&x, &y, None).unwrap() {
                let Ok(full) = iterate(&x, &y, g0, 100) else {
                    continue;
                };
                assert!(full.iterations < 100, "seed {seed}");
                for m in 1..full.iterations {
                    let run = iterate(&x, &y, g0, m).unwrap();
                    assert_eq!(
                        (run.status, run.iterations),
                        (HingeStatus::MaxIterations, m),
                        "seed {seed}: cap {m} of {}",
                        full.iterations
                    );
                    capped[usize::from(m + 1 == full.iterations)] += 1;
                }
                // A cap of exactly the iterations it took does not stop it.
                let run = iterate(&x, &y, g0, full.iterations).unwrap();
                assert_eq!(
                    (run.status, run.iterations, run.g),
                    (full.status, full.iterations, full.g),
                    "seed {seed}"
                );
            }
        }
        // Runs stopped one iteration short of their end, and earlier.
        assert!(capped[0] > 10 && capped[1] > 10, "{capped:?}");
    }

    /// The least squares `min_g Σ (y_i − g·x_i)²` over the rows `keep`, by
    /// the normal equations.
    fn lsq<const N: usize>(x: &[[f64; N]], y: &[f64], keep: impl Fn(usize) -> bool) -> [f64; N] {
        let mut m = vec![vec![0.0; N]; N];
        let mut r = vec![0.0; N];
        for i in (0..x.len()).filter(|&i| keep(i)) {
            for j in 0..N {
                r[j] += x[i][j] * y[i];
                for k in 0..N {
                    m[j][k] += x[i][j] * x[i][k];
                }
            }
        }
        let v = gauss(m, r).unwrap();
        std::array::from_fn(|j| v[j])
    }

    #[test]
    fn a_zone_bound_is_the_least_squares_of_its_probes() {
        // Σ_{i∉A} y_i² + min_g Σ_{i∈A} (y_i − g·x_i)², by the normal
        // equations of the test; −∞ where the zone has too few directions.
        let mut finite = 0;
        for (seed, x, y) in small::<3>().take(60) {
            let total: f64 = y.iter().map(|v| v * v).sum();
            for (bits, _) in zones(&x) {
                let inside = |i: usize| bits[i / 64] >> (i % 64) & 1 == 1;
                let bound = zone_bound(&x, &y, &bits, total);
                if (0..x.len()).filter(|&i| inside(i)).count() < 3 {
                    assert_eq!(bound, f64::NEG_INFINITY, "seed {seed}");
                    continue;
                }
                let g = lsq(&x, &y, inside);
                let want: f64 = (0..x.len())
                    .map(|i| {
                        if inside(i) {
                            y[i] - dot(&g, &x[i])
                        } else {
                            y[i]
                        }
                    })
                    .map(|r| r * r)
                    .sum();
                assert!(
                    (bound - want).abs() <= 1e-9 * total,
                    "seed {seed}: {bound} against {want}"
                );
                finite += 1;
            }
        }
        assert!(finite > 1000, "{finite} zones bounded");
    }

    #[test]
    fn the_starts_are_the_least_squares_of_all_probes_and_of_those_with_y_above_zero() {
        // Noise-free: the unloading probes have y = 0 exactly, as synthetic
        // and elastic-only probes do; they are not among those with y > 0.
        let (x, y) = problem::<3>(12, 5, 0.0);
        let zeros = y.iter().filter(|&&v| v == 0.0).count();
        assert!(zeros >= 3, "{zeros} probes with y = 0");
        let warm = [0.1, 0.2, 0.3];
        let st = starts(&x, &y, Some(warm)).unwrap();
        assert_eq!(st.len(), 3);
        let near = |a: &[f64; 3], b: &[f64; 3]| (0..3).all(|k| (a[k] - b[k]).abs() < 1e-10);
        assert!(near(&st[0], &lsq(&x, &y, |_| true)), "{:?}", st[0]);
        assert!(near(&st[1], &lsq(&x, &y, |i| y[i] > 0.0)), "{:?}", st[1]);
        assert!(!near(&st[1], &lsq(&x, &y, |i| y[i] >= 0.0)));
        assert_eq!(st[2], warm);
        // N independent probes are enough to start; fewer are refused.
        assert!(starts(&x[..3], &y[..3], None).is_ok());
        assert_eq!(
            starts(&x[..2], &y[..2], None).unwrap_err(),
            FitError::TooFewProbes {
                fit: "hinge",
                needed: 3,
                got: 2
            }
        );
    }

    /// The local and exhaustive fits of transformed data `(x, y)` against
    /// those `(a, e)` of the original: the same status, the original's
    /// objective once mapped back by `objective`, and, for the local search
    /// (which takes the same path), `g` times `g_factor` the original's. The
    /// exhaustive search may reach another point of equal objective where
    /// the minimum is not unique.
    fn assert_same_fits(
        seed: u64,
        (a, e): (&Run<3>, &Run<3>),
        x: &[[f64; 3]],
        y: &[f64],
        g_factor: f64,
        objective: impl Fn(f64) -> f64,
    ) {
        let local = hinge(x, y, 100, None).unwrap();
        let global = exhaustive(x, y).unwrap();
        for (fit, at) in [(&local, a), (&global, e)] {
            assert_eq!(fit.status, at.status, "seed {seed}");
            let s = objective(fit.objective);
            assert!(
                (s - at.objective).abs() <= 1e-9 * objective(y.iter().map(|v| v * v).sum()).abs(),
                "seed {seed}: {s} against {}",
                at.objective
            );
        }
        for k in 0..3 {
            let gk = local.g[k] * g_factor;
            assert!((gk - a.g[k]).abs() < 1e-8 * norm(&a.g), "seed {seed}");
        }
    }

    #[test]
    fn the_fits_do_not_depend_on_the_units_of_the_data() {
        // x and y in other units (stress increments in Pa or in units of p,
        // strains of order 1e-6): g scales as c_y/c_x and the objective as
        // c_y², the status stays: the tolerances are relative to |g|·|x| and
        // to the gradient's own scale.
        let mut kinks = 0;
        for (seed, x, y) in small::<3>().take(60) {
            let (Ok(a), Ok(e)) = (hinge(&x, &y, 100, None), exhaustive(&x, &y)) else {
                continue;
            };
            kinks += usize::from(e.status == HingeStatus::Boundary);
            for (cx, cy) in [(1e-4, 1e-6), (1e4, 1.0), (1.0, 1e6)] {
                let xc: Vec<[f64; 3]> = x.iter().map(|xi| xi.map(|v| v * cx)).collect();
                let yc: Vec<f64> = y.iter().map(|v| v * cy).collect();
                assert_same_fits(seed, (&a, &e), &xc, &yc, cx / cy, |s| s / (cy * cy));
                // The bounds prune as many zones: their margin scales too.
                let examined = exhaustive(&xc, &yc).unwrap().iterations;
                assert_eq!(examined, e.iterations, "seed {seed}");
            }
        }
        assert!(kinks > 3, "{kinks} minima on a kink");
    }

    #[test]
    fn repeated_probes_and_probes_of_no_direction_change_nothing_but_the_objective() {
        // Each probe twice (on a kink, two parallel probes on the boundary),
        // and two probes with x = 0 (the pole probes of an in-plane fit):
        // the same g and status, the objective twice that of the probes
        // plus the y² of the null ones.
        let mut kinks = 0;
        for (seed, x, y) in small::<3>().take(60) {
            let (Ok(a), Ok(e)) = (hinge(&x, &y, 100, None), exhaustive(&x, &y)) else {
                continue;
            };
            kinks += usize::from(e.status == HingeStatus::Boundary);
            for c in [1.0, 1e4] {
                let mut xd: Vec<[f64; 3]> = x.iter().map(|xi| xi.map(|v| v * c)).collect();
                xd.extend_from_slice(&xd.clone());
                xd.extend([[0.0; 3]; 2]);
                let mut yd = [y.clone(), y.clone()].concat();
                yd.extend([0.3, -0.2]);
                assert_same_fits(seed, (&a, &e), &xd, &yd, c, |s| (s - 0.13) / 2.0);
            }
        }
        assert!(kinks > 3, "{kinks} minima on a kink");
    }

    #[test]
    fn each_zone_minimum_equals_a_brute_force_minimum_over_its_closure() {
        // The exhaustive search takes the least of the zones' minima, so a
        // zone's minimum found too high is hidden where a neighbouring zone
        // reaches the same point; each is checked here on its own.
        // Also in the units of real probes: x in Pa, y of order 1e-6, and
        // the reverse, which the tolerances must not notice.
        fn check<const N: usize>(cx: f64, cy: f64) -> usize {
            let mut kinks = 0;
            for (seed, x, y) in small::<N>().take(80) {
                let x: Vec<[f64; N]> = x.iter().map(|xi| xi.map(|v| v * cx)).collect();
                let y: Vec<f64> = y.iter().map(|v| v * cy).collect();
                let p = Problem { x: &x, y: &y };
                for (bits, g0) in zones(&x) {
                    let zone: Vec<bool> = (0..x.len()).map(|i| bits[0] >> i & 1 == 1).collect();
                    let Some(m) = zone_brute(&x, &y, &zone) else {
                        continue;
                    };
                    // The origin is in every closure.
                    let m = m.min(y.iter().map(|v| v * v).sum());
                    let g = p.zone_minimum(&zone, g0).unwrap();
                    assert!(
                        close(p.objective(&g), m, &y),
                        "N = {N}, seed {seed}: {} against {m}",
                        p.objective(&g)
                    );
                    let gn = norm(&g);
                    for (i, xi) in x.iter().enumerate() {
                        let t = dot(&g, xi) * if zone[i] { 1.0 } else { -1.0 };
                        assert!(t >= -1e-9 * gn * norm(xi), "N = {N}, seed {seed}: outside");
                    }
                    kinks += usize::from(!p.boundary(&g).is_empty());
                }
            }
            kinks
        }
        // Most zones' minima lie on their boundary: the active set works.
        for (cx, cy) in [(1.0, 1.0), (1e2, 1e-6), (1e-2, 1e6)] {
            let kinks = [check::<2>(cx, cy), check::<3>(cx, cy)];
            assert!(kinks.iter().all(|&k| k > 100), "{kinks:?}");
        }
    }

    #[test]
    fn the_neighbours_of_a_kink_flip_every_combination_of_its_boundary_probes() {
        // g along q̂: the probes with x_q = 0 (in-plane stress increments)
        // are on the boundary, the others are not.
        let g = [0.0, 0.0, 1.0];
        let probes = |on: usize| -> Vec<[f64; 3]> {
            let mut x: Vec<[f64; 3]> = (0..on)
                .map(|k| {
                    let t = 0.4 * k as f64;
                    [t.cos(), t.sin(), 0.0]
                })
                .collect();
            x.extend([[0.3, 0.1, 1.0], [-0.2, 0.5, -1.0]]);
            x
        };
        for on in [1, 3, ALL_COMBINATIONS, ALL_COMBINATIONS + 2] {
            let x = probes(on);
            let y = vec![1.0; x.len()];
            let p = Problem { x: &x, y: &y };
            assert_eq!(p.boundary(&g), (0..on).collect::<Vec<_>>());
            let zone = p.mask(&g);
            let flips: std::collections::BTreeSet<Vec<usize>> = p
                .neighbours(&zone, &g)
                .iter()
                .map(|z| (0..x.len()).filter(|&i| z[i] != zone[i]).collect())
                .collect();
            let expected: std::collections::BTreeSet<Vec<usize>> = if on <= ALL_COMBINATIONS {
                // Every non-empty subset of the boundary probes.
                (1..1usize << on)
                    .map(|bits| (0..on).filter(|k| bits >> k & 1 == 1).collect())
                    .collect()
            } else {
                // Too many: each alone, and all together.
                (0..on)
                    .map(|i| vec![i])
                    .chain([(0..on).collect()])
                    .collect()
            };
            assert_eq!(flips, expected, "{on} probes on the boundary");
        }
    }

    #[test]
    fn a_run_is_kept_for_its_objective_then_for_its_status() {
        let run = |objective: f64, status: HingeStatus| Run::<2> {
            g: [1.0, 0.0],
            objective,
            condition: 1.0,
            iterations: 1,
            status,
            mask: Vec::new(),
            residuals: Vec::new(),
        };
        use HingeStatus::{Boundary, Converged, MaxIterations};
        let order = [Converged, Boundary, MaxIterations];
        for (i, &a) in order.iter().enumerate() {
            for (j, &b) in order.iter().enumerate() {
                // A lower objective wins whatever the statuses.
                assert!(run(1.0, a).better_than(&run(2.0, b)));
                assert!(!run(2.0, a).better_than(&run(1.0, b)));
                // At the same objective the better status wins, and of two
                // equal runs the first found is kept.
                assert_eq!(run(1.0, a).better_than(&run(1.0, b)), i < j, "{a:?} {b:?}");
            }
        }
    }

    #[test]
    fn the_starting_point_matters_and_the_lowest_start_is_kept() {
        // Counts of problems where only the least squares over all probes,
        // or only the one over the probes with y > 0, reaches the global
        // minimum.
        let mut only = [0; 2];
        for (seed, x, y) in small::<3>() {
            let global = brute_force(&x, &y);
            let st = starts(&x, &y, None).unwrap();
            let ends: Vec<f64> = st
                .iter()
                .map(|&g0| iterate(&x, &y, g0, 100).map_or(f64::INFINITY, |r| r.objective))
                .collect();
            let Ok(kept) = hinge(&x, &y, 100, None) else {
                continue;
            };
            let lowest = ends.iter().copied().fold(f64::INFINITY, f64::min);
            assert!(
                close(kept.objective, lowest, &y),
                "seed {seed}: kept {} of {ends:?}",
                kept.objective
            );
            if ends.len() == 2 {
                let reach = [close(ends[0], global, &y), close(ends[1], global, &y)];
                if reach[0] && !reach[1] {
                    only[0] += 1;
                }
                if reach[1] && !reach[0] {
                    only[1] += 1;
                }
            }
            // Started from the global minimum, the search stays there.
            let at = exhaustive(&x, &y).unwrap();
            let warm = hinge(&x, &y, 100, Some(at.g)).unwrap();
            assert!(close(warm.objective, global, &y), "seed {seed}");
        }
        assert!(only[0] > 0 && only[1] > 0, "{only:?}");
    }
}
