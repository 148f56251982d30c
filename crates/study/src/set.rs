//! The run set every stage takes: one run folder, or an ensemble root with
//! one member run folder per seed. [`study`] runs the stages on a set in
//! their one order.
//!
//! A single run is a set of one member, the run itself; an ensemble's
//! members are `RUN/seeds/<seed>/`, each the run folder a study of that
//! seed alone would make, with the same bytes. Every stage runs on every
//! member: the loading programmes in parallel, every probe run of every
//! member on one rayon pool (the union of the tasks, so the pool stays busy
//! to the last probe), then each member's tables, fits and report. A sweep
//! ([`crate::sweep`]) is a plan of sets.

use crate::ensemble::{self, Ensemble};
use crate::stages;
use anyhow::{Context, Result, bail};
use calib::{FitFailure, FitRow};
use probe::probes::{self, Checks, Task};
use rayon::prelude::*;
use report::Report;
use run_folder::{RunDir, Stage};
use run_folder::{read_json, write_json};
use scene::Scene;
use scene::{Loaded, run_scene};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// One run folder of a set.
#[derive(Clone)]
pub struct Member {
    /// Its seed (the scene's `seed`).
    pub seed: u64,
    /// Its run folder: the set's root for a single run, `RUN/seeds/<seed>`
    /// for an ensemble.
    pub run: RunDir,
    /// Its scene and fit options.
    pub loaded: Loaded,
}

/// A single run or an ensemble, with its members.
pub struct RunSet {
    /// The root folder: the run folder itself, or the ensemble's root.
    pub root: RunDir,
    /// The scene; for an ensemble, `seeds` holds the ensemble's seeds.
    pub loaded: Loaded,
    /// The members, in the order of the seeds.
    pub members: Vec<Member>,
    ensemble: bool,
}

impl RunSet {
    /// The single run of `loaded` in `run`. A folder that holds an ensemble
    /// is refused.
    pub fn single(loaded: &Loaded, run: &RunDir) -> Result<RunSet> {
        if ensemble::is_root(run.root()) {
            bail!(
                "{} holds an ensemble ({}): give --seeds to resume it, or choose another --out",
                run.root().display(),
                ensemble::ENSEMBLE_TOML
            );
        }
        Ok(RunSet {
            root: run.clone(),
            loaded: loaded.clone(),
            members: vec![Member {
                seed: loaded.scene.seed,
                run: run.clone(),
                loaded: loaded.clone(),
            }],
            ensemble: false,
        })
    }

    /// The set of an ensemble.
    pub fn of_ensemble(ens: &Ensemble) -> RunSet {
        RunSet {
            root: ens.root.clone(),
            loaded: ens.loaded.clone(),
            members: ens.members(),
            ensemble: true,
        }
    }

    /// The set in `root`: an ensemble where it holds `RUN/ensemble.toml`,
    /// else the single run of its `scene.toml`.
    pub fn open(root: &Path) -> Result<RunSet> {
        if ensemble::is_root(root) {
            return Ok(RunSet::of_ensemble(&Ensemble::open(root)?));
        }
        let run = RunDir::new(root);
        RunSet::single(&run_scene(&run)?, &run)
    }

    /// True for an ensemble.
    pub fn is_ensemble(&self) -> bool {
        self.ensemble
    }

    /// The member with `seed`; `None` is the single run's one member.
    pub fn member(&self, seed: Option<u64>) -> Result<&Member> {
        match seed {
            None if !self.ensemble => Ok(&self.members[0]),
            None => bail!("a task of an ensemble names no seed"),
            Some(s) => self
                .members
                .iter()
                .find(|m| m.seed == s)
                .with_context(|| format!("seed {s} is not in the ensemble")),
        }
    }

    /// Run `f` on every member in parallel, in the order of the seeds;
    /// an ensemble's errors name their seed.
    fn each<T: Send>(
        &self,
        f: impl Fn(&Member) -> Result<T> + Sync + Send,
    ) -> Result<Vec<(u64, T)>> {
        self.members
            .par_iter()
            .map(|m| {
                let out = f(m).map(|t| (m.seed, t));
                if self.ensemble {
                    out.with_context(|| format!("seed {} ({})", m.seed, m.run.root().display()))
                } else {
                    out
                }
            })
            .collect()
    }

