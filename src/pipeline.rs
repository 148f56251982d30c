//! The study's stages on a run folder — prepare, probe, fit, rotate — and
//! [`study`], their one order (→ report). Each stage reads what the previous
//! one wrote, so any can be rerun alone.

use anyhow::{Context, Result, bail};
use calib::FitFailure;
use calib::{FitOptions, FitRow};
use plasticity::Sym2;
use plasticity::flow::Compliance;
use probe::probes::Checks;
use probe::probes::{self, ProbeRow};
use probe::run::{File, StageTimer, read_json, record_time, write_json};
use probe::{RunDir, Scene, StateRecord};
use std::time::Instant;

pub use report::run::{Loaded, load_scene, load_scene_text, probe_set, run_scene};

pub use probe::run::Timings;

/// A loaded scene as one table: every key with its value, the `[fit]`
/// options with their defaults filled in.
pub fn scene_table(loaded: &Loaded) -> Result<toml::Table> {
    let mut table = loaded.scene.to_table();
    let fit = toml::Table::try_from(&loaded.fit).context("writing the [fit] options")?;
    table.insert("fit".into(), toml::Value::Table(fit));
    Ok(table)
}

/// A scene (embedded name or file) as TOML with every key, each after a
/// comment with its meaning, unit and accepted values (`noncoax scene
/// --print`). An embedded scene's own opening comment comes first.
pub fn scene_listing(name_or_path: &str) -> Result<String> {
    let loaded = load_scene(name_or_path)?;
    let mut header: Vec<String> = Scene::embedded_text(name_or_path)
        .map(|text| {
            text.lines()
                .take_while(|l| l.starts_with('#'))
                .map(|l| l.trim_start_matches('#').trim().to_owned())
                .collect()
        })
        .unwrap_or_default();
    if !header.is_empty() {
        header.push(String::new());
    }
    header.push(format!(
        "The scene `{}` with every key: its value here, the default where the scene sets none.",
        loaded.scene.name
    ));
    header.push("Each key's meaning, unit and accepted values: docs/scene.md.".into());
    Ok(probe::keys::documented(&scene_table(&loaded)?, &header))
}

/// The embedded scenes, one line each: name, discs, directions, stored
/// states, probe runs, and the scene's own first comment (`noncoax scene
/// --list`).
pub fn scene_list() -> Result<String> {
    let mut out = String::new();
    for (name, text) in probe::scene::EMBEDDED {
        let scene = Scene::resolve(name)?;
        let states = if scene.has_probes() {
            if scene.probes.states.is_empty() {
                scene.loading.stored_ratios.len()
            } else {
                scene.probes.states.len()
            }
        } else {
            0
        };
        let about = text
            .lines()
            .next()
            .and_then(|l| l.strip_prefix('#'))
            .map(str::trim)
            .unwrap_or("");
        out.push_str(&format!(
            "{name:<8} {} discs, {} directions, {} states, {} probe runs  {about}\n",
            scene.packing.n,
            probe::directions::selected(&scene.probes).len(),
            states,
            states * probes::runs_per_state(&scene.probes),
        ));
    }
    Ok(out)
}

/// The page `docs/scene.md`, from the table of keys and the embedded
/// scenes (`noncoax scene --markdown`).
pub fn scene_reference() -> Result<String> {
    let default_scene = Loaded {
        scene: Scene::from_toml("name = \"default-values\"\n", "(defaults)")?,
        fit: FitOptions::default(),
    };
    let mut defaults = scene_table(&default_scene)?;
    defaults.remove("name");
    let scenes = probe::scene::EMBEDDED
        .iter()
        .map(|(name, _)| Ok((*name, scene_table(&load_scene(name)?)?)))
        .collect::<Result<Vec<_>>>()?;
    Ok(probe::keys::reference(&defaults, &scenes))
}

/// The states recorded in `RUN/states.json`.
pub fn states(run: &RunDir) -> Result<Vec<StateRecord>> {
    Ok(read_json(&run.states_json())?)
}

/// Run (or resume) every probe of the run, gather the tables and write the
/// engine self-checks.
pub fn probe(run: &RunDir) -> Result<Vec<Checks>> {
    let Loaded { scene, .. } = run_scene(run)?;
    let records = states(run)?;
    let probed = probes::probed_states(&scene, &records);
    if probed.is_empty() {
        bail!(
            "{} has no stored state to probe (the scene stores {}; loading.curve_only = {})",
            run.root().display(),
            scene.state_names().join(", "),
            scene.loading.curve_only
        );
    }
    let tasks = probes::tasks(&scene, &probed);
    let t0 = Instant::now();
    let ran = probes::run_tasks(&scene, run, &tasks)?;
    if ran > 0 {
        record_time(run, "probe", t0.elapsed().as_secs_f64())?;
        eprintln!(
            "ran {ran} probe runs in {:.1} s ({} already done)",
            t0.elapsed().as_secs_f64(),
            tasks.len() - ran
        );
    }
    let t1 = Instant::now();
    let tensors = probe::statics::elastic_tensors(run, &records)?;
    if t1.elapsed().as_secs_f64() > 0.05 {
        record_time(run, "elastic", t1.elapsed().as_secs_f64())?;
    }
    let stat =
        scene.probes.elastic_twin && scene.probes.elastic == probe::scene::ElasticMethod::Static;
    let mut all = Vec::new();
    for rec in probed {
        let compliance = if stat {
            Some(probe::statics::compliance_of(&tensors, &rec.name)?)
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
                Sym2::new(e[0], e[1], e[2]),
            ))
        })
        .unzip();
    let f = calib::fit_linear(&ds, &de).ok()?;
    Some((*c - f.compliance).norm() / f.compliance.norm())
}

