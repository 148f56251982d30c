//! The incremental response of a state to a small stress increment with
//! sliding and opening contacts, by a static solve.
//!
//! In 2D the Coulomb cone of a contact is a pair of lines, so over an
//! increment each contact follows one of three linear branches
//! ([`Branch`]): it sticks (the tangential spring), slides (`f_t = ±μ·f_n`
//! whatever the slip) or opens (its force falls to zero). For a given
//! branch of every contact the network is linear, and the cell strain
//! follows from the stress increment by condensation, as for the elastic
//! tensor. Which branch each contact follows is a complementarity
//! condition, found here by an active set: guess (the branches of the
//! previous sub-increment, at the start the contacts at the Coulomb limit
//! sliding), solve, check each contact against its law, change the
//! branches that fail, and solve again until none fails. The solves of one
//! sub-increment share one factorisation of its network: the contacts that
//! changed branch since are low-rank updates of it (`crate::update`), and
//! the network is factorised again only where their rank passes
//! [`IncrementOptions::updates`] or the update misses a fresh solve's
//! residual. The answers are a fresh factorisation's to round-off.
//!
//! The increment is split into sub-increments; after each, the discs, the
//! cell and the contact forces are moved to the new configuration and the
//! network is linearised again there, so contacts that close or open,
//! and the turning of the loaded ones, enter the next sub-increment. A
//! contact that reaches its cone within a sub-increment is solved on the
//! sliding branch for the whole of it and its force set to the cone at
//! the end, an error of at most one sub-increment's share.
//!
//! What it cannot do is reported with the response, not as an error
//! ([`Outcome`]): an active set that cycles or does not settle, a tangent
//! that is singular for the branches found (a mechanism), or a sub-increment
//! whose second-order work `dσ:dε` is not positive (Hill's criterion of
//! stability lost along the increment). With non-associated sliding the
//! branches need not be unique: on the DEM states measured
//! (`docs/physics.md`, "Static probes") the flagged probes are loading
//! directions that cycle with positive second-order work, and some settled
//! ones find a branch set with more sliding than the dynamic path takes.

use crate::StaticError;
use crate::network::{Branch, Law, Network, NetworkOptions};
use crate::update::Updated;
use dem_core::{Mat2, State, Vec2};
use plasticity::SQRT_2;
use serde::{Deserialize, Serialize};
use std::collections::HashMap;

/// Choices of the incremental solve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IncrementOptions {
    /// Friction coefficient `μ` of the contacts over the increment
    /// (`f64::INFINITY` suppresses sliding).
    pub mu: f64,
    /// Sub-increments the stress increment is split into (at least 1).
    pub substeps: usize,
    /// Largest number of solves of the active set in one sub-increment.
    pub max_passes: usize,
    /// A spring `α·k̄_n` from every unknown to the affine field, `α` this
    /// factor of the mean normal stiffness: it gives the free modes of
    /// single discs (a disc whose every contact slides rotates freely) a
    /// finite answer, which the active set then corrects. Small enough to
    /// leave the stiff modes as they are (1e-9).
    pub regularisation: f64,
    /// Keep the terms of the forces already carried (as the elastic
    /// tensor does).
    pub geometric: bool,
    /// An active set that cycles, or does not settle, is accepted where
    /// its best solution breaks no contact's law by more than this
    /// fraction of the mean normal force (1e-4, the unbalanced-force ratio
    /// a dynamic probe settles at; 1e-3 lets cycles among the first, far
    /// from settled, sets pass at 4,000 discs).
    pub accept: f64,
    /// Or where the sets it cycles through give the same cell strain to
    /// this fraction of it (1e-3): the contacts it flips do not change
    /// the answer.
    pub accept_strain: f64,
    /// Largest rank of the low-rank updates of one factorisation
    /// (`crate::update`): a solve of the active set whose branches differ
    /// from those factorised by more is factorised afresh, as is every
    /// solve with 0; four times as many ranks are kept at most. 256: at
    /// 4,000 and 50,000 discs a probe then takes a quarter of the time it
    /// takes without updates, to round-off the same strain; 64 is as fast
    /// at 4,000, 1,024 slower there (the dense capacitance grows).
    pub updates: usize,
}

impl Default for IncrementOptions {
    fn default() -> Self {
        IncrementOptions {
            mu: 0.5,
            substeps: 4,
            max_passes: 60,
            regularisation: 1e-9,
            geometric: true,
            accept: 1e-4,
            accept_strain: 1e-3,
            updates: 256,
        }
    }
}