    /// Record the set's own time of `stage`: an ensemble's root keeps the
    /// times of its stages on all seeds at once; a single run's stages
    /// record their own.
    fn record_time(&self, stage: Stage, start: Instant) -> Result<()> {
        if self.ensemble {
            run_folder::record_time(&self.root, stage, start.elapsed().as_secs_f64())?;
        }
        Ok(())
    }
}

/// The run set a study of `loaded` makes: the ensemble of the seeds of
/// `seeds` (a count or a list, as `--seeds` takes it) or of the scene's
/// `seeds`, else the single run, in `out` (default
/// [`Scene::default_run_folder`]), with the prepared states of
/// `states_from` linked into a single run where its scene allows. Returns
/// the set and whether states were linked.
pub fn open_study(
    loaded: &Loaded,
    seeds: Option<&str>,
    out: Option<&Path>,
    states_from: Option<&Path>,
) -> Result<(RunSet, bool)> {
    let scene = &loaded.scene;
    if let Some(seeds) = ensemble::seeds_of(scene, seeds)? {
        if scene.is_3d() {
            bail!(
                "an ensemble of seeds combines probed states: a 3D scene (dimension = 3) runs one seed in this version ({} asked)",
                seeds.len()
            );
        }
        let root = out.map_or_else(|| scene.default_run_folder(true), Path::to_path_buf);
        let ens = Ensemble::create(loaded, &seeds, &root)?;
        return Ok((RunSet::of_ensemble(&ens), false));
    }
    let run = RunDir::new(out.map_or_else(|| scene.default_run_folder(false), Path::to_path_buf));
    let set = RunSet::single(loaded, &run)?;
    let linked = match states_from {
        Some(from) => loading::share_prepared(scene, &RunDir::new(from), &run)
            .with_context(|| format!("--states-from {}", from.display()))?,
        None => false,
    };
    Ok((set, linked))
}

/// Run the loading programme of every member (resuming), in parallel.
pub fn prepare(set: &RunSet) -> Result<Vec<(u64, loading::Prepared)>> {
    let t = Instant::now();
    let out = set.each(|m| stages::prepare(&m.loaded, &m.run))?;
    if out.iter().any(|(_, p)| !p.resumed_complete) {
        set.record_time(Stage::Prepare, t)?;
    }
    Ok(out)
}

/// A probe run of a set: a task of its members' union, and of its job
/// array. The seed is that of the member (none for a single run, whose
/// job-array plan lists bare tasks).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SetTask {
    /// The member's seed, for an ensemble.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub seed: Option<u64>,
    /// The probe run in that member's run folder.
    #[serde(flatten)]
    pub task: Task,
}

/// Every probe run of every member, member by member in the order of the
/// seeds, each member's in the order `noncoax probe` runs them.
pub fn tasks(set: &RunSet) -> Result<Vec<SetTask>> {
    let mut out = Vec::new();
    for m in &set.members {
        let seed = set.ensemble.then_some(m.seed);
        let tasks = stages::tasks(&m.loaded, &m.run);
        let tasks = if set.ensemble {
            tasks.with_context(|| {
                format!("seed {}: run `noncoax prepare … --seeds …` first", m.seed)
            })?
        } else {
            tasks?
        };
        out.extend(tasks.into_iter().map(|task| SetTask { seed, task }));
    }
    Ok(out)
}

/// The result file of a task of the set.
pub fn result_path(set: &RunSet, t: &SetTask) -> Result<PathBuf> {
    Ok(t.task.result_path(&set.member(t.seed)?.run))
}

/// Run the given tasks not yet done, all on the current rayon pool at once,
/// each result written as soon as it is known. Returns how many ran.
pub fn run_tasks(set: &RunSet, tasks: &[SetTask]) -> Result<usize> {
    let jobs = tasks
        .iter()
        .map(|t| {
            let m = set.member(t.seed)?;
            Ok(probes::Job {
                scene: &m.loaded.scene,
                run: &m.run,
                task: &t.task,
            })
        })
        .collect::<Result<Vec<_>>>()?;
    Ok(probes::run_jobs(&set.loaded.scene, &jobs)?)
}

/// Run (or resume) every probe of every member on one pool, then gather
/// each member's tables and self-checks.
pub fn probe(set: &RunSet) -> Result<Vec<(u64, Vec<Checks>)>> {
    let all = tasks(set)?;
    let t = Instant::now();
    let ran = run_tasks(set, &all)?;
    if ran > 0 {
        let seconds = t.elapsed().as_secs_f64();
        run_folder::record_time(&set.root, Stage::Probe, seconds)?;
        eprintln!(
            "ran {ran} probe runs of {} run folders in {seconds:.1} s ({} already done)",
            set.members.len(),
            all.len() - ran
        );
    }
    set.each(|m| stages::gather(&m.run))
}

