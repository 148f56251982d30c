//! What the report reads from a run folder, and the quantities it derives
//! from it without rerunning anything: the probes of each state in the
//! frame `(d̂, ŝ, q̂)`, the fitted rule rebuilt from `fits.json`, the constant
//! compliance and the double-shearing constant.

use anyhow::{Context, Result, anyhow, bail};
use baselines::{BaselineRow, DoubleShearing, Model};
use calib::{FitOptions, FitRow, LinearFit, ProbeSample, ProbeSet};
use loading::{LoadingRow, StateRecord};
use plasticity::{Components, NonCoaxialRule, StressBasis, Sym2};
use probe::probes::ProbeRow;
use run_folder::RunDir;
use run_folder::read_json;
use scene::Scene;
use std::path::PathBuf;

use crate::reference::Published;

use calib::FitFailure;
use probe::probes::Checks;
use run_folder::{File, Timings};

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
        self.baseline(model)?.rule(self.record.kbar)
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
    pub fit_failures: Vec<FitFailure>,
    /// The published values of the source study (embedded).
    pub published: Published,
}

impl RunData {
    /// Read the run folder.
    pub fn load(run: &RunDir) -> Result<RunData> {
        let loaded = scene::run_scene(run)?;
        let states: Vec<StateRecord> = run.read_json(File::States, &[])?;
        let loading: Vec<LoadingRow> = run.read_csv(File::LoadingCsv, &[])?;
        // A scene that asks for just the loading curve has no probe stages;
        // one probed without elastic twins has no fits.
        let scene = &loaded.scene;
        let checks: Vec<Checks> = if scene.has_probes() {
            run.read_json(File::Checks, &[])?
        } else {
            Vec::new()
        };
        let (fits, baselines): (Vec<FitRow>, Vec<BaselineRow>) = if scene.has_fits() {
            (
                run.read_json(File::Fits, &[])?,
                run.read_json(File::Baselines, &[])?,
            )
        } else {
            (Vec::new(), Vec::new())
        };
        let timings_path = run.timings_json();
        let timings = if timings_path.exists() {
            Some(read_json(&timings_path)?)
        } else {
            None
        };
        let failures_path = run.fit_errors_json();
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
            let rows: Vec<ProbeRow> = run.read_csv(File::ProbeTable, &[&record.name])?;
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
                run.fits_json().display(),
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
        Ok(self.run.require(File::StateCheckpoint, &[name])?)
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
    let set = crate::probe_set(&record, &rows)?;
    let sel = set
        .selection(opts.use_unconverged)
        .with_context(|| format!("probes of state {}", record.name))?;
    let kbar = record.kbar;
    let rule = fit.rule(kbar).ok();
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

/// The probes of a 3D state as its fit takes them, from its table
/// `RUN/probes/<state>.csv`: those with a plastic strain (an elastic twin),
/// converged unless `use_unconverged`.
pub fn space_samples(
    run: &RunDir,
    state: &str,
    use_unconverged: bool,
) -> Result<Vec<calib::space::SpaceSample>> {
    Ok(probe::space::read_table(run, state)?
        .into_iter()
        .filter(|r| r.converged || use_unconverged)
        .filter_map(|r| {
            Some(calib::space::SpaceSample {
                dsigma: r.dsigma,
                deps_p: r.deps_p?,
            })
        })
        .collect())
}

/// The probe table of a state as a calibration set; an error where a probe
/// has no elastic twin (plastic strains unknown).
pub fn probe_set(record: &StateRecord, rows: &[ProbeRow]) -> Result<ProbeSet> {
    let samples = rows
        .iter()
        .map(|r| {
            let [xx, yy, xy] = r.elastic_strain().ok_or_else(|| no_twins(&record.name))?;
            Ok(ProbeSample::new(
                Sym2::new(r.dsig_xx, r.dsig_yy, r.dsig_xy),
                Sym2::new(r.deps_xx, r.deps_yy, r.deps_xy),
                Sym2::new(xx, yy, xy),
                r.converged_all(),
            ))
        })
        .collect::<Result<_>>()?;
    Ok(ProbeSet::new(
        record.name.clone(),
        Sym2::from_array(record.sigma),
        samples,
    ))
}
fn no_twins(state: &str) -> anyhow::Error {
    anyhow::anyhow!(
        "the probes of {state} have no elastic twins (probes.elastic_twin = false): their plastic strains, and so the fit, are unknown; the probe table holds the total response"
    )
}
