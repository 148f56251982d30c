//! The study's stages on one run folder — prepare, probe (the tables and
//! the engine self-checks once the probe runs are done), fit, rotate. Each
//! reads what the previous one wrote, so any can be rerun alone; the sets
//! of runs ([`crate::set`]) call them member by member, and
//! [`crate::set::study`] runs them in their one order.

use anyhow::{Result, bail};
use calib::FitFailure;
use calib::FitRow;
use loading::StateRecord;
use plasticity::Sym2;
use plasticity::flow::Compliance;
use probe::probes::Checks;
use probe::probes::{self, ProbeRow};
use run_folder::RunDir;
use run_folder::{File, Stage, StageTimer, Timed, record_time, write_json};
use serde::{Deserialize, Serialize};
use std::time::Instant;

use results::probe_set;
use scene::{Loaded, run_scene};

/// The probe tasks of a run, in the order `noncoax probe` runs them; an
/// error where the run stores no state to probe.
pub fn tasks(loaded: &Loaded, run: &RunDir) -> Result<Vec<probes::Task>> {
    let scene = &loaded.scene;
    let tasks = if scene.is_3d() {
        let records = loading::stored_states_of::<[f64; 6]>(run)?;
        probes::tasks(scene, &probes::probed_states(scene, &records))
    } else {
        let records = loading::stored_states(run)?;
        probes::tasks(scene, &probes::probed_states(scene, &records))
    };
    if tasks.is_empty() {
        bail!(
            "{} has no stored state to probe (the scene stores {}; loading.curve_only = {})",
            run.root().display(),
            scene.state_names().join(", "),
            scene.loading.curve_only
        );
    }
    Ok(tasks)
}

/// Once every probe run of the run is done: the static elastic tensors,
/// the probe tables and the engine self-checks (`RUN/checks.json`).
pub fn gather(run: &RunDir) -> Result<Vec<Checks>> {
    let Loaded { scene, .. } = run_scene(run)?;
    if scene.is_3d() {
        let all = probe::space::gather(&scene, run)?;
        return Ok(all.iter().map(Checks::from).collect());
    }
    let records = loading::stored_states(run)?;
    let probed = probes::probed_states(&scene, &records);
    let t1 = Instant::now();
    let tensors = probe::elastic::elastic_tensors(run, &records)?;
    if t1.elapsed().as_secs_f64() > 0.05 {
        record_time(run, Timed::StaticSolves, t1.elapsed().as_secs_f64())?;
    }
    let stat = scene.probes.elastic_twin && scene.probes.elastic == scene::ElasticMethod::Static;
    let mut all = Vec::new();
    for rec in probed {
        let compliance = if stat {
            Some(probe::elastic::compliance_of(&tensors, &rec.name)?)
        } else {
            None
        };
        let rows = probes::gather_state(&scene, run, &rec.name, compliance)?;
        let basic = probes::basic_checks(&scene, run, &rec.name, &rows)?;
        let own = tensors.iter().find(|t| t.state == rec.name);
        let static_c = own.and_then(|t| t.tensor.as_ref()).map(|t| t.compliance);
        let ramp_crossings = own
            .and_then(|t| t.wave_crossing_steps)
            .map(|c| scene.probes.ramp_steps as f64 / c);
        let mut static_vs_twins = None;
        let (elastic_r2, elastic_asymmetry) = if scene.runs_twins() {
            let set = probe_set(rec, &rows)?;
            let (ds, de): (Vec<Sym2>, Vec<Sym2>) = set
                .samples
                .iter()
                .filter(|s| s.converged)
                .map(|s| (s.dsigma, s.deps_e))
                .unzip();
            match calib::fit_linear(&ds, &de) {
                Ok(f) => {
                    static_vs_twins = static_c.and_then(|c| twin_distance(&c, &rows));
                    (f.r2, f.asymmetry)
                }
                Err(e) => {
                    eprintln!("{}: elastic linearity not measured: {e}", rec.name);
                    (None, None)
                }
            }
        } else {
            (None, None)
        };
        all.push(Checks {
            state: rec.name.clone(),
            eta: rec.eta,
            elastic_r2,
            elastic_asymmetry,
            static_vs_twins,
            homogeneity_ratio: basic.homogeneity_ratio,
            null_drift_ratio: basic.null_drift_ratio,
            n_probes: basic.n_probes,
            n_converged: basic.n_converged,
            null_steps: basic.null_steps,
            median_steps: basic.median_steps,
            ramp_crossings,
        });
    }
    write_json(&run.checks_json(), &all)?;
    Ok(all)
}