/// True when a member was fitted and none of its states could be.
fn all_failed(run: &RunDir) -> bool {
    let failures: Vec<FitFailure> = read_json(&run.fit_errors_json()).unwrap_or_default();
    let fits: Vec<FitRow> = read_json(&run.fits_json()).unwrap_or_default();
    fits.is_empty() && !failures.is_empty()
}

/// Fit every member. A member of an ensemble none of whose states could be
/// fitted is not an error of the ensemble: its `fit-errors.json` says why,
/// and the ensemble reports it; for a single run it is the run's error.
pub fn fit(set: &RunSet) -> Result<Vec<(u64, Vec<FitRow>)>> {
    let t = Instant::now();
    let out = set.each(|m| match stages::fit(&m.run) {
        Ok((fits, _)) => Ok(fits),
        Err(e) if set.ensemble && all_failed(&m.run) => {
            eprintln!("seed {}: {e:#}", m.seed);
            Ok(Vec::new())
        }
        Err(e) => Err(e),
    })?;
    set.record_time(Stage::Fit, t)?;
    Ok(out)
}

/// Rotate the principal stress axes in every member (the scene's
/// `[rotation]`).
pub fn rotate(set: &RunSet) -> Result<Vec<(u64, Vec<loading::rotation::Outcome>)>> {
    let t = Instant::now();
    let out = set.each(|m| stages::rotate(&m.run))?;
    if out.iter().any(|(_, o)| o.iter().any(|o| o.ran > 0)) {
        set.record_time(Stage::Rotate, t)?;
    }
    Ok(out)
}

/// The report of the set: each member's; for an ensemble also
/// `RUN/ensemble.json` and the ensemble's report, which is the one returned.
pub fn report(set: &RunSet) -> Result<Report> {
    if !set.ensemble {
        return report::report(&set.root);
    }
    let t = Instant::now();
    set.each(|m| match report::report(&m.run) {
        Ok(r) => Ok(Some(r)),
        // A seed none of whose states was fitted has no report of its own;
        // the ensemble's report says why.
        Err(e) if all_failed(&m.run) => {
            eprintln!("seed {}: no report: {e:#}", m.seed);
            Ok(None)
        }
        Err(e) => Err(e),
    })?;
    let result = ensemble::aggregate_set(set)?;
    write_json(&set.root.ensemble_json(), &result)?;
    let members: Vec<(u64, RunDir)> = set
        .members
        .iter()
        .map(|m| (m.seed, m.run.clone()))
        .collect();
    let mut r = report::ensemble::report(&set.root, &set.loaded.scene, &members, &result)?;
    r.seconds = t.elapsed().as_secs_f64();
    set.record_time(Stage::Report, t)?;
    Ok(r)
}

/// Whether a study of `scene` runs `stage` (`report`: whether a report is
/// asked for): no probes for `loading.curve_only`, no fit without elastic
/// twins, the rotation with `rotation.enabled`; never the stages outside a
/// study ([`Stage::STUDY`]).
pub fn asked(stage: Stage, scene: &Scene, report: bool) -> bool {
    match stage {
        Stage::Prepare => true,
        Stage::Probe => scene.has_probes(),
        Stage::Fit => scene.has_fits(),
        Stage::Rotate => scene.rotation.enabled,
        Stage::Report => report,
        Stage::Export | Stage::Import | Stage::JobArray => false,
    }
}

/// Why a study of `scene` skips `stage`, where the caller is told.
fn skipped(stage: Stage, scene: &Scene) -> Option<&'static str> {
    match stage {
        Stage::Probe => {
            Some("loading.curve_only = true: no probes or fits; the report holds the loading curve")
        }
        Stage::Fit if scene.has_probes() => Some(
            "probes.elastic_twin = false: plastic strains unknown, no fits; the probe tables hold the total response",
        ),
        _ => None,
    }
}

