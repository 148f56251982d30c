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
//! ```
//!
//! Every run is an ordinary run folder `DIR/<setting>/s<seed>`, so the sweep
//! resumes where it stopped.

use crate::pipeline::{self, Checks, Loaded};
use crate::report::plot::{Figure, Item, Legend, Marker, Panel, palette};
use anyhow::{Context, Result, bail};
use calib::FitRow;
use probe::probes;
use probe::run::{read_json, write_atomic, write_csv};
use probe::{RunDir, Scene, StateRecord};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The embedded default plan.
pub const DEFAULT_PLAN: &str = include_str!("../data/tradeoff/default.toml");

/// A sweep.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Plan {
    /// The scene the settings change.
    pub base: String,
    /// Seeds of the packing, one run per seed and setting.
    pub seeds: Vec<u64>,
    /// Name of the most accurate setting, the reference of the distances.
    pub reference: String,
    /// The settings.
    pub setting: Vec<Setting>,
}

/// One setting: a name and scene values to change (dotted keys).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Setting {
    /// Name (also the folder of its runs).
    pub name: String,
    /// Scene values, by dotted key (`"probes.size" = 3e-3`).
    #[serde(default)]
    pub set: toml::Table,
}

impl Plan {
    /// Parse and check a plan.
    pub fn from_toml(text: &str, origin: &str) -> Result<Plan> {
        let plan: Plan = toml::from_str(text).map_err(|e| anyhow::anyhow!("plan {origin}: {e}"))?;
        if plan.seeds.is_empty() {
            bail!("plan {origin}: `seeds` is empty");
        }
        if plan.setting.is_empty() {
            bail!("plan {origin}: no [[setting]]");
        }
        for (i, s) in plan.setting.iter().enumerate() {
            if s.name.is_empty() || s.name.contains(['/', '\\', '.']) {
                bail!(
                    "plan {origin}: setting {i} has an unusable name {:?}",
                    s.name
                );
            }
            if plan.setting[..i].iter().any(|o| o.name == s.name) {
                bail!("plan {origin}: setting name {:?} appears twice", s.name);
            }
        }
        if !plan.setting.iter().any(|s| s.name == plan.reference) {
            bail!(
                "plan {origin}: reference {:?} is not one of the settings",
                plan.reference
            );
        }
        Ok(plan)
    }

    /// The scene of `setting` with `seed`, validated.
    pub fn scene(&self, setting: &Setting, seed: u64) -> Result<Scene> {
        let base = Scene::resolve(&self.base)?;
        let mut doc: toml::Table = base.to_toml().parse().expect("a scene's own TOML parses");
        for (key, value) in &setting.set {
            set_dotted(&mut doc, key, value.clone())
                .with_context(|| format!("setting {:?}", setting.name))?;
        }
        doc.insert("seed".into(), toml::Value::Integer(seed as i64));
        doc.insert(
            "name".into(),
            toml::Value::String(format!("{}-s{seed}", setting.name)),
        );
        let text = toml::to_string(&doc).expect("a table serialises");
        Scene::from_toml(&text, &format!("setting {:?} of the plan", setting.name))
            .map_err(Into::into)
    }
}

fn set_dotted(doc: &mut toml::Table, key: &str, value: toml::Value) -> Result<()> {
    let mut parts: Vec<&str> = key.split('.').collect();
    let last = parts.pop().expect("split gives one part");
    let mut t = doc;
    for p in parts {
        t = t
            .entry(p.to_owned())
            .or_insert_with(|| toml::Value::Table(toml::Table::new()))
            .as_table_mut()
            .with_context(|| format!("`{key}`: `{p}` is not a table"))?;
    }
    t.insert(last.to_owned(), value);
    Ok(())
}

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

fn run_one(plan: &Plan, setting: &Setting, seed: u64, dir: &Path) -> Result<RunOutcome> {
    let scene = plan.scene(setting, seed)?;
    let run = RunDir::new(dir.join(&setting.name).join(format!("s{seed}")));
    let fit = toml::Value::Table(scene.fit.clone())
        .try_into()
        .map_err(|e| anyhow::anyhow!("setting {:?}: invalid [fit]: {e}", setting.name))?;
    let loaded = Loaded {
        scene: scene.clone(),
        fit,
    };
    let done = run.root().join("fits.json");
    if !done.exists() {
        pipeline::prepare(&loaded, &run)?;
        pipeline::probe(&run)?;
        pipeline::fit(&run)?;
    }
    let timings: pipeline::Timings = read_json(&run.root().join("timings.json"))?;
    let wall_s = ["prepare", "probe", "fit"]
        .iter()
        .filter_map(|k| timings.get(*k))
        .sum();
    let records: Vec<StateRecord> = pipeline::states(&run)?;
    let loading_steps = records.iter().map(|r| r.step).max().unwrap_or(0);
    let probed: Vec<StateRecord> = probes::probed_states(&scene, &records)
        .into_iter()
        .cloned()
        .collect();
    let probed: Vec<&StateRecord> = probed.iter().collect();
    let mut probe_steps = 0u64;
    for t in probes::tasks(&scene, &probed) {
        probe_steps += probes::read_result(&run, &t)?.steps;
    }
    Ok(RunOutcome {
        setting: setting.name.clone(),
        seed,
        n: scene.packing.n,
        wall_s,
        particle_steps: scene.packing.n as f64 * (loading_steps + probe_steps) as f64,
        fits: read_json(&done)?,
        checks: read_json(&run.checks_json())?,
        states: records,
    })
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

fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len().max(1) as f64
}

