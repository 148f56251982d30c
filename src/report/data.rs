//! What the report reads from a run folder, and the quantities it derives
//! from it without rerunning anything: the probes of each state in the
//! frame `(d̂, ŝ, q̂)`, the fitted rule rebuilt from `fits.json`, the constant
//! compliance and the double-shearing constant.

use anyhow::{Context, Result, anyhow, bail};
use baselines::{BaselineRow, DoubleShearing, Model};
use calib::{FitOptions, FitRow, LinearFit, ProbeSet};
use plasticity::{Components, NonCoaxialRule, StressBasis, Sym2};
use probe::probes::ProbeRow;
use probe::run::{read_csv, read_json};
use probe::{LoadingRow, RunDir, Scene, StateRecord};
use serde::de::DeserializeOwned;
use std::path::{Path, PathBuf};

use super::reference::Published;
use crate::pipeline::{self, Checks, Timings};

/// The stage that writes a file of the run folder, as the command to run.
fn maker(file: &str) -> &'static str {
    match file {
        "probes" | "checks.json" => "noncoax probe",
        "fits.json" | "baselines.json" => "noncoax fit",
        _ => "noncoax prepare",
    }
}

/// An error naming a missing file of the run folder and the stage that
/// makes it.
pub fn missing(run: &RunDir, path: &Path, stage_key: &str) -> anyhow::Error {
    anyhow!(
        "{} missing: run `{} {}`",
        path.display(),
        maker(stage_key),
        run.root().display()
    )
}

/// Read a JSON file of the run folder, naming the stage that makes it when
/// it is missing.
pub fn read_run_json<T: DeserializeOwned>(run: &RunDir, file: &str) -> Result<T> {
    let path = run.root().join(file);
    if !path.exists() {
        return Err(missing(run, &path, file));
    }
    Ok(read_json(&path)?)
}

/// One probed state with everything its figures and tables need.
#[derive(Debug, Clone)]
pub struct StateData {
    /// Its record in `states.json`.
    pub record: StateRecord,
    /// Its probe table.
    pub rows: Vec<ProbeRow>,
    /// The table as a calibration set.
    pub set: ProbeSet,
    /// The frame of its stress.
    pub basis: StressBasis,
    /// Its row of `fits.json`.
    pub fit: FitRow,
    /// The fitted rule rebuilt from that row (`K2` clamped at 0 as the fit
    /// does), `None` where the row does not make a valid rule.
    pub rule: Option<NonCoaxialRule>,
    /// The probes the fit used (indices into `rows`).
    pub used: Vec<usize>,
    /// The constant plastic compliance fitted to the used probes.
    pub linear: Option<LinearFit>,
    /// Double shearing with the `A` of `baselines.json`.
    pub double_shearing: Option<DoubleShearing>,
    /// Its rows of `baselines.json`.
    pub baselines: Vec<BaselineRow>,
    /// Its engine self-checks.
    pub checks: Option<Checks>,
    /// The nominal probe size `Δσ = size·p`.
    pub dsigma: f64,
}

/// A probe in the frame of its state, normalised: stresses by `Δσ`,
/// strains by `Δσ/k̄`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Probe {
    /// Ring of the direction.
    pub ring: usize,
    /// Elevation `φ` (degrees).
    pub elevation: f64,
    /// `dσ/Δσ`.
    pub dsigma: Components,
    /// `dε·k̄/Δσ`.
    pub deps: Components,
    /// `dε_e·k̄/Δσ`.
    pub deps_e: Components,
    /// `dε_p·k̄/Δσ`.
    pub deps_p: Components,
    /// Both runs converged.
    pub converged: bool,
    /// The fit used it.
    pub used: bool,
    /// Its tensors, unscaled: `dσ`, `dε_p`.
    pub tensors: (Sym2, Sym2),
    /// The pure out-of-plane probe, `φ = ±90°` (the pole of the direction
    /// set): a stress increment along `q̂` alone.
    pub pole: bool,
}

