//! The speed–accuracy trade: run a study for each setting of a plan (a base
//! scene with some values changed) and several seeds, and tabulate what
//! each setting costs (wall time, particle-steps) against what it gives
//! (scatter of the fitted parameters across seeds, distance from the most
//! accurate setting, engine self-checks).
//!
//! A plan is TOML:
//!
//! ```toml
//! base = "quick"            # scene to vary: embedded name or file
//! seeds = [1, 2, 3]
//! reference = "reference"   # the most accurate setting
//! [[setting]]
//! name = "n1000"
//! set = { "packing.n" = 1000 }
//! [[setting]]
//! name = "n8000"
//! set = { "packing.n" = 8000 }
//! seeds = [1, 2]            # fewer seeds where a setting costs more
//! ```
//!
//! Every run is an ordinary run folder `DIR/<setting>/s<seed>`, so the sweep
//! resumes where it stopped.
use crate::ensemble::{self, SeedData};
use crate::stats;
use calib::{FitRow, Parameter};
use loading::StateRecord;
use probe::probes::Checks;
use scene::sweep::Plan;
use serde::{Deserialize, Serialize};

/// What one run cost and gave.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunOutcome {
    /// Setting.
    pub setting: String,
    /// Seed.
    pub seed: u64,
    /// Discs.
    pub n: usize,
    /// Wall time of prepare + probe + fit.
    pub wall_s: f64,
    /// Particle-steps computed (discs × steps, loading and probes).
    pub particle_steps: f64,
    /// Fits per state.
    pub fits: Vec<FitRow>,
    /// Self-checks per state.
    pub checks: Vec<Checks>,
    /// The stored states (`states.json`): two runs with equal states probed
    /// the same packings.
    pub states: Vec<StateRecord>,
}
/// One row of the trade table: a setting over its seeds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TradeRow {
    /// Setting.
    pub setting: String,
    /// What it changes.
    pub changes: String,
    /// Discs.
    pub n: usize,
    /// Seeds run.
    pub seeds: usize,
    /// Mean wall time of a study (s).
    pub wall_s: f64,
    /// Mean particle-steps of a study.
    pub particle_steps: f64,
    /// Scatter across seeds of `K1`, relative (std/mean, mean over states).
    pub k1_scatter: f64,
    /// Same for `K2`.
    pub k2_scatter: f64,
    /// Same for `K2/K1`.
    pub ratio_scatter: f64,
    /// Scatter across seeds of `M̂1` (rms distance from the mean direction).
    pub m1_scatter: f64,
    /// Same for `N̂1`.
    pub n1_scatter: f64,
    /// True when the distances below are paired by seed with the reference
    /// (the setting probed the very packings of the reference, so that
    /// sample-to-sample scatter cancels and what is left is the numerical
    /// error of the setting); false when they compare seed means (a setting
    /// that changes the packings: disc count, time step, damping, …).
    pub paired: bool,
    /// Relative distance of `K1` from the reference's.
    pub k1_distance: f64,
    /// Same for `K2/K1`.
    pub ratio_distance: f64,
    /// Distance of the mean `M̂1` from the reference's.
    pub m1_distance: f64,
    /// Same for `N̂1`.
    pub n1_distance: f64,
    /// Smallest elastic-linearity R² over seeds and states.
    pub elastic_r2_min: f64,
    /// Mean `|homogeneity ratio − 1|`.
    pub homogeneity_error: f64,
    /// Fraction of probes whose runs converged.
    pub converged_fraction: f64,
    /// Root sum of squares of the four distances.
    pub error: f64,
}
// The sweep's tables show 0 where a statistic is undefined (no value, or
// one seed).
fn mean(v: &[f64]) -> f64 {
    stats::mean(v).unwrap_or(0.0)
}
fn std(v: &[f64]) -> f64 {
    stats::std(v).unwrap_or(0.0)
}
/// `x` relative to `|m|`; 0 where `m` is 0.
fn rel(x: f64, m: f64) -> f64 {
    if m.abs() > 0.0 { x / m.abs() } else { 0.0 }
}
fn mean_vec(v: &[[f64; 3]]) -> [f64; 3] {
    stats::mean_components(v).unwrap_or([0.0; 3])
}
fn dist(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    (0..3).map(|i| (a[i] - b[i]).powi(2)).sum::<f64>().sqrt()
}
/// Per state: `(k1, k2, ratio, m1, n1)` of each seed.
type PerState = Vec<(String, Vec<(f64, f64, f64, [f64; 3], [f64; 3])>)>;
fn per_state(runs: &[&RunOutcome]) -> PerState {
    let mut out: PerState = Vec::new();
    for r in runs {
        for f in &r.fits {
            let v = (f.k1_kbar, f.k2_kbar, f.k2_over_k1, f.m1, f.n1);
            match out.iter_mut().find(|(s, _)| *s == f.state) {
                Some((_, list)) => list.push(v),
                None => out.push((f.state.clone(), vec![v])),
            }
        }
    }
    out
}
/// The four distances of `run` from the reference run `r` of the same seed:
/// relative for `K1` and `K2/K1`, Euclidean for the unit vectors, mean over
/// the states both have.
fn paired_distance(run: &RunOutcome, r: &RunOutcome) -> [f64; 4] {
    let mut d = [Vec::new(), Vec::new(), Vec::new(), Vec::new()];
    for f in &run.fits {
        if let Some(g) = r.fits.iter().find(|g| g.state == f.state) {
            d[0].push(rel((f.k1_kbar - g.k1_kbar).abs(), g.k1_kbar));
            d[1].push(rel((f.k2_over_k1 - g.k2_over_k1).abs(), g.k2_over_k1));
            d[2].push(dist(&f.m1, &g.m1));
            d[3].push(dist(&f.n1, &g.n1));
        }
    }
    [mean(&d[0]), mean(&d[1]), mean(&d[2]), mean(&d[3])]
}
/// The sweep's table: each setting's runs against the plan's reference, one
/// row per setting.
pub fn summarise(plan: &Plan, runs: &[RunOutcome]) -> Vec<TradeRow> {
    let of =
        |name: &str| -> Vec<&RunOutcome> { runs.iter().filter(|r| r.setting == name).collect() };
    let ref_runs = of(&plan.reference);
    let reference = per_state(&ref_runs);
    // Paired when every seed probed the very packings of the reference.
    let same_packings = |rs: &[&RunOutcome]| {
        rs.iter().all(|r| {
            ref_runs
                .iter()
                .any(|q| q.seed == r.seed && q.states == r.states)
        })
    };
    plan.setting
        .iter()
        .filter_map(|s| {
            let rs = of(&s.name);
            if rs.is_empty() {
                return None;
            }
            let paired = same_packings(&rs);
            let states = per_state(&rs);
            let mut sc = [Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new()];
            let mut di = [Vec::new(), Vec::new(), Vec::new(), Vec::new()];
            for (name, vals) in &states {
                let k1: Vec<f64> = vals.iter().map(|v| v.0).collect();
                let k2: Vec<f64> = vals.iter().map(|v| v.1).collect();
                let ra: Vec<f64> = vals.iter().map(|v| v.2).collect();
                let m1: Vec<[f64; 3]> = vals.iter().map(|v| v.3).collect();
                let n1: Vec<[f64; 3]> = vals.iter().map(|v| v.4).collect();
                let (mm, mn) = (mean_vec(&m1), mean_vec(&n1));
                sc[0].push(rel(std(&k1), mean(&k1)));
                sc[1].push(rel(std(&k2), mean(&k2)));
                sc[2].push(rel(std(&ra), mean(&ra)));
                let spread = |v: &[[f64; 3]], m: &[f64; 3]| {
                    (v.iter().map(|x| dist(x, m).powi(2)).sum::<f64>() / v.len() as f64).sqrt()
                };
                sc[3].push(spread(&m1, &mm));
                sc[4].push(spread(&n1, &mn));
                if paired {
                    continue;
                }
                if let Some((_, rv)) = reference.iter().find(|(n, _)| n == name) {
                    let rk1 = mean(&rv.iter().map(|v| v.0).collect::<Vec<_>>());
                    let rra = mean(&rv.iter().map(|v| v.2).collect::<Vec<_>>());
                    let rm1 = mean_vec(&rv.iter().map(|v| v.3).collect::<Vec<_>>());
                    let rn1 = mean_vec(&rv.iter().map(|v| v.4).collect::<Vec<_>>());
                    di[0].push(rel((mean(&k1) - rk1).abs(), rk1));
                    di[1].push(rel((mean(&ra) - rra).abs(), rra));
                    di[2].push(dist(&mm, &rm1));
                    di[3].push(dist(&mn, &rn1));
                }
            }
            if paired {
                for run in &rs {
                    if let Some(r) = ref_runs.iter().find(|r| r.seed == run.seed) {
                        let d = paired_distance(run, r);
                        for (acc, v) in di.iter_mut().zip(d) {
                            acc.push(v);
                        }
                    }
                }
            }
            let checks: Vec<&Checks> = rs.iter().flat_map(|r| r.checks.iter()).collect();
            let n_probes: usize = checks.iter().map(|c| c.n_probes).sum();
            let n_conv: usize = checks.iter().map(|c| c.n_converged).sum();
            let d: Vec<f64> = di.iter().map(|v| mean(v)).collect();
            Some(TradeRow {
                setting: s.name.clone(),
                changes: if s.set.is_empty() {
                    "(base)".into()
                } else {
                    s.set
                        .iter()
                        .map(|(k, v)| format!("{k} = {v}"))
                        .collect::<Vec<_>>()
                        .join(", ")
                },
                n: rs[0].n,
                seeds: rs.len(),
                wall_s: mean(&rs.iter().map(|r| r.wall_s).collect::<Vec<_>>()),
                particle_steps: mean(&rs.iter().map(|r| r.particle_steps).collect::<Vec<_>>()),
                k1_scatter: mean(&sc[0]),
                k2_scatter: mean(&sc[1]),
                ratio_scatter: mean(&sc[2]),
                m1_scatter: mean(&sc[3]),
                n1_scatter: mean(&sc[4]),
                paired,
                k1_distance: d[0],
                ratio_distance: d[1],
                m1_distance: d[2],
                n1_distance: d[3],
                elastic_r2_min: checks
                    .iter()
                    .filter_map(|c| c.elastic_r2)
                    .fold(f64::INFINITY, f64::min)
                    .min(1.0),
                homogeneity_error: mean(
                    &checks
                        .iter()
                        .filter_map(|c| c.homogeneity_ratio)
                        .map(|h| (h - 1.0).abs())
                        .collect::<Vec<_>>(),
                ),
                converged_fraction: if n_probes > 0 {
                    n_conv as f64 / n_probes as f64
                } else {
                    0.0
                },
                error: d.iter().map(|x| x * x).sum::<f64>().sqrt(),
            })
        })
        .collect()
}
/// One row of `states.csv`: a setting at one stored state, over its seeds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StateRow {
    /// Setting.
    pub setting: String,
    /// Its `x` value, if the plan gives one.
    pub x: Option<f64>,
    /// Its line in the convergence figure, if the plan gives one.
    pub series: Option<String>,
    /// State.
    pub state: String,
    /// Discs.
    pub n: usize,
    /// Seeds with a fit of this state.
    pub seeds: usize,
    /// Mean `K1·k̄`.
    pub k1_kbar: f64,
    /// Scatter of `K1` across seeds, relative (std/mean; 0 for one seed).
    pub k1_scatter: f64,
    /// `√n` times `k1_scatter`: constant when the scatter between packings
    /// falls as `1/√n`.
    pub k1_scatter_sqrt_n: f64,
    /// Mean over seeds of `K1/K1_ref − 1`, paired by seed.
    pub k1_vs_ref: f64,
    /// Its standard deviation over seeds.
    pub k1_vs_ref_sd: f64,
    /// Mean `K2·k̄`.
    pub k2_kbar: f64,
    /// Mean over seeds of `K2/K2_ref − 1`, paired by seed.
    pub k2_vs_ref: f64,
    /// Mean `M̂1` component along `q̂`.
    pub m1_q: f64,
    /// Mean over seeds of `M̂1_q − M̂1_q,ref`, paired by seed.
    pub m1_q_vs_ref: f64,
    /// Mean `N̂1` component along `d̂`.
    pub n1_d: f64,
    /// Mean `K2/K1`.
    pub k2_over_k1: f64,
    /// Mean over seeds of `|N̂1 − N̂1,ref|`, paired by seed.
    pub n1_vs_ref: f64,
    /// Mean first-order homogeneity ratio (1 when homogeneous).
    pub homogeneity_ratio: Option<f64>,
    /// Mean null-probe drift over the median probe strain.
    pub null_drift_ratio: Option<f64>,
    /// Mean probe ramp in shear-wave crossings of the cell.
    pub ramp_crossings: Option<f64>,
    /// Mean of the median steps of a probe run.
    pub median_steps: f64,
    /// Mean porosity.
    pub porosity: f64,
    /// Mean coordination number.
    pub coordination: f64,
    /// Mean fabric anisotropy.
    pub anisotropy: f64,
    /// Mean fraction of contacts at the Coulomb limit.
    pub sliding_fraction: Option<f64>,
    /// Mean fraction of contacts with mobilised friction ≥ 0.9.
    pub near_limit_fraction: Option<f64>,
    /// Mean mobilised friction `|f_t|/(μ·f_n)`.
    pub mobilisation: Option<f64>,
}
/// Per setting and stored state: the fitted parameters and state measures
/// over the setting's seeds (the ensemble's statistics of those seeds, the
/// state measures over the seeds that fitted the state), the probes'
/// self-checks, and the distance from the reference setting paired by seed.
pub fn state_rows(plan: &Plan, runs: &[RunOutcome]) -> Vec<StateRow> {
    let find =
        |setting: &str, seed: u64| runs.iter().find(|r| r.setting == setting && r.seed == seed);
    let mut out = Vec::new();
    for setting in &plan.setting {
        let mine: Vec<&RunOutcome> = runs.iter().filter(|r| r.setting == setting.name).collect();
        let Some(first) = mine.first() else { continue };
        let seeds: Vec<SeedData> = mine
            .iter()
            .map(|r| SeedData {
                seed: r.seed,
                states: r.states.clone(),
                fits: r.fits.clone(),
                failures: Vec::new(),
            })
            .collect();
        let combined = ensemble::aggregate(&first.setting, first.n, &seeds);
        for f0 in &first.fits {
            let Some(st) = combined.states.iter().find(|s| s.state == f0.state) else {
                continue;
            };
            // A quantity's values over the seeds that fitted the state.
            let values = |q: &str| -> Vec<f64> {
                st.get(q).map_or_else(Vec::new, |s| {
                    s.values
                        .iter()
                        .filter(|v| st.fitted.contains(&v.seed))
                        .map(|v| v.value)
                        .collect()
                })
            };
            let value_of = |p: Parameter| values(p.key());
            let (k1, k2, ratio) = (
                value_of(Parameter::K1),
                value_of(Parameter::K2),
                value_of(Parameter::K2OverK1),
            );
            let (mq, nd) = (value_of(Parameter::M1Q), value_of(Parameter::N1D));
            let (mut k1r, mut k2r, mut mqr, mut n1r) =
                (Vec::new(), Vec::new(), Vec::new(), Vec::new());
            let (mut homog, mut drift, mut cross, mut steps) =
                (Vec::new(), Vec::new(), Vec::new(), Vec::new());
            for r in &mine {
                let Some(f) = r.fits.iter().find(|f| f.state == f0.state) else {
                    continue;
                };
                if let Some(c) = r.checks.iter().find(|c| c.state == f0.state) {
                    homog.extend(c.homogeneity_ratio);
                    drift.extend(c.null_drift_ratio);
                    cross.extend(c.ramp_crossings);
                    steps.push(c.median_steps as f64);
                }
                let reference = find(&plan.reference, r.seed)
                    .and_then(|x| x.fits.iter().find(|g| g.state == f0.state));
                if let Some(g) = reference {
                    k1r.push(f.k1_kbar / g.k1_kbar - 1.0);
                    k2r.push(f.k2_kbar / g.k2_kbar - 1.0);
                    mqr.push(f.m1[2] - g.m1[2]);
                    n1r.push(dist(&f.n1, &g.n1));
                }
            }
            let opt = |v: &[f64]| (!v.is_empty()).then(|| mean(v));
            let k1_scatter = rel(std(&k1), mean(&k1));
            out.push(StateRow {
                setting: setting.name.clone(),
                x: setting.x,
                series: setting.series.clone(),
                state: f0.state.clone(),
                n: first.n,
                seeds: k1.len(),
                k1_kbar: mean(&k1),
                k1_scatter,
                k1_scatter_sqrt_n: k1_scatter * (first.n as f64).sqrt(),
                k1_vs_ref: mean(&k1r),
                k1_vs_ref_sd: std(&k1r),
                k2_kbar: mean(&k2),
                k2_vs_ref: mean(&k2r),
                m1_q: mean(&mq),
                m1_q_vs_ref: mean(&mqr),
                n1_d: mean(&nd),
                k2_over_k1: mean(&ratio),
                n1_vs_ref: mean(&n1r),
                homogeneity_ratio: opt(&homog),
                null_drift_ratio: opt(&drift),
                ramp_crossings: opt(&cross),
                median_steps: mean(&steps),
                porosity: mean(&values("porosity")),
                coordination: mean(&values("coordination")),
                anisotropy: mean(&values("anisotropy")),
                sliding_fraction: opt(&values("sliding_fraction")),
                near_limit_fraction: opt(&values("near_limit_fraction")),
                mobilisation: opt(&values("mobilisation")),
            });
        }
    }
    out
}