fn std(v: &[f64]) -> f64 {
    let m = mean(v);
    (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (v.len().max(2) - 1) as f64).sqrt()
}

fn mean_vec(v: &[[f64; 3]]) -> [f64; 3] {
    let mut m = [0.0; 3];
    for x in v {
        for i in 0..3 {
            m[i] += x[i] / v.len() as f64;
        }
    }
    m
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
    let rel = |x: f64, m: f64| if m.abs() > 0.0 { x / m.abs() } else { 0.0 };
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

fn summarise(plan: &Plan, runs: &[RunOutcome]) -> Vec<TradeRow> {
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
                let rel = |x: f64, m: f64| if m.abs() > 0.0 { x / m.abs() } else { 0.0 };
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

fn markdown(plan: &Plan, rows: &[TradeRow]) -> String {
    let mut s = String::new();
    s.push_str(&format!(
        "# Speed–accuracy trade\n\nBase scene `{}`, seeds {:?}; distances from the setting `{}`.\n\n",
        plan.base, plan.seeds, plan.reference
    ));
    s.push_str("| setting | changes | n | wall s | particle-steps | K1 scatter | K2/K1 scatter | M̂1 scatter | N̂1 scatter | distance | K1 dist. | K2/K1 dist. | M̂1 dist. | N̂1 dist. | elastic R² min | homog. err. | converged | error |\n");
    s.push_str("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    for r in rows {
        s.push_str(&format!(
            "| {} | {} | {} | {:.1} | {:.2e} | {:.3} | {:.3} | {:.3} | {:.4} | {} | {:.3} | {:.3} | {:.3} | {:.4} | {:.5} | {:.3} | {:.3} | {:.3} |\n",
            r.setting,
            r.changes,
            r.n,
            r.wall_s,
            r.particle_steps,
            r.k1_scatter,
            r.ratio_scatter,
            r.m1_scatter,
            r.n1_scatter,
            if r.paired { "paired" } else { "means" },
            r.k1_distance,
            r.ratio_distance,
            r.m1_distance,
            r.n1_distance,
            r.elastic_r2_min,
            r.homogeneity_error,
            r.converged_fraction,
            r.error
        ));
    }
    s.push_str("\nScatter: across seeds (relative for K1, K2/K1; rms distance of unit vectors for M̂1, N̂1), mean over states — the sampling error of one packing. Distance: *paired* for a setting that probes the reference's very packings (each seed against the reference run of the same seed: the scatter cancels and what is left is the setting's numerical error); *means* for a setting that changes the packings (disc count, time step, damping: seed means against the reference's, so sampling scatter is part of the distance). Error: root sum of squares of the four distances. Wall time: prepare + probe + fit on this machine.\n\n![Pareto plot](pareto.png)\n");
    s
}

fn pareto(rows: &[TradeRow]) -> Figure {
    let panel = |title: &str, y_label: &str, pick: &dyn Fn(&TradeRow) -> Option<f64>| {
        let mut p = Panel::new(title, "log10 wall time of a study (s)", y_label)
            .legend_at(Legend::UpperRight);
        for (i, r) in rows.iter().enumerate() {
            let Some(y) = pick(r) else { continue };
            let pt = (r.wall_s.max(1e-3).log10(), y);
            p = p
                .with(Item::Points {
                    pts: vec![pt],
                    colour: palette(i),
                    marker: Marker::Dot,
                    size: 6,
                    label: None,
                })
                .with(Item::Text {
                    at: pt,
                    text: format!(" {}", r.setting),
                    colour: palette(i),
                });
        }
        p.fit_ranges(true)
    };
    let numerical = panel(
        "numerical error of probe settings (same packings as the reference)",
        "error: distance from the reference, paired by seed",
        &|r| r.paired.then_some(r.error),
    );
    let sampling = panel(
        "sampling error (scatter across packings)",
        "relative scatter of K1 across seeds",
        &|r| Some(r.k1_scatter),
    );
    Figure::grid(
        "pareto",
        "Speed–accuracy trade",
        (1, 2),
        (800, 640),
        vec![numerical, sampling],
    )
    .with_note("Lower left is better: cheaper and more accurate.")
}

/// Run (or resume) a plan into `dir` and write `tradeoff.csv`,
/// `tradeoff.md`, `runs.json` and the Pareto plot.
pub fn tradeoff(plan: &Plan, dir: &Path) -> Result<Vec<TradeRow>> {
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    // Check every scene before running anything.
    for s in &plan.setting {
        for &seed in &plan.seeds {
            plan.scene(s, seed)?;
        }
    }
    let mut runs = Vec::new();
    for s in &plan.setting {
        for &seed in &plan.seeds {
            eprintln!("tradeoff: {} seed {seed}", s.name);
            runs.push(run_one(plan, s, seed, dir)?);
        }
    }
    let rows = summarise(plan, &runs);
    write_csv(&dir.join("tradeoff.csv"), &rows)?;
    write_atomic(&dir.join("tradeoff.md"), markdown(plan, &rows).as_bytes())?;
    probe::run::write_json(&dir.join("runs.json"), &runs)?;
    pareto(&rows).write(dir)?;
    Ok(rows)
}
