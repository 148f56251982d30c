//! The run folder read back as a study: its scene with the fit options
//! checked ([`Loaded`]) and its probe tables as calibration sets. The report
//! needs both to read a run alone; the stages of the command line use the
//! same functions.

use anyhow::{Context, Result, bail};
use calib::{FitOptions, ProbeSample, ProbeSet};
use plasticity::Sym2;
use probe::probes::{self, ProbeRow};
use probe::{RunDir, Scene, StateRecord};

/// A scene with its fit options checked.
pub struct Loaded {
    /// The scene.
    pub scene: Scene,
    /// Its calibration options.
    pub fit: FitOptions,
}

/// Resolve a scene (embedded name or file) and check its `[fit]` table.
pub fn load_scene(name_or_path: &str) -> Result<Loaded> {
    let scene = Scene::resolve(name_or_path)?;
    let fit = fit_options(&scene, name_or_path)?;
    Ok(Loaded { scene, fit })
}

/// A scene from TOML text (`origin` names it in errors), its `[fit]` table
/// checked.
pub fn load_scene_text(text: &str, origin: &str) -> Result<Loaded> {
    let scene = Scene::from_toml(text, origin)?;
    let fit = fit_options(&scene, origin)?;
    Ok(Loaded { scene, fit })
}

fn fit_options(scene: &Scene, origin: &str) -> Result<FitOptions> {
    let opts: FitOptions = toml::Value::Table(scene.fit.clone())
        .try_into()
        .map_err(|e| anyhow::anyhow!("scene {origin}: invalid [fit] table: {e}"))?;
    opts.validate()
        .map_err(|e| anyhow::anyhow!("scene {origin}: invalid [fit]: {e}"))?;
    Ok(opts)
}

/// The scene a run folder was made with.
pub fn run_scene(run: &RunDir) -> Result<Loaded> {
    let path = run.scene();
    if !path.exists() {
        bail!(
            "{} is not a run folder (no scene.toml): run `noncoax prepare` or `noncoax study` first",
            run.root().display()
        );
    }
    let text =
        std::fs::read_to_string(&path).with_context(|| format!("reading {}", path.display()))?;
    load_scene_text(&text, &path.display().to_string())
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
        probes::sym(&record.sigma),
        samples,
    ))
}

fn no_twins(state: &str) -> anyhow::Error {
    anyhow::anyhow!(
        "the probes of {state} have no elastic twins (probes.elastic_twin = false): their plastic strains, and so the fit, are unknown; the probe table holds the total response"
    )
}