/// How an incremental solve ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Outcome {
    /// Every sub-increment found branches that satisfy every contact's law,
    /// with positive second-order work.
    Converged,
    /// The active set came back to a set of branches it had tried.
    Cycling,
    /// The active set did not settle within `max_passes` solves.
    NotConverged,
    /// The tangent of the branches found is singular: a mechanism.
    Singular,
    /// The second-order work `dσ:dε` of a sub-increment is not positive.
    Unstable,
}

impl Outcome {
    /// True for [`Outcome::Converged`].
    pub fn converged(self) -> bool {
        self == Outcome::Converged
    }
}

/// Counts of the contacts' branches.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct BranchCounts {
    /// Sticking contacts.
    pub stick: usize,
    /// Sliding contacts.
    pub slide: usize,
    /// Opening contacts.
    pub open: usize,
}

/// The response of a state to a stress increment.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct IncrementResponse {
    /// The stress increment reached, `[xx, yy, xy]` (Love–Weber of the
    /// final configuration less that of the start).
    pub dsigma: [f64; 3],
    /// The strain increment of the cell, `[xx, yy, xy]` (tensor shear).
    pub deps: [f64; 3],
    /// How the solve ended (the first failure, where one occurred).
    pub outcome: Outcome,
    /// The sub-increment (from 0) of that failure.
    pub failed_substep: Option<usize>,
    /// Sub-increments done.
    pub substeps: usize,
    /// Solves of the active set over all sub-increments.
    pub passes: usize,
    /// Sparse factorisations of the network's tangent among them (the
    /// others are low-rank updates of one, `IncrementOptions::updates`).
    #[serde(default)]
    pub factorisations: usize,
    /// The branches of the last sub-increment.
    pub branches: BranchCounts,
    /// Contacts at the Coulomb limit in the state (`|f_t| ≥ μ·f_n` to
    /// round-off).
    pub at_limit: usize,
    /// Smallest normalised second-order work `dσ:dε/(|dσ|·|dε|)` of the
    /// sub-increments done (none for a null increment, or a failure in the
    /// first).
    pub second_order_work: Option<f64>,
}

/// One solve of the network for a set of branches: the unknowns and the
/// Mandel cell strain.
struct Solution {
    u: Vec<f64>,
    e: [f64; 3],
}

/// Solve `net` (the branches are built into it) for the Mandel stress
/// increment `target`, each solve of its tangent `K_uu + α·I` by
/// `solve_k` (`None` where it is singular); `None` where the tangent is
/// singular.
fn solve(
    net: &Network,
    target: &[f64; 3],
    solve_k: impl FnOnce(&[Vec<f64>]) -> Option<Vec<Vec<f64>>>,
) -> Option<Solution> {
    let n = net.n_dof;
    // Columns: the responses to the three unit cell strains and to the
    // released loads.
    let b: Vec<Vec<f64>> = (0..4)
        .map(|j| {
            (0..n)
                .map(|i| if j < 3 { -net.k_ue[i][j] } else { net.c_u[i] })
                .collect()
        })
        .collect();
    let x = solve_k(&b)?;
    let mut d = net.s_e;
    let mut c = net.s_0;
    for m in 0..3 {
        for (i, s) in net.s_u[m].iter().enumerate() {
            for e in 0..3 {
                d[m][e] += s * x[e][i];
            }
            c[m] += s * x[3][i];
        }
    }
    let rhs = [0, 1, 2].map(|m| target[m] - c[m]);
    let e = solve3(&d, &rhs)?;
    let u = (0..n)
        .map(|i| x[0][i] * e[0] + x[1][i] * e[1] + x[2][i] * e[2] + x[3][i])
        .collect();
    Some(Solution { u, e })
}

/// The relative residual of a solve of the tangent.
const SOLVE_TOL: f64 = 1e-6;

/// Solve the tangent of `net` (its contacts on `branches`, friction `mu`,
/// the spring `alpha`) for the columns `b`: by an update of `factored`
/// where it can answer, else by a fresh factorisation kept in `factored`
/// for the next (counted in `factorisations`); `None` where the tangent is
/// singular.
fn solve_updated(
    factored: &mut Option<Updated>,
    factorisations: &mut usize,
    net: &Network,
    branches: &[Branch],
    (mu, alpha, max_rank): (f64, f64, usize),
    b: &[Vec<f64>],
) -> Option<Vec<Vec<f64>>> {
    if let Some(x) = factored
        .as_mut()
        .and_then(|f| f.solve(net, branches, mu, alpha, b, SOLVE_TOL))
    {
        return Some(x);
    }
    *factorisations += 1;
    let f = factored.insert(Updated::new(net, branches, alpha, max_rank)?);
    f.solve(net, branches, mu, alpha, b, SOLVE_TOL)
}