/// The file of a run folder that exists only once `stage` of a study is
/// done there.
fn done_file(stage: Stage, run: &RunDir) -> PathBuf {
    match stage {
        Stage::Prepare => run.states_json(),
        Stage::Probe => run.checks_json(),
        Stage::Fit => run.fits_json(),
        Stage::Rotate => run.rotation_done(),
        Stage::Report => run.report_md(),
        Stage::Export | Stage::Import | Stage::JobArray => {
            unreachable!("{stage:?} is no stage of a study")
        }
    }
}

/// True when every member holds the file of the last stage a study of the
/// set asks for (`report`: whether it asks for the report).
pub fn complete(set: &RunSet, report: bool) -> bool {
    let scene = &set.loaded.scene;
    let last = Stage::STUDY
        .into_iter()
        .rev()
        .find(|&s| asked(s, scene, report))
        .unwrap_or(Stage::Prepare);
    set.members.iter().all(|m| done_file(last, &m.run).exists())
}

/// A stage of [`study`] as it finishes, for callers that show progress:
/// each member's outcome, by seed.
#[derive(Debug)]
pub enum Done<'a> {
    /// The loading programme: the stored states.
    Prepared(&'a [(u64, loading::Prepared)]),
    /// The probes: each state's self-checks.
    Probed(&'a [(u64, Vec<Checks>)]),
    /// The fit: each state's parameters.
    Fitted(&'a [(u64, Vec<FitRow>)]),
    /// The rotation of the principal stress axes.
    Rotated(&'a [(u64, Vec<loading::rotation::Outcome>)]),
    /// The report (an ensemble's own).
    Reported(&'a Report),
    /// A stage the scene does not ask for, and why.
    Skipped(&'static str),
}

/// How [`study`] runs.
#[derive(Clone, Copy, Default)]
pub struct StudyOptions<'a> {
    /// Whether the study ends with the report stage.
    pub report: bool,
    /// Called as each stage finishes.
    pub on_stage: Option<&'a dyn Fn(&Done<'_>)>,
}

/// What [`study`] ran and gave, member by member.
#[derive(Debug, Default)]
pub struct StudyOutcome {
    /// The loading programme's states.
    pub prepared: Vec<(u64, loading::Prepared)>,
    /// Self-checks per probed state (empty for a curve-only scene).
    pub checks: Vec<(u64, Vec<Checks>)>,
    /// Fits per state (empty without probes or elastic twins).
    pub fits: Vec<(u64, Vec<FitRow>)>,
    /// Rotations (empty unless `rotation.enabled`).
    pub rotations: Vec<(u64, Vec<loading::rotation::Outcome>)>,
    /// The report, where asked for (an ensemble's own).
    pub report: Option<Report>,
    /// Wall time of each stage run, in order (s).
    pub times: Vec<(&'static str, f64)>,
}

/// The study of `set`, its stages in their one order ([`Stage::STUDY`]): prepare →
/// probe (if the scene has probes) → fit (if they have elastic twins) →
/// rotate (if `rotation.enabled`) → report (if `options.report`). Every
/// stage resumes, so calling it again on a finished set recomputes nothing
/// but the fit and the report.
pub fn study(set: &RunSet, options: &StudyOptions<'_>) -> Result<StudyOutcome> {
    let scene = &set.loaded.scene;
    let tell = |d: Done<'_>| {
        if let Some(f) = options.on_stage {
            f(&d);
        }
    };
    let mut out = StudyOutcome::default();
    for stage in Stage::STUDY {
        if !asked(stage, scene, options.report) {
            if let Some(why) = skipped(stage, scene) {
                tell(Done::Skipped(why));
            }
            continue;
        }
        let t = Instant::now();
        match stage {
            Stage::Prepare => {
                out.prepared = prepare(set).context("prepare")?;
                tell(Done::Prepared(&out.prepared));
            }
            Stage::Probe => {
                out.checks = probe(set)?;
                tell(Done::Probed(&out.checks));
            }
            Stage::Fit => {
                out.fits = fit(set)?;
                tell(Done::Fitted(&out.fits));
            }
            Stage::Rotate => {
                out.rotations = rotate(set)?;
                tell(Done::Rotated(&out.rotations));
            }
            Stage::Report => {
                let r = report(set)?;
                out.times.push((stage.command(), r.seconds));
                tell(Done::Reported(&r));
                out.report = Some(r);
                continue;
            }
            Stage::Export | Stage::Import | Stage::JobArray => continue,
        }
        out.times.push((stage.command(), t.elapsed().as_secs_f64()));
    }
    Ok(out)
}
