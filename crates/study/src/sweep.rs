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

use crate::set::{self, RunSet};
use anyhow::{Context, Result};
use loading::StateRecord;
use probe::probes;
use results::sweep::{RunOutcome, TradeRow, state_rows, summarise};
use run_folder::{RunDir, Stage, Timed, seconds_of};
use run_folder::{read_json, write_csv};
use scene::sweep::{Plan, Setting};
use scene::{Loaded, run_scene};
use std::path::Path;

fn run_folder(dir: &Path, setting: &Setting, seed: u64) -> RunDir {
    RunDir::new(dir.join(&setting.name).join(format!("s{seed}")))
}

/// Run one setting and seed. `shared` is the run of an earlier setting with
/// the same seed whose states this one's would equal (it changes only the
/// probes, fits or report): its states are probed instead of preparing them
/// again, and its `prepare` time counts in this setting's wall time.
fn run_one(
    plan: &Plan,
    setting: &Setting,
    seed: u64,
    dir: &Path,
    shared: Option<&RunDir>,
) -> Result<RunOutcome> {
    let scene = plan.scene(setting, seed)?;
    let run = run_folder(dir, setting, seed);
    let loaded = Loaded::new(scene.clone(), &format!("setting {:?}", setting.name))?;
    let set = RunSet::single(&loaded, &run)?;
    // A run with its last stage's file is complete: not studied again.
    if !set::complete(&set, false) {
        if let Some(source) = shared {
            loading::share_prepared(&scene, source, &run)?;
        }
        set::study(&set, &set::StudyOptions::default())?;
    }
    let mut timings: run_folder::Timings = read_json(&run.timings_json())?;
    let prepare = Timed::Stage(Stage::Prepare);
    if let (None, Some(source)) = (seconds_of(&timings, prepare), shared) {
        let theirs: run_folder::Timings = read_json(&source.timings_json())?;
        if let Some(t) = seconds_of(&theirs, prepare) {
            timings.insert(prepare.key().into(), t);
        }
    }
    let wall_s = [
        prepare,
        Timed::StaticSolves,
        Stage::Probe.into(),
        Stage::Fit.into(),
    ]
    .into_iter()
    .filter_map(|k| seconds_of(&timings, k))
    .sum();
    let records: Vec<StateRecord> = loading::stored_states(&run)?;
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
        fits: if scene.has_fits() {
            read_json(&run.fits_json())?
        } else {
            Vec::new()
        },
        checks: if scene.has_probes() {
            read_json(&run.checks_json())?
        } else {
            Vec::new()
        },
        states: records,
    })
}

/// Run (or resume) a plan into `dir` and write `tradeoff.csv`,
/// `states.csv` and `runs.json`, and `tradeoff.md`, the
/// Pareto plot and, where the settings have `x` values, the convergence
/// figure.
pub fn tradeoff(plan: &Plan, dir: &Path) -> Result<Vec<TradeRow>> {
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    // Check every scene before running anything.
    for s in &plan.setting {
        for &seed in plan.seeds_of(s) {
            plan.scene(s, seed)?;
        }
    }
    let mut runs = Vec::new();
    for (i, s) in plan.setting.iter().enumerate() {
        for &seed in plan.seeds_of(s) {
            eprintln!("tradeoff: {} seed {seed}", s.name);
            let part = loading::prepare_part(&plan.scene(s, seed)?);
            let mut shared = plan
                .prepared
                .get(&seed.to_string())
                .map(|p| RunDir::new(p.clone()))
                .filter(|r| {
                    let same = run_scene(r)
                        .is_ok_and(|l| loading::prepare_part(&l.scene) == part);
                    if !same {
                        eprintln!(
                            "tradeoff: {}: {} holds other states (another packing or loading); it prepares its own",
                            s.name,
                            r.root().display()
                        );
                    }
                    same
                });
            let earlier = plan.setting[..i]
                .iter()
                .filter(|o| plan.seeds_of(o).contains(&seed));
            for o in earlier.filter(|_| shared.is_none()) {
                if loading::prepare_part(&plan.scene(o, seed)?) == part {
                    shared = Some(run_folder(dir, o, seed));
                    break;
                }
            }
            runs.push(run_one(plan, s, seed, dir, shared.as_ref())?);
        }
    }
    let rows = summarise(plan, &runs);
    let states = state_rows(plan, &runs);
    write_csv(&dir.join("tradeoff.csv"), &rows)?;
    write_csv(&dir.join("states.csv"), &states)?;
    run_folder::write_json(&dir.join("runs.json"), &runs)?;
    report::sweep::write(plan, &rows, &states, dir)?;
    Ok(rows)
}