/// `D·e = b` by Cramer's rule; `None` where `D` is singular.
fn solve3(d: &[[f64; 3]; 3], b: &[f64; 3]) -> Option<[f64; 3]> {
    let det = crate::solve::det3(d);
    let scale = d.iter().flatten().map(|v| v.abs()).fold(0.0, f64::max);
    if det.is_nan() || det.abs() <= 1e-14 * scale.powi(3) {
        return None;
    }
    Some([0, 1, 2].map(|j| {
        let mut m = *d;
        for i in 0..3 {
            m[i][j] = b[i];
        }
        crate::solve::det3(&m) / det
    }))
}

/// The contact law checked against a solution: the branch each contact of
/// the network should follow, and how far the current one is violated
/// (force units).
fn check(
    net: &Network,
    sol: &Solution,
    branches: &[Branch],
    mu: f64,
    tol: f64,
) -> Vec<(usize, Branch, f64)> {
    let mut changes = Vec::new();
    for l in &net.links {
        let dn = l.apply(&l.normal, &sol.u, &sol.e);
        let ds = l.apply(&l.slip, &sol.u, &sol.e);
        let f_n = l.f_n - l.k_n * dn;
        let trial = l.f_t - l.k_t * ds;
        let now = branches[l.pair];
        let want = match now {
            _ if f_n < -tol && now != Branch::Open => Some((Branch::Open, -f_n)),
            Branch::Open => (f_n > tol).then_some((Branch::Stick, f_n)),
            Branch::Stick => {
                let excess = trial.abs() - mu * f_n;
                (excess > tol).then(|| {
                    (
                        Branch::Slide {
                            sign: trial.signum(),
                        },
                        excess,
                    )
                })
            }
            Branch::Slide { sign } => {
                // Slip against the friction: the spring alone stays inside
                // the cone.
                let slack = mu * f_n - sign * trial;
                (slack > tol).then_some((Branch::Stick, slack))
            }
        };
        if let Some((b, by)) = want {
            changes.push((l.pair, b, by));
        }
    }
    changes
}

fn counts(net: &Network, branches: &[Branch]) -> BranchCounts {
    let mut c = BranchCounts::default();
    for l in &net.links {
        match branches[l.pair] {
            Branch::Stick => c.stick += 1,
            Branch::Slide { .. } => c.slide += 1,
            Branch::Open => c.open += 1,
        }
    }
    c
}

/// The Mandel strain as a tensor.
fn strain_tensor(e: &[f64; 3]) -> Mat2 {
    let s = e[2] / SQRT_2;
    Mat2::new(e[0], s, s, e[1])
}

/// Move `state` and `h` by a solution: discs by the affine field and their
/// fluctuations, the cell by the strain, and the contacts' forces by their
/// branches; then every tracked pair's normal force from the new geometry
/// (pairs that close start with no tangential force).
fn advance(
    state: &mut State,
    h: &mut Mat2,
    net: &Network,
    sol: &Solution,
    branches: &[Branch],
    mu: f64,
) {
    let grad = strain_tensor(&sol.e);
    let at = |c: usize| if c == usize::MAX { 0.0 } else { sol.u[c] };
    let discs = &mut state.discs;
    for (i, d) in net.dof.iter().enumerate() {
        let x = discs.pos[i];
        discs.pos[i] = x + grad.apply(x) + Vec2::new(at(d[0]), at(d[1]));
        discs.angle[i] += at(d[2]);
    }
    *h += grad.mul_mat(h);
    let c = &mut state.contacts;
    for l in &net.links {
        let ds = l.apply(&l.slip, &sol.u, &sol.e);
        c.ft[l.pair] = match branches[l.pair] {
            Branch::Stick => l.f_t - l.k_t * ds,
            // Set to the limit below, with the new normal force.
            Branch::Slide { sign } => sign,
            Branch::Open => 0.0,
        };
    }
    let law = state.params.law;
    for (k, branch) in branches.iter().enumerate() {
        let (a, b) = (c.a()[k] as usize, c.b()[k] as usize);
        let (ra, rb) = (discs.radius[a], discs.radius[b]);
        let overlap = ra + rb - c.branch(k, &discs.pos, h).norm();
        let was = c.normal_force[k] > 0.0;
        if overlap > 0.0 {
            let f_n = law.normal_stiffness(ra, rb) * overlap;
            c.normal_force[k] = f_n;
            let cap = mu * f_n;
            c.ft[k] = if !was {
                0.0
            } else if let Branch::Slide { sign } = *branch {
                sign * cap
            } else {
                c.ft[k].clamp(-cap, cap)
            };
        } else {
            c.normal_force[k] = 0.0;
            c.ft[k] = 0.0;
        }
    }
}