/// `‖C − C_twins‖/‖C_twins‖` for the constant compliance `C_twins` fitted
/// to the twins' own achieved stress increments and elastic strains.
fn twin_distance(c: &Compliance, rows: &[probe::probes::ProbeRow]) -> Option<f64> {
    let (ds, de): (Vec<Sym2>, Vec<Sym2>) = rows
        .iter()
        .filter(|r| r.converged_all())
        .filter_map(|r| {
            let e = r.elastic_strain()?;
            Some((
                Sym2::new(r.dsig_e_xx?, r.dsig_e_yy?, r.dsig_e_xy?),
                Sym2::from_array(e),
            ))
        })
        .unzip();
    let f = calib::fit_linear(&ds, &de).ok()?;
    Some((*c - f.compliance).norm() / f.compliance.norm())
}

/// Rotate the principal stress axes of the stored states the scene names
/// (`[rotation]`), resuming, timing it when anything ran.
pub fn rotate(run: &RunDir) -> Result<Vec<loading::rotation::Outcome>> {
    let Loaded { scene, .. } = run_scene(run)?;
    if scene.loading.curve_only {
        bail!(
            "{} stores no state to rotate: its scene asks for the loading curve only (loading.curve_only = true)",
            run.root().display()
        );
    }
    let records = loading::stored_states(run)?;
    let t0 = Instant::now();
    let out = loading::rotation::rotate(&scene, run, &records)?;
    if out.iter().any(|o| o.ran > 0) {
        record_time(run, Stage::Rotate, t0.elapsed().as_secs_f64())?;
    }
    if out.iter().all(|o| o.complete()) {
        reprobe(run, &scene, &records)?;
        let done: Vec<RotatedState> = out
            .iter()
            .map(|o| RotatedState {
                state: o.state.clone(),
                rows: o.rows.len(),
            })
            .collect();
        write_json(&run.rotation_done(), &done)?;
    }
    Ok(out)
}

/// A state of `RUN/rotation/done.json`: the rotation stage is done once it
/// exists, and it lists the states rotated to the end of their plan.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RotatedState {
    /// The stored state.
    pub state: String,
    /// The rows of its rotation table.
    pub rows: usize,
}

/// With `rotation.reprobe_deg`: probe and fit the states stored along the
/// rotation, and the stored states themselves, in their run folders
/// `RUN/rotation/at<angle>/` (resuming), timing it when anything ran. A
/// re-probed state that cannot be fitted is data (its `fit-errors.json`),
/// not an error.
pub fn reprobe(run: &RunDir, scene: &scene::Scene, records: &[StateRecord]) -> Result<()> {
    let runs = loading::rotation::reprobe_runs(scene, run, records)?;
    if runs.is_empty() {
        return Ok(());
    }
    let loaded = Loaded::new(
        loading::rotation::reprobe_scene(scene),
        &run.rotated_run(0.0).scene().display().to_string(),
    )?;
    let all: Vec<(&RunDir, Vec<probes::Task>)> = runs
        .iter()
        .map(|(_, r)| Ok((r, tasks(&loaded, r)?)))
        .collect::<Result<_>>()?;
    let jobs: Vec<probes::Job<'_>> = all
        .iter()
        .flat_map(|(run, tasks)| {
            tasks.iter().map(|task| probes::Job {
                scene: &loaded.scene,
                run,
                task,
            })
        })
        .collect();
    let t0 = Instant::now();
    let ran = probes::run_jobs(&loaded.scene, &jobs)?;
    for (angle, sub) in &runs {
        if ran == 0 && sub.fits_json().exists() {
            continue;
        }
        gather(sub)?;
        if let Err(e) = fit(sub) {
            eprintln!("rotated states at {angle}° not fitted: {e:#}");
        }
    }
    if ran > 0 {
        record_time(run, Timed::Reprobe, t0.elapsed().as_secs_f64())?;
    }
    Ok(())
}

/// Run the loading programme (resuming), timing it.
pub fn prepare(loaded: &Loaded, run: &RunDir) -> Result<loading::Prepared> {
    let start = Instant::now();
    let prepared = loading::prepare(&loaded.scene, run)?;
    if !prepared.resumed_complete {
        record_time(run, Stage::Prepare, start.elapsed().as_secs_f64())?;
    }
    Ok(prepared)
}