/// Rotate the principal stress axes of the stored states the scene names
/// (`[rotation]`), resuming, timing it when anything ran.
pub fn rotate(run: &RunDir) -> Result<Vec<probe::rotation::Outcome>> {
    let Loaded { scene, .. } = run_scene(run)?;
    if scene.loading.curve_only {
        bail!(
            "{} stores no state to rotate: its scene asks for the loading curve only (loading.curve_only = true)",
            run.root().display()
        );
    }
    let records = states(run)?;
    let t0 = Instant::now();
    let out = probe::rotation::rotate(&scene, run, &records)?;
    if out.iter().any(|o| o.ran > 0) {
        record_time(run, "rotate", t0.elapsed().as_secs_f64())?;
    }
    Ok(out)
}

/// Run the loading programme (resuming), timing it.
pub fn prepare(loaded: &Loaded, run: &RunDir) -> Result<probe::Prepared> {
    let start = Instant::now();
    let prepared = probe::prepare(&loaded.scene, run)?;
    if !prepared.resumed_complete {
        record_time(run, "prepare", start.elapsed().as_secs_f64())?;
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
    let _time = StageTimer::new(run, "fit");
    let records = states(run)?;
    let mut fits = Vec::new();
    let mut table = Vec::new();
    let mut failures = Vec::new();
    for rec in probes::probed_states(&scene, &records) {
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
    Ok((fits, table))
}

/// A stage of [`study`] as it finishes, for callers that show progress.
#[derive(Debug)]
pub enum Done<'a> {
    /// The loading programme: the stored states.
    Prepared(&'a probe::Prepared),
    /// The probes: each state's self-checks.
    Probed(&'a [Checks]),
    /// The fit: each state's parameters.
    Fitted(&'a [FitRow]),
    /// The rotation of the principal stress axes.
    Rotated(&'a [probe::rotation::Outcome]),
    /// The report.
    Reported(&'a report::Report),
    /// A stage the scene does not ask for, and why.
    Skipped(&'static str),
}

/// How [`study`] runs.
#[derive(Clone, Copy)]
pub struct StudyOptions<'a> {
    /// Build the report at the end.
    pub report: bool,
    /// Called as each stage finishes.
    pub on_stage: Option<&'a dyn Fn(&Done<'_>)>,
}

impl Default for StudyOptions<'_> {
    fn default() -> Self {
        StudyOptions {
            report: true,
            on_stage: None,
        }
    }
}

/// What [`study`] ran and gave.
#[derive(Debug)]
pub struct StudyOutcome {
    /// The loading programme's states.
    pub prepared: probe::Prepared,
    /// Self-checks per probed state (empty for a curve-only scene).
    pub checks: Vec<Checks>,
    /// Fits per state (empty without probes or elastic twins).
    pub fits: Vec<FitRow>,
    /// Baseline scores (empty where there are no fits).
    pub baselines: Vec<baselines::BaselineRow>,
    /// Rotations (empty unless `rotation.enabled`).
    pub rotations: Vec<probe::rotation::Outcome>,
    /// The report, where asked for.
    pub report: Option<report::Report>,
    /// Wall time of each stage run, in order (s).
    pub times: Vec<(&'static str, f64)>,
}

/// The study of `loaded` in `run`, in its one order: prepare → probe (if the
/// scene has probes) → fit (if they have elastic twins) → rotate (if
/// `rotation.enabled`) → report (if `options.report`). Every stage resumes,
/// so calling it again on a finished run recomputes nothing but the fit and
/// the report.
pub fn study(loaded: &Loaded, run: &RunDir, options: &StudyOptions<'_>) -> Result<StudyOutcome> {
    let scene = &loaded.scene;
    let tell = |d: Done<'_>| {
        if let Some(f) = options.on_stage {
            f(&d);
        }
    };
    let mut times = Vec::new();
    let t = Instant::now();
    let prepared = prepare(loaded, run).context("prepare")?;
    times.push(("prepare", t.elapsed().as_secs_f64()));
    tell(Done::Prepared(&prepared));
    let mut checks = Vec::new();
    if scene.has_probes() {
        let t = Instant::now();
        checks = probe(run)?;
        times.push(("probe", t.elapsed().as_secs_f64()));
        tell(Done::Probed(&checks));
    } else {
        tell(Done::Skipped(
            "loading.curve_only = true: no probes or fits; the report holds the loading curve",
        ));
    }
    let (mut fits, mut table) = (Vec::new(), Vec::new());
    if scene.has_fits() {
        let t = Instant::now();
        (fits, table) = fit(run)?;
        times.push(("fit", t.elapsed().as_secs_f64()));
        tell(Done::Fitted(&fits));
    } else if scene.has_probes() {
        tell(Done::Skipped(
            "probes.elastic_twin = false: plastic strains unknown, no fits; the probe tables hold the total response",
        ));
    }
    let mut rotations = Vec::new();
    if scene.rotation.enabled {
        let t = Instant::now();
        rotations = rotate(run)?;
        times.push(("rotate", t.elapsed().as_secs_f64()));
        tell(Done::Rotated(&rotations));
    }
    let report = if options.report {
        let r = report::report(run)?;
        times.push(("report", r.seconds));
        tell(Done::Reported(&r));
        Some(r)
    } else {
        None
    };
    Ok(StudyOutcome {
        prepared,
        checks,
        fits,
        baselines: table,
        rotations,
        report,
        times,
    })
}