impl StateData {
    /// The scale of strains: `Δσ/k̄`.
    pub fn strain_scale(&self) -> f64 {
        self.dsigma / self.record.kbar
    }

    /// The probes, normalised, in table order.
    pub fn probes(&self) -> Vec<Probe> {
        let e = 1.0 / self.strain_scale();
        let s = 1.0 / self.dsigma;
        self.rows
            .iter()
            .zip(&self.set.samples)
            .enumerate()
            .map(|(i, (r, smp))| Probe {
                ring: r.ring,
                elevation: r.elevation_deg,
                dsigma: self.basis.components(&smp.dsigma) * s,
                deps: self.basis.components(&smp.deps) * e,
                deps_e: self.basis.components(&smp.deps_e) * e,
                deps_p: self.basis.components(&smp.deps_p()) * e,
                converged: smp.converged,
                used: self.used.contains(&i),
                tensors: (smp.dsigma, smp.deps_p()),
                pole: (r.elevation_deg.abs() - 90.0).abs() < 1e-9,
            })
            .collect()
    }

    /// The state's name.
    pub fn name(&self) -> &str {
        &self.record.name
    }

    /// The row of `baselines.json` of `model` at this state.
    pub fn baseline(&self, model: Model) -> Option<&BaselineRow> {
        self.baselines.iter().find(|b| b.model == model)
    }

    /// The flow rule of a rule model, rebuilt from its row of
    /// `baselines.json` (`K2 = 0` for the coaxial rule); `None` for double
    /// shearing, which is not a flow rule, or a row that makes no valid
    /// rule.
    pub fn model_rule(&self, model: Model) -> Option<NonCoaxialRule> {
        let b = self.baseline(model)?;
        let kbar = self.record.kbar;
        let (m1, n1) = (b.m1?, b.n1?);
        NonCoaxialRule::new(
            b.k1_kbar? / kbar,
            b.k2_kbar.unwrap_or(0.0).max(0.0) / kbar,
            Components::new(n1[0], n1[1], 0.0),
            Components::new(m1[0], m1[1], m1[2]),
        )
        .ok()
    }
}

/// Everything the report reads.
#[derive(Debug, Clone)]
pub struct RunData {
    /// The run folder.
    pub run: RunDir,
    /// Its scene.
    pub scene: Scene,
    /// Its fit options.
    pub fit_options: FitOptions,
    /// `states.json`.
    pub states: Vec<StateRecord>,
    /// `loading.csv`.
    pub loading: Vec<LoadingRow>,
    /// The probed (fitted) states, in the order of `fits.json`.
    pub probed: Vec<StateData>,
    /// `baselines.json`.
    pub baselines: Vec<BaselineRow>,
    /// `checks.json`.
    pub checks: Vec<Checks>,
    /// `timings.json`, if present.
    pub timings: Option<Timings>,
    /// `fit-errors.json`: probed states that could not be fitted.
    pub fit_failures: Vec<pipeline::FitFailure>,
    /// The published values of the source study (embedded).
    pub published: Published,
}