/// Fit every probed state and compare the baselines: `RUN/fits.json`,
/// `RUN/baselines.json`, and `RUN/fit-errors.json` for the states whose
/// probes do not support a fit (an error is data here: the other states
/// are still fitted; only a run where no state can be fitted is an error).
pub fn fit(run: &RunDir) -> Result<(Vec<FitRow>, Vec<baselines::BaselineRow>)> {
    let Loaded { scene, fit } = run_scene(run)?;
    if !scene.has_probes() {
        bail!(
            "{} has no probes to fit: its scene asks for the loading curve only (loading.curve_only = true)",
            run.root().display()
        );
    }
    if !scene.probes.elastic_twin {
        bail!(
            "{} was probed without elastic twins (probes.elastic_twin = false): plastic strains, and so the fit, need them; the probe tables hold the total response",
            run.root().display()
        );
    }
    let _time = StageTimer::new(run, Stage::Fit);
    if scene.is_3d() {
        fit_space(run, &scene, &fit)?;
        return Ok((Vec::new(), Vec::new()));
    }
    let records = loading::stored_states(run)?;
    // A folder made from another code's probe table fits every state it
    // records; ours, the states the scene probes.
    let fitted: Vec<&StateRecord> = if run.imported_probes().exists() {
        records.iter().collect()
    } else {
        probes::probed_states(&scene, &records)
    };
    let mut fits = Vec::new();
    let mut table = Vec::new();
    let mut failures = Vec::new();
    for rec in fitted {
        let rows: Vec<ProbeRow> = run.read_csv(File::ProbeTable, &[&rec.name])?;
        let set = probe_set(rec, &rows)?;
        if probes::is_isotropic(&set.sigma, scene.compaction.stress_tol) {
            let error = format!(
                "isotropic state (η = {:.1e}, within the stress tolerance): ŝ is undefined, so the flow rule has no frame; its probes are tabulated in the reference frame ŝ = [1, −1, 0]/√2",
                rec.eta
            );
            eprintln!("state {} not fitted: {error}", rec.name);
            failures.push(FitFailure {
                state: rec.name.clone(),
                eta: rec.eta,
                error,
            });
            continue;
        }
        let outcome = calib::fit_state(&set, &fit)
            .map_err(anyhow::Error::from)
            .and_then(|f| FitRow::new(&f, rec.kbar).map_err(anyhow::Error::from))
            .and_then(|row| {
                let b = baselines::compare(&set, rec.kbar, &fit)?;
                Ok((row, b))
            });
        match outcome {
            Ok((row, b)) => {
                fits.push(row);
                table.extend(b);
            }
            Err(e) => {
                eprintln!("state {} not fitted: {e:#}", rec.name);
                failures.push(FitFailure {
                    state: rec.name.clone(),
                    eta: rec.eta,
                    error: format!("{e:#}"),
                });
            }
        }
    }
    write_fit_files(run, &fits, &table, &failures)?;
    Ok((fits, table))
}

/// The fit of a 3D run: every probed state's rule ([`calib::space`]) in
/// `RUN/fits.json`, the models side by side in `RUN/baselines.json`, the
/// states that could not be fitted in `RUN/fit-errors.json`.
fn fit_space(
    run: &RunDir,
    scene: &scene::Scene,
    opts: &calib::FitOptions,
) -> Result<Vec<calib::space::SpaceFitRow>> {
    let records = loading::stored_states_of::<[f64; 6]>(run)?;
    let unit = |rec: &StateRecord<[f64; 6]>| rec.kbar / (2.0 * scene.mean_radius());
    let mut fits = Vec::new();
    let mut table = Vec::new();
    let mut failures = Vec::new();
    for rec in probes::probed_states(scene, &records) {
        let samples = results::space_samples(run, &rec.name, opts.use_unconverged)?;
        let isotropic = rec.eta <= scene.compaction.stress_tol;
        let outcome = if isotropic {
            Err(anyhow::anyhow!(
                "isotropic state (η = {:.1e}, within the stress tolerance): its principal frame is that of the loading to come, not of its stress, so the rule has no frame",
                rec.eta
            ))
        } else {
            calib::space::fit_space_state(&rec.name, rec.eta, &samples, unit(rec), opts)
                .map_err(anyhow::Error::from)
        };
        match outcome {
            Ok(row) => {
                fits.push(row);
                table.extend(baselines::space::compare_space(
                    &rec.name,
                    rec.eta,
                    &samples,
                    opts.cv_folds,
                    opts.max_iterations,
                ));
            }
            Err(e) => {
                eprintln!("state {} not fitted: {e:#}", rec.name);
                failures.push(FitFailure {
                    state: rec.name.clone(),
                    eta: rec.eta,
                    error: format!("{e:#}"),
                });
            }
        }
    }
    write_fit_files(run, &fits, &table, &failures)?;
    Ok(fits)
}

/// The files of the fit stage, in either dimension: `RUN/fits.json`,
/// `RUN/baselines.json` and `RUN/fit-errors.json`; an error where no state
/// could be fitted, saying why for each.
fn write_fit_files<F: Serialize, B: Serialize>(
    run: &RunDir,
    fits: &[F],
    table: &[B],
    failures: &[FitFailure],
) -> Result<()> {
    write_json(&run.fits_json(), &fits)?;
    write_json(&run.baselines_json(), &table)?;
    write_json(&run.fit_errors_json(), &failures)?;
    if fits.is_empty() {
        let why: Vec<String> = failures
            .iter()
            .map(|f| format!("{}: {}", f.state, f.error))
            .collect();
        if why.is_empty() {
            bail!("{} has no probed state to fit", run.root().display());
        }
        bail!("no state could be fitted: {}", why.join("; "));
    }
    Ok(())
}