/// The Love–Weber stress of every contact of `state` in the cell `h`, with
/// the normal forces of the geometry (`k_n·δ`, as the network has them;
/// the state's own are those of its last force evaluation, one step
/// behind its positions).
fn stress(state: &State, h: &Mat2) -> plasticity::Sym2 {
    let (c, d) = (&state.contacts, &state.discs);
    let law = state.params.law;
    let mut m = Mat2::ZERO;
    for k in c.active() {
        let (a, b) = (c.a()[k] as usize, c.b()[k] as usize);
        let l = c.branch(k, &d.pos, h);
        let dist = l.norm();
        let overlap = d.radius[a] + d.radius[b] - dist;
        if overlap > 0.0 {
            let n = l * (1.0 / dist);
            let f_n = law.normal_stiffness(d.radius[a], d.radius[b]) * overlap;
            m += (n * f_n + n.perp() * c.ft[k]).outer(l);
        }
    }
    dem_cell::love_weber(&m, h.det()).0
}

/// The response of `state` in the cell `h` to the stress increment
/// `dsigma` (`[xx, yy, xy]`, the sign convention of the engine's stress),
/// with every component of the cell's stress controlled.
pub fn stress_increment(
    state: &State,
    h: &Mat2,
    dsigma: [f64; 3],
    opts: &IncrementOptions,
) -> Result<IncrementResponse, StaticError> {
    let mu = opts.mu;
    let net_opts = NetworkOptions {
        geometric: opts.geometric,
        pinned: None,
    };
    let mut st = state.clone();
    let mut cell = *h;
    let c = &st.contacts;
    let mut branches: Vec<Branch> = (0..c.len())
        .map(|k| {
            let (f_n, f_t) = (c.normal_force[k], c.ft[k]);
            if f_n > 0.0 && f_t.abs() >= mu * f_n * (1.0 - 1e-9) {
                Branch::Slide { sign: f_t.signum() }
            } else {
                Branch::Stick
            }
        })
        .collect();
    let at_limit = branches
        .iter()
        .filter(|b| matches!(b, Branch::Slide { .. }))
        .count();
    let start = Network::build(&st, &cell, net_opts)?;
    let sigma0 = stress(&st, &cell);
    let mean = |f: &dyn Fn(&crate::Link) -> f64| {
        start.links.iter().map(f).sum::<f64>() / start.links.len().max(1) as f64
    };
    let alpha = opts.regularisation * mean(&|l| l.k_n);
    let tol = 1e-9 * mean(&|l| l.f_n);
    let accept = opts.accept * mean(&|l| l.f_n);
    drop(start);
    let m = opts.substeps.max(1);
    let target = plasticity::Sym2::from_array(dsigma).mandel().0;

    let mut outcome = Outcome::Converged;
    let mut failed = None;
    let mut passes = 0;
    let mut factorisations = 0;
    let mut work: Option<f64> = None;
    let mut last = BranchCounts::default();
    let mut done = 0;
    'substeps: for s in 0..m {
        // Equal sub-increments of the stress. (Aiming each at the stress of
        // its end of the path from the stress reached instead would chase
        // the forces that the sliding contacts' return to their cone puts
        // outside the solve: at 4,000 discs that doubles the plastic strain
        // of the loading directions.)
        let step: [f64; 3] = target.map(|t| t / m as f64);
        let step_norm = step.iter().map(|v| v * v).sum::<f64>().sqrt();
        // Each pass's set of branches and how far its solution violates the
        // law, for a set that cycles or does not settle.
        let mut tried: Vec<(Vec<Branch>, f64, [f64; 3])> = Vec::new();
        let mut seen: HashMap<Vec<u8>, usize> = HashMap::new();
        let mut settle: Option<usize> = None;
        // After a first cycle, one contact is changed per pass: the one
        // that breaks its law most.
        let mut single = false;
        // The factorisation of this sub-increment's network, for updates.
        let mut factored: Option<Updated> = None;
        let (net, sol) = loop {
            let law = Law::Branches {
                branches: &branches,
                mu,
            };
            let net = Network::build_with(&st, &cell, net_opts, law)?;
            passes += 1;
            let sol = solve(&net, &step, |b| {
                if opts.updates == 0 {
                    factorisations += 1;
                    crate::solve::lu_solve(net.n_dof, &net.k_uu, alpha, b, SOLVE_TOL)
                } else {
                    let how = (mu, alpha, opts.updates);
                    solve_updated(&mut factored, &mut factorisations, &net, &branches, how, b)
                }
            });
            let Some(sol) = sol else {
                outcome = Outcome::Singular;
                failed = Some(s);
                break 'substeps;
            };
            if settle.is_some() {
                break (net, sol);
            }
            let changes = check(&net, &sol, &branches, mu, tol);
            if changes.is_empty() {
                break (net, sol);
            }
            let key: Vec<u8> = net
                .links
                .iter()
                .map(|l| match branches[l.pair] {
                    Branch::Stick => 0,
                    Branch::Slide { sign } if sign > 0.0 => 1,
                    Branch::Slide { .. } => 2,
                    Branch::Open => 3,
                })
                .collect();
            let violation = changes.iter().map(|c| c.2).fold(0.0, f64::max);
            let pass = tried.len();
            tried.push((branches.clone(), violation, sol.e));
            let first = *seen.entry(key).or_insert(pass);
            let repeated = first != pass;
            if repeated && !single && pass + 1 < opts.max_passes {
                let (i, _) = tried[first..]
                    .iter()
                    .enumerate()
                    .map(|(i, t)| (first + i, t.1))
                    .fold((first, f64::INFINITY), |b, t| if t.1 < b.1 { t } else { b });
                single = true;
                seen.clear();
                branches = tried[i].0.clone();
                continue;
            }
            if repeated || pass + 1 >= opts.max_passes {
                // The passes of the cycle, or the last few: solve again with
                // the set among them that violates the law least. A set that
                // violates it by less than `accept` (a contact on the edge
                // of two branches, which the active set flips back and
                // forth) is a solution to that tolerance.
                let from = if repeated {
                    first
                } else {
                    pass.saturating_sub(8)
                };
                let (i, violation) = tried[from..]
                    .iter()
                    .enumerate()
                    .map(|(i, t)| (from + i, t.1))
                    .fold((from, f64::INFINITY), |b, t| if t.1 < b.1 { t } else { b });
                // Nor does it matter where the sets of the cycle give the
                // same strain to `accept_strain` of it.
                let e_best = tried[i].2;
                let size = e_best.iter().map(|v| v * v).sum::<f64>().sqrt();
                let spread = tried[from..]
                    .iter()
                    .map(|t| {
                        (0..3)
                            .map(|j| (t.2[j] - e_best[j]).powi(2))
                            .sum::<f64>()
                            .sqrt()
                    })
                    .fold(0.0, f64::max);
                let settled = violation <= accept || spread <= opts.accept_strain * size;
                if !settled && outcome.converged() {
                    outcome = if repeated {
                        Outcome::Cycling
                    } else {
                        Outcome::NotConverged
                    };
                    failed = Some(s);
                }
                // Go on with that solution: the failure is data.
                branches = tried[i].0.clone();
                settle = Some(i);
                continue;
            }
            if single {
                let &(k, b, _) = changes
                    .iter()
                    .fold(&changes[0], |w, c| if c.2 > w.2 { c } else { w });
                branches[k] = b;
            } else {
                for (k, b, _) in changes {
                    branches[k] = b;
                }
            }
        };
        // Hill's criterion over the sub-increment (a null increment has no
        // work to check).
        if step_norm > 0.0 {
            let w: f64 = (0..3).map(|i| step[i] * sol.e[i]).sum();
            let e_norm = sol.e.iter().map(|v| v * v).sum::<f64>().sqrt();
            let w = w / (step_norm * e_norm).max(f64::MIN_POSITIVE);
            work = Some(work.map_or(w, |o: f64| o.min(w)));
            if (w.is_nan() || w <= 0.0) && outcome.converged() {
                outcome = Outcome::Unstable;
                failed = Some(s);
            }
        }
        last = counts(&net, &branches);
        advance(&mut st, &mut cell, &net, &sol, &branches, mu);
        // Contacts that opened start again from the stick branch should
        // they close.
        for (k, b) in branches.iter_mut().enumerate() {
            if st.contacts.normal_force[k] <= 0.0 {
                *b = Branch::Stick;
            }
        }
        done = s + 1;
    }
    let sigma1 = stress(&st, &cell);
    let ds = sigma1 - sigma0;
    let f = cell.mul_mat(&h.inverse().expect("a stored cell is not singular"));
    Ok(IncrementResponse {
        dsigma: [ds.xx, ds.yy, ds.xy],
        deps: [f.xx - 1.0, f.yy - 1.0, 0.5 * (f.xy + f.yx)],
        outcome,
        failed_substep: failed,
        substeps: done,
        passes,
        factorisations,
        branches: last,
        at_limit,
        second_order_work: work,
    })
}