impl RunData {
    /// Read the run folder.
    pub fn load(run: &RunDir) -> Result<RunData> {
        let loaded = pipeline::run_scene(run)?;
        let states: Vec<StateRecord> = read_run_json(run, "states.json")?;
        let loading_path = run.loading_csv();
        if !loading_path.exists() {
            return Err(missing(run, &loading_path, "loading.csv"));
        }
        let loading: Vec<LoadingRow> = read_csv(&loading_path)?;
        // A scene that asks for just the loading curve has no probe stages;
        // one probed without elastic twins has no fits.
        let scene = &loaded.scene;
        let checks: Vec<Checks> = if scene.has_probes() {
            read_run_json(run, "checks.json")?
        } else {
            Vec::new()
        };
        let (fits, baselines): (Vec<FitRow>, Vec<BaselineRow>) = if scene.has_fits() {
            (
                read_run_json(run, "fits.json")?,
                read_run_json(run, "baselines.json")?,
            )
        } else {
            (Vec::new(), Vec::new())
        };
        let timings_path = run.root().join("timings.json");
        let timings = if timings_path.exists() {
            Some(read_json(&timings_path)?)
        } else {
            None
        };
        let failures_path = run.root().join("fit-errors.json");
        let fit_failures = if failures_path.exists() {
            read_json(&failures_path)?
        } else {
            Vec::new()
        };
        let mut probed = Vec::new();
        for fit in fits {
            let record = states
                .iter()
                .find(|s| s.name == fit.state)
                .cloned()
                .ok_or_else(|| {
                    anyhow!(
                        "fits.json has state {} that {} does not record",
                        fit.state,
                        run.states_json().display()
                    )
                })?;
            let path = run.probe_csv(&record.name);
            if !path.exists() {
                return Err(missing(run, &path, "probes"));
            }
            let rows: Vec<ProbeRow> = read_csv(&path)?;
            probed.push(state_data(
                &loaded.scene,
                &loaded.fit,
                record,
                rows,
                fit,
                &baselines,
                &checks,
            )?);
        }
        if probed.is_empty() && loaded.scene.has_fits() {
            bail!(
                "{} holds no fitted state: run `noncoax fit {}`",
                run.root().join("fits.json").display(),
                run.root().display()
            );
        }
        Ok(RunData {
            run: run.clone(),
            scene: loaded.scene,
            fit_options: loaded.fit,
            states,
            loading,
            probed,
            baselines,
            checks,
            timings,
            fit_failures,
            published: Published::embedded()?,
        })
    }

    /// The checkpoint of a state, or an error naming it and the stage that
    /// makes it.
    pub fn checkpoint(&self, name: &str) -> Result<PathBuf> {
        let path = self.run.state(name);
        if path.exists() {
            Ok(path)
        } else {
            Err(missing(&self.run, &path, "states"))
        }
    }
}

fn state_data(
    scene: &Scene,
    opts: &FitOptions,
    record: StateRecord,
    rows: Vec<ProbeRow>,
    fit: FitRow,
    baselines: &[BaselineRow],
    checks: &[Checks],
) -> Result<StateData> {
    let set = pipeline::probe_set(&record, &rows)?;
    let sel = set
        .selection(opts.use_unconverged)
        .with_context(|| format!("probes of state {}", record.name))?;
    let kbar = record.kbar;
    let rule = NonCoaxialRule::new(
        fit.k1_kbar / kbar,
        fit.k2_kbar.max(0.0) / kbar,
        Components::new(fit.n1[0], fit.n1[1], 0.0),
        Components::new(fit.m1[0], fit.m1[1], fit.m1[2]),
    )
    .ok();
    let samples: Vec<_> = sel.indices.iter().map(|&i| set.samples[i]).collect();
    let ds: Vec<Sym2> = samples.iter().map(|s| s.dsigma).collect();
    let dp: Vec<Sym2> = samples.iter().map(|s| s.deps_p()).collect();
    let linear = calib::fit_linear(&ds, &dp).ok();
    let own: Vec<BaselineRow> = baselines
        .iter()
        .filter(|b| b.state == record.name)
        .cloned()
        .collect();
    let double_shearing = own
        .iter()
        .find(|b| b.model == Model::DoubleShearing)
        .and_then(|b| b.a)
        .and_then(|a| DoubleShearing::new(a).ok());
    Ok(StateData {
        basis: sel.basis,
        used: sel.indices.clone(),
        checks: checks.iter().find(|c| c.state == record.name).cloned(),
        dsigma: scene.probes.size * record.p,
        record,
        rows,
        set,
        fit,
        rule,
        linear,
        double_shearing,
        baselines: own,
    })
}
