//! # run-folder
//!
//! The run folder: where every stage reads and writes.
//!
//! Every file of a run folder is one entry of [`FILES`]: its path (a
//! pattern with `<state>`-like placeholders), the stages that write and read
//! it and one line of meaning. [`RunDir`] gives paths only from that table,
//! the "missing file: run `noncoax <stage>`" errors name the stage that the
//! table says writes the file, and the file lists of `README.md` and
//! `docs/report.md` are generated from it ([`listing`], [`markdown`]) and
//! checked against it by a test.

use serde::{Serialize, de::DeserializeOwned};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Why a file of a run folder could not be read or written.
#[derive(Debug, thiserror::Error)]
pub enum FolderError {
    /// A file could not be read or written.
    #[error("{path}: {error}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The error.
        error: std::io::Error,
    },
    /// A file of the run folder is missing.
    #[error("{path} missing: run `{run}`")]
    Missing {
        /// The file.
        path: PathBuf,
        /// The command that makes it.
        run: String,
    },
    /// A file has the wrong format.
    #[error("{path}: {detail}")]
    Format {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        detail: String,
    },
}

/// A stage of a run folder: the command of `noncoax` that writes or reads
/// its files. (Sweeps and ensembles read run folders as any reader does;
/// they are no stage of one.)
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Stage {
    /// `noncoax prepare`: packing, compaction, loading, stored states.
    Prepare,
    /// `noncoax probe`: the stress probes, the static elastic tensors, the
    /// self-checks.
    Probe,
    /// `noncoax fit`: the calibration and the baselines.
    Fit,
    /// `noncoax rotate`: the rotation of the principal stress axes.
    Rotate,
    /// `noncoax report`: figures, tables, VTK files, `report.md`.
    Report,
    /// `noncoax export`: a stored state for another DEM code.
    Export,
    /// `noncoax import`: another code's packing as the packing of a run.
    Import,
    /// `noncoax slurm`: the probe stage planned as a job array, each array
    /// task running a batch of the probe runs.
    JobArray,
}

impl Stage {
    /// The stages of a study, in the order it runs them (`noncoax study`).
    pub const STUDY: [Stage; 5] = [
        Stage::Prepare,
        Stage::Probe,
        Stage::Fit,
        Stage::Rotate,
        Stage::Report,
    ];

    /// The subcommand, as typed.
    pub const fn command(self) -> &'static str {
        match self {
            Stage::Prepare => "prepare",
            Stage::Probe => "probe",
            Stage::Fit => "fit",
            Stage::Rotate => "rotate",
            Stage::Report => "report",
            Stage::Export => "export",
            Stage::Import => "import",
            Stage::JobArray => "slurm",
        }
    }

    /// The command line that runs this stage on the run folder `root`.
    pub fn invocation(self, root: &Path) -> String {
        let r = root.display();
        match self {
            Stage::Prepare => format!("noncoax prepare --scene {r}/scene.toml --out {r}"),
            Stage::Export => format!("noncoax export {r} STATE"),
            Stage::Import => format!("noncoax import FILE --scene SCENE --out {r}"),
            Stage::JobArray => format!("noncoax slurm plan {r}"),
            s => format!("noncoax {} {r}", s.command()),
        }
    }
}

/// Names of the files of a run folder: one entry of [`FILES`] each.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[allow(missing_docs)] // each variant's meaning is its entry in FILES
pub enum File {
    Scene,
    Import,
    LoadingCsv,
    LoadingCheckpoint,
    States,
    StateCheckpoint,
    ProbeResult,
    ProbeTable,
    Elastic,
    Checks,
    RotationTable,
    RotationCheckpoint,
    RotationDone,
    RotatedRun,
    ImportedProbes,
    Fits,
    Baselines,
    FitErrors,
    Comparison,
    Report,
    ReportHtml,
    Figures,
    Tables,
    VtkDiscs,
    VtkContacts,
    VtkCell,
    Timings,
    Export,
    SlurmTasks,
    SlurmScript,
    SlurmLogs,
    EnsembleScene,
    SeedRun,
    EnsembleResult,
}

/// One file (or folder, a path ending in `/`) of a run folder.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RunFile {
    /// Its name in code.
    pub file: File,
    /// Path inside the run folder; `<…>` are placeholders filled in order
    /// by [`RunDir::path`].
    pub path: &'static str,
    /// The stages that write it; the first makes it (and is named when it
    /// is missing).
    pub written_by: &'static [Stage],
    /// The stages that read it.
    pub read_by: &'static [Stage],
    /// What it holds.
    pub meaning: &'static str,
}

use Stage::{Export, Fit, Import, JobArray, Prepare, Probe, Report, Rotate};

/// Every file of a run folder, in the order of the stages that make them.
pub const FILES: &[RunFile] = &[
    RunFile {
        file: File::Scene,
        path: "scene.toml",
        written_by: &[Prepare, Import, Fit],
        read_by: &[Prepare, Probe, Rotate, Fit, Report, Export, JobArray],
        meaning: "the scene as run, defaults filled in",
    },
    RunFile {
        file: File::Import,
        path: "import.bin",
        written_by: &[Import],
        read_by: &[Prepare],
        meaning: "another code's packing, checked and read by `noncoax import`: compacted by `prepare`, or relaxed at its own stress as the state `imported` (`packing.source`)",
    },
    RunFile {
        file: File::LoadingCsv,
        path: "loading.csv",
        written_by: &[Prepare],
        read_by: &[Report],
        meaning: "loading curve: strains, p, q, η, porosity, coordination, anisotropy",
    },
    RunFile {
        file: File::LoadingCheckpoint,
        path: "loading.bin",
        written_by: &[Prepare],
        read_by: &[Prepare],
        meaning: "rolling checkpoint of the loading, its resume point",
    },
    RunFile {
        file: File::States,
        path: "states.json",
        written_by: &[Prepare, Fit],
        read_by: &[Probe, Rotate, Fit, Report, Export, JobArray],
        meaning: "compacted and stored states: η, p, q, porosity, coordination, anisotropy, mobilised friction of the contacts, convergence",
    },
    RunFile {
        file: File::StateCheckpoint,
        path: "states/<state>.bin",
        written_by: &[Prepare],
        read_by: &[Prepare, Probe, Rotate, Report, Export],
        meaning: "bit-exact checkpoint of each state",
    },
    RunFile {
        file: File::ProbeResult,
        path: "probes/<state>/<run>.json",
        written_by: &[Probe],
        read_by: &[Probe],
        meaning: "one result file per finished probe run (a resumed probe stage skips it)",
    },
    RunFile {
        file: File::ProbeTable,
        path: "probes/<state>.csv",
        written_by: &[Probe, Fit],
        read_by: &[Fit, Report],
        meaning: "one row per probe: direction, target and achieved dσ, dε, dε_e, dε_p (these two empty without elastic twins), steps, convergence; then dσ, dε, dε_p on the state's frame (d̂, ŝ, q̂)",
    },
    RunFile {
        file: File::Elastic,
        path: "elastic.json",
        written_by: &[Probe],
        read_by: &[Probe, Report],
        meaning: "every state's static elastic tensor: Mandel stiffness and compliance, moduli K, G_dev, G_xy per k̄, symmetry defect, condition",
    },
    RunFile {
        file: File::Checks,
        path: "checks.json",
        written_by: &[Probe],
        read_by: &[Report],
        meaning: "engine self-checks: elastic linearity, static against twin compliance, homogeneity, drift",
    },
    RunFile {
        file: File::RotationTable,
        path: "rotation/<state>.csv",
        written_by: &[Rotate],
        read_by: &[Report],
        meaning: "the rotation of the principal stress axes (where run): per row θ, target and measured stress, strain, fabric axis, coordination",
    },
    RunFile {
        file: File::RotationCheckpoint,
        path: "rotation/<state>.bin",
        written_by: &[Rotate],
        read_by: &[Rotate],
        meaning: "rolling checkpoint of the rotation, its resume point",
    },
    RunFile {
        file: File::RotationDone,
        path: "rotation/done.json",
        written_by: &[Rotate],
        read_by: &[Rotate],
        meaning: "the rotated states and their rows, written once every rotation (and its re-probing) is finished: the rotation stage is done",
    },
    RunFile {
        file: File::RotatedRun,
        path: "rotation/at<angle>/",
        written_by: &[Rotate],
        read_by: &[Report],
        meaning: "with `rotation.reprobe_deg`: the rotated states relaxed at that angle (at0: the stored states), probed in `rotation.reprobe_rings`×`reprobe_per_ring` directions and fitted, as an ordinary run folder",
    },
    RunFile {
        file: File::ImportedProbes,
        path: "imported-probes.csv",
        written_by: &[Fit],
        read_by: &[],
        meaning: "another code's probe table as given to `noncoax fit --probes`, from which the scene, states and probe tables were made; every state of such a folder is fitted",
    },
    RunFile {
        file: File::Fits,
        path: "fits.json",
        written_by: &[Fit],
        read_by: &[Report],
        meaning: "K1, K2, K2/K1, M̂1, N̂1 with bootstrap intervals, per state",
    },
    RunFile {
        file: File::Baselines,
        path: "baselines.json",
        written_by: &[Fit],
        read_by: &[Report],
        meaning: "error of each model on the same probes, in sample and cross-validated",
    },
    RunFile {
        file: File::FitErrors,
        path: "fit-errors.json",
        written_by: &[Fit],
        read_by: &[Report],
        meaning: "the probed states that could not be fitted, and why",
    },
    RunFile {
        file: File::Comparison,
        path: "comparison.json",
        written_by: &[Report],
        read_by: &[],
        meaning: "the fitted states against the source's published values",
    },
    RunFile {
        file: File::Report,
        path: "report.md",
        written_by: &[Report],
        read_by: &[],
        meaning: "the report: tables, figures, self-checks, wall time per stage",
    },
    RunFile {
        file: File::ReportHtml,
        path: "report.html",
        written_by: &[Report],
        read_by: &[],
        meaning: "the same report as one self-contained page for a browser, its figures inline",
    },
    RunFile {
        file: File::Figures,
        path: "figures/",
        written_by: &[Report],
        read_by: &[],
        meaning: "every figure of the report, as PNG and SVG",
    },
    RunFile {
        file: File::Tables,
        path: "tables/",
        written_by: &[Report],
        read_by: &[],
        meaning: "every table of report.md as CSV, full precision",
    },
    RunFile {
        file: File::VtkDiscs,
        path: "vtk/<state>-discs.vtu",
        written_by: &[Report],
        read_by: &[],
        meaning: "the discs of each stored state, for ParaView",
    },
    RunFile {
        file: File::VtkContacts,
        path: "vtk/<state>-contacts.vtu",
        written_by: &[Report],
        read_by: &[],
        meaning: "its contact force network",
    },
    RunFile {
        file: File::VtkCell,
        path: "vtk/<state>-cell.vtu",
        written_by: &[Report],
        read_by: &[],
        meaning: "its periodic cell",
    },
    RunFile {
        file: File::Timings,
        path: "timings.json",
        written_by: &[Prepare, Probe, Rotate, Fit, Report],
        read_by: &[Report],
        meaning: "wall time of each stage, recorded by the stage itself",
    },
    RunFile {
        file: File::Export,
        path: "export/<state>.<format>",
        written_by: &[Export],
        read_by: &[],
        meaning: "a stored packing for another DEM code (csv, or data for LAMMPS)",
    },
    RunFile {
        file: File::SlurmTasks,
        path: "slurm/tasks.json",
        written_by: &[JobArray],
        read_by: &[JobArray],
        meaning: "the probe runs in batches, one per array task",
    },
    RunFile {
        file: File::SlurmScript,
        path: "slurm/probe.sbatch",
        written_by: &[JobArray],
        read_by: &[],
        meaning: "the job-array script that `sbatch` runs",
    },
    RunFile {
        file: File::SlurmLogs,
        path: "slurm/logs/",
        written_by: &[JobArray],
        read_by: &[],
        meaning: "the array tasks' output",
    },
    RunFile {
        file: File::EnsembleScene,
        path: "ensemble.toml",
        written_by: &[Prepare],
        read_by: &[Prepare, Probe, Rotate, Fit, Report, JobArray],
        meaning: "an ensemble's root (`--seeds`): the scene and its seeds",
    },
    RunFile {
        file: File::SeedRun,
        path: "seeds/<seed>/",
        written_by: &[Prepare, Probe, Rotate, Fit, Report],
        read_by: &[Probe, Rotate, Fit, Report, JobArray],
        meaning: "an ensemble's member: an ordinary run folder of the scene with that seed",
    },
    RunFile {
        file: File::EnsembleResult,
        path: "ensemble.json",
        written_by: &[Report],
        read_by: &[Report],
        meaning: "an ensemble's statistics per state: mean, standard deviation and standard error over the seeds of every fitted parameter and state measure, beside each seed's value",
    },
];

/// The angle of a re-probed rotation as it appears in its folder's name:
/// `45` for 45°, `22.5` for 22.5°.
pub fn rotated_name(angle_deg: f64) -> String {
    let r = angle_deg.round();
    if (angle_deg - r).abs() < 1e-9 {
        format!("{}", r as i64)
    } else {
        format!("{angle_deg}")
    }
}

/// The entry of `file` in [`FILES`].
pub fn entry(file: File) -> &'static RunFile {
    FILES
        .iter()
        .find(|f| f.file == file)
        .expect("every File has an entry in FILES")
}

impl RunFile {
    /// The path inside the run folder with its placeholders filled by
    /// `args`, in order. Panics if the count differs: a programming error
    /// that the tests of this table catch.
    pub fn relative(&self, args: &[&str]) -> String {
        let mut out = String::new();
        let mut rest = self.path;
        let mut args = args.iter();
        while let Some(open) = rest.find('<') {
            let close = rest[open..].find('>').expect("placeholders are closed") + open;
            out.push_str(&rest[..open]);
            out.push_str(args.next().unwrap_or_else(|| {
                panic!("{}: too few arguments for its placeholders", self.path)
            }));
            rest = &rest[close + 1..];
        }
        assert!(
            args.next().is_none(),
            "{}: more arguments than placeholders",
            self.path
        );
        out.push_str(rest);
        out
    }

    /// The placeholders of the path (`<state>` …).
    pub fn placeholders(&self) -> usize {
        self.path.matches('<').count()
    }

    /// The last component of the path with its placeholders filled: the
    /// name of the file inside its folder.
    pub fn file_name(&self, args: &[&str]) -> String {
        let p = self.relative(args);
        p.trim_end_matches('/')
            .rsplit('/')
            .next()
            .unwrap_or_default()
            .to_owned()
    }

    /// Whether the entry is a folder.
    pub fn is_dir(&self) -> bool {
        self.path.ends_with('/')
    }
}

fn stage_list(stages: &[Stage]) -> String {
    if stages.is_empty() {
        return "–".to_owned();
    }
    stages
        .iter()
        .map(|s| s.command())
        .collect::<Vec<_>>()
        .join(", ")
}

/// The run folder's files as a Markdown table (file, written by, read by,
/// meaning), for `docs/report.md`.
pub fn markdown() -> String {
    let mut out = String::from("| file | written by | read by | meaning |\n|---|---|---|---|\n");
    for f in FILES {
        out.push_str(&format!(
            "| `RUN/{}` | {} | {} | {} |\n",
            f.path,
            stage_list(f.written_by),
            stage_list(f.read_by),
            f.meaning
        ));
    }
    out
}

/// The run folder's files as a plain listing (path, meaning), for
/// `README.md`.
pub fn listing() -> String {
    // The paths in a column two wider than the longest.
    let width = FILES.iter().map(|f| f.path.len() + 4).max().unwrap_or(0) + 2;
    let mut out = String::new();
    for f in FILES {
        let path = format!("RUN/{}", f.path);
        out.push_str(&format!("{path:<width$}  {}\n", f.meaning));
    }
    out
}

/// A run folder.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RunDir {
    root: PathBuf,
}

impl RunDir {
    /// The run folder at `root` (not created).
    pub fn new(root: impl Into<PathBuf>) -> RunDir {
        RunDir { root: root.into() }
    }
    /// Its path.
    pub fn root(&self) -> &Path {
        &self.root
    }
    /// The path of `file`, its placeholders filled by `args` in order.
    pub fn path(&self, file: File, args: &[&str]) -> PathBuf {
        let rel = entry(file).relative(args);
        let mut p = self.root.clone();
        for part in rel.split('/').filter(|s| !s.is_empty()) {
            p.push(part);
        }
        p
    }
    /// The error for a missing `path` of `file`: it names the file and the
    /// stage that makes it.
    pub fn missing(&self, file: File, path: &Path) -> FolderError {
        FolderError::Missing {
            path: path.to_owned(),
            run: entry(file).written_by[0].invocation(&self.root),
        }
    }
    /// The path of `file` if it exists, else [`RunDir::missing`].
    pub fn require(&self, file: File, args: &[&str]) -> Result<PathBuf, FolderError> {
        let path = self.path(file, args);
        if path.exists() {
            Ok(path)
        } else {
            Err(self.missing(file, &path))
        }
    }
    /// Read the JSON file `file`, naming the stage that makes it when it is
    /// missing.
    pub fn read_json<T: DeserializeOwned>(
        &self,
        file: File,
        args: &[&str],
    ) -> Result<T, FolderError> {
        read_json(&self.require(file, args)?)
    }
    /// Read the CSV file `file`, naming the stage that makes it when it is
    /// missing.
    pub fn read_csv<T: DeserializeOwned>(
        &self,
        file: File,
        args: &[&str],
    ) -> Result<Vec<T>, FolderError> {
        read_csv(&self.require(file, args)?)
    }
    /// `RUN/scene.toml`.
    pub fn scene(&self) -> PathBuf {
        self.path(File::Scene, &[])
    }
    /// `RUN/import.bin`: the imported packing.
    pub fn import(&self) -> PathBuf {
        self.path(File::Import, &[])
    }
    /// `RUN/loading.csv`.
    pub fn loading_csv(&self) -> PathBuf {
        self.path(File::LoadingCsv, &[])
    }
    /// `RUN/loading.bin`.
    pub fn loading_checkpoint(&self) -> PathBuf {
        self.path(File::LoadingCheckpoint, &[])
    }
    /// `RUN/states.json`.
    pub fn states_json(&self) -> PathBuf {
        self.path(File::States, &[])
    }
    /// `RUN/states/<name>.bin`.
    pub fn state(&self, name: &str) -> PathBuf {
        self.path(File::StateCheckpoint, &[name])
    }
    /// `RUN/probes/<state>/<run>.json` for the run file name `file_name`
    /// (`d0007-total.json` …).
    pub fn probe_result(&self, state: &str, file_name: &str) -> PathBuf {
        let stem = file_name.strip_suffix(".json").unwrap_or(file_name);
        self.path(File::ProbeResult, &[state, stem])
    }
    /// `RUN/probes/<state>/`, the folder of a state's probe results.
    pub fn probe_dir(&self, state: &str) -> PathBuf {
        self.path(File::ProbeResult, &[state, "x"])
            .parent()
            .expect("probe results lie in a folder")
            .to_owned()
    }
    /// `RUN/probes/<state>.csv`.
    pub fn probe_csv(&self, state: &str) -> PathBuf {
        self.path(File::ProbeTable, &[state])
    }
    /// `RUN/elastic.json`: the static elastic tensor of every state.
    pub fn elastic_json(&self) -> PathBuf {
        self.path(File::Elastic, &[])
    }
    /// `RUN/checks.json`.
    pub fn checks_json(&self) -> PathBuf {
        self.path(File::Checks, &[])
    }
    /// `RUN/rotation/<state>.csv`.
    pub fn rotation_csv(&self, state: &str) -> PathBuf {
        self.path(File::RotationTable, &[state])
    }
    /// `RUN/rotation/done.json`.
    pub fn rotation_done(&self) -> PathBuf {
        self.path(File::RotationDone, &[])
    }
    /// `RUN/rotation/<state>.bin`.
    pub fn rotation_checkpoint(&self, state: &str) -> PathBuf {
        self.path(File::RotationCheckpoint, &[state])
    }

    /// `RUN/rotation/at<angle>/`: the run folder of the states re-probed at
    /// `angle_deg` of the rotation ([`rotated_name`]).
    pub fn rotated_run(&self, angle_deg: f64) -> RunDir {
        RunDir::new(self.path(File::RotatedRun, &[&rotated_name(angle_deg)]))
    }
    /// `RUN/imported-probes.csv`: another code's probe table.
    pub fn imported_probes(&self) -> PathBuf {
        self.path(File::ImportedProbes, &[])
    }
    /// `RUN/fits.json`.
    pub fn fits_json(&self) -> PathBuf {
        self.path(File::Fits, &[])
    }
    /// `RUN/baselines.json`.
    pub fn baselines_json(&self) -> PathBuf {
        self.path(File::Baselines, &[])
    }
    /// `RUN/fit-errors.json`.
    pub fn fit_errors_json(&self) -> PathBuf {
        self.path(File::FitErrors, &[])
    }
    /// `RUN/comparison.json`.
    pub fn comparison_json(&self) -> PathBuf {
        self.path(File::Comparison, &[])
    }
    /// `RUN/report.html`.
    pub fn report_html(&self) -> PathBuf {
        self.path(File::ReportHtml, &[])
    }
    /// `RUN/report.md`.
    pub fn report_md(&self) -> PathBuf {
        self.path(File::Report, &[])
    }
    /// `RUN/figures/`.
    pub fn figures_dir(&self) -> PathBuf {
        self.path(File::Figures, &[])
    }
    /// `RUN/tables/`.
    pub fn tables_dir(&self) -> PathBuf {
        self.path(File::Tables, &[])
    }
    /// `RUN/vtk/`.
    pub fn vtk_dir(&self) -> PathBuf {
        self.path(File::VtkDiscs, &["x"])
            .parent()
            .expect("VTK files lie in a folder")
            .to_owned()
    }
    /// `RUN/timings.json`.
    pub fn timings_json(&self) -> PathBuf {
        self.path(File::Timings, &[])
    }
    /// `RUN/export/<state>.<extension>`.
    pub fn export(&self, state: &str, extension: &str) -> PathBuf {
        self.path(File::Export, &[state, extension])
    }
    /// `RUN/slurm/tasks.json`.
    pub fn slurm_tasks(&self) -> PathBuf {
        self.path(File::SlurmTasks, &[])
    }
    /// `RUN/ensemble.toml` of an ensemble's root.
    pub fn ensemble_scene(&self) -> PathBuf {
        self.path(File::EnsembleScene, &[])
    }
    /// `RUN/seeds/<seed>/`, an ensemble's member.
    pub fn seed_run(&self, seed: u64) -> RunDir {
        RunDir::new(self.path(File::SeedRun, &[&seed.to_string()]))
    }
    /// `RUN/ensemble.json`.
    pub fn ensemble_json(&self) -> PathBuf {
        self.path(File::EnsembleResult, &[])
    }
    /// `RUN/slurm/probe.sbatch`.
    pub fn slurm_script(&self) -> PathBuf {
        self.path(File::SlurmScript, &[])
    }
    /// `RUN/slurm/logs/`.
    pub fn slurm_logs(&self) -> PathBuf {
        self.path(File::SlurmLogs, &[])
    }
}

/// What `RUN/timings.json` times: each stage, and two parts of the stages
/// timed on their own.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Timed {
    /// A stage, under its command's name.
    Stage(Stage),
    /// The static solves of the probe stage (`elastic`).
    StaticSolves,
    /// The probes and fits of the states stored along a rotation
    /// (`reprobe`).
    Reprobe,
}

impl Timed {
    /// Its key in `RUN/timings.json`.
    pub const fn key(self) -> &'static str {
        match self {
            Timed::Stage(s) => s.command(),
            Timed::StaticSolves => "elastic",
            Timed::Reprobe => "reprobe",
        }
    }
}

impl From<Stage> for Timed {
    fn from(s: Stage) -> Timed {
        Timed::Stage(s)
    }
}

/// Wall time of each stage of a run, `RUN/timings.json`: the key of what
/// was timed ([`Timed::key`]) and the seconds of its last invocation that
/// computed something (a stage found complete is not timed again).
pub type Timings = std::collections::BTreeMap<String, f64>;

/// The seconds of `part` in `timings`, where it was timed.
pub fn seconds_of(timings: &Timings, part: impl Into<Timed>) -> Option<f64> {
    timings.get(part.into().key()).copied()
}

/// Record that `part` took `seconds` in `RUN/timings.json`.
pub fn record_time(run: &RunDir, part: impl Into<Timed>, seconds: f64) -> Result<(), FolderError> {
    let path = run.timings_json();
    let mut t: Timings = if path.exists() {
        read_json(&path)?
    } else {
        Timings::new()
    };
    t.insert(part.into().key().to_owned(), seconds);
    write_json(&path, &t)
}

/// Records the wall time of a stage in `RUN/timings.json` when dropped.
pub struct StageTimer<'a> {
    run: &'a RunDir,
    stage: Stage,
    start: Instant,
}

impl<'a> StageTimer<'a> {
    /// Start timing `stage`.
    pub fn new(run: &'a RunDir, stage: Stage) -> StageTimer<'a> {
        StageTimer {
            run,
            stage,
            start: Instant::now(),
        }
    }
}

impl Drop for StageTimer<'_> {
    fn drop(&mut self) {
        if !std::thread::panicking() {
            // Timing is a report detail: a failure to write it must not hide
            // the stage's own result.
            let _ = record_time(self.run, self.stage, self.start.elapsed().as_secs_f64());
        }
    }
}

/// Write `bytes` to `path` atomically (temporary file, then rename), making
/// the folder if needed.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), FolderError> {
    let io = |source| FolderError::Io {
        path: path.to_owned(),
        error: source,
    };
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).map_err(io)?;
    }
    let tmp = path.with_extension(format!(
        "{}.tmp",
        path.extension().and_then(|e| e.to_str()).unwrap_or("")
    ));
    std::fs::write(&tmp, bytes).map_err(io)?;
    std::fs::rename(&tmp, path).map_err(io)
}

/// Write `value` as pretty JSON, atomically.
pub fn write_json<T: Serialize + ?Sized>(path: &Path, value: &T) -> Result<(), FolderError> {
    let mut text = serde_json::to_string_pretty(value).map_err(|e| FolderError::Format {
        path: path.to_owned(),
        detail: e.to_string(),
    })?;
    text.push('\n');
    write_atomic(path, text.as_bytes())
}

/// Read JSON from `path`; errors name the file.
pub fn read_json<T: DeserializeOwned>(path: &Path) -> Result<T, FolderError> {
    let text = std::fs::read_to_string(path).map_err(|source| FolderError::Io {
        path: path.to_owned(),
        error: source,
    })?;
    serde_json::from_str(&text).map_err(|e| FolderError::Format {
        path: path.to_owned(),
        detail: e.to_string(),
    })
}

/// Write rows as CSV, atomically.
pub fn write_csv<T: Serialize>(path: &Path, rows: &[T]) -> Result<(), FolderError> {
    let mut w = csv::Writer::from_writer(Vec::new());
    for r in rows {
        w.serialize(r).map_err(|e| FolderError::Format {
            path: path.to_owned(),
            detail: e.to_string(),
        })?;
    }
    let bytes = w.into_inner().map_err(|e| FolderError::Format {
        path: path.to_owned(),
        detail: e.to_string(),
    })?;
    write_atomic(path, &bytes)
}

/// Read CSV rows; errors name the file and row.
pub fn read_csv<T: DeserializeOwned>(path: &Path) -> Result<Vec<T>, FolderError> {
    let mut r = csv::Reader::from_path(path).map_err(|e| FolderError::Format {
        path: path.to_owned(),
        detail: e.to_string(),
    })?;
    r.deserialize()
        .enumerate()
        .map(|(i, row)| {
            row.map_err(|e| FolderError::Format {
                path: path.to_owned(),
                detail: format!("row {}: {e}", i + 1),
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_file_has_one_entry_and_one_path() {
        for (i, f) in FILES.iter().enumerate() {
            for g in &FILES[i + 1..] {
                assert_ne!(f.file, g.file, "{} and {}", f.path, g.path);
                assert_ne!(f.path, g.path);
            }
            assert!(!f.written_by.is_empty(), "{}: nothing writes it", f.path);
            assert!(!f.meaning.is_empty() && !f.path.starts_with('/'));
            assert_eq!(entry(f.file), f);
        }
    }

    #[test]
    fn the_paths_of_the_run_folder_come_from_the_table() {
        let run = RunDir::new("/r");
        let p = |s: &str| PathBuf::from(format!("/r/{s}"));
        let cases = [
            (run.scene(), "scene.toml"),
            (run.import(), "import.bin"),
            (run.loading_csv(), "loading.csv"),
            (run.loading_checkpoint(), "loading.bin"),
            (run.states_json(), "states.json"),
            (run.state("eta030"), "states/eta030.bin"),
            (
                run.probe_result("eta030", "d0007-total.json"),
                "probes/eta030/d0007-total.json",
            ),
            (run.probe_dir("eta030"), "probes/eta030"),
            (run.probe_csv("eta030"), "probes/eta030.csv"),
            (run.elastic_json(), "elastic.json"),
            (run.checks_json(), "checks.json"),
            (run.rotation_csv("eta030"), "rotation/eta030.csv"),
            (run.rotation_done(), "rotation/done.json"),
            (run.report_html(), "report.html"),
            (run.rotation_checkpoint("eta030"), "rotation/eta030.bin"),
            (run.imported_probes(), "imported-probes.csv"),
            (run.fits_json(), "fits.json"),
            (run.baselines_json(), "baselines.json"),
            (run.fit_errors_json(), "fit-errors.json"),
            (run.comparison_json(), "comparison.json"),
            (run.report_md(), "report.md"),
            (run.figures_dir(), "figures"),
            (run.tables_dir(), "tables"),
            (run.vtk_dir(), "vtk"),
            (run.timings_json(), "timings.json"),
            (run.export("eta030", "data"), "export/eta030.data"),
            (run.slurm_tasks(), "slurm/tasks.json"),
            (run.slurm_script(), "slurm/probe.sbatch"),
            (run.slurm_logs(), "slurm/logs"),
        ];
        for (got, want) in cases {
            assert_eq!(got, p(want));
        }
        assert_eq!(
            entry(File::VtkContacts).file_name(&["iso"]),
            "iso-contacts.vtu"
        );
        assert_eq!(entry(File::Figures).file_name(&[]), "figures");
    }

    #[test]
    #[should_panic(expected = "too few arguments")]
    fn a_placeholder_left_unfilled_is_refused() {
        RunDir::new("/r").path(File::ProbeTable, &[]);
    }

    #[test]
    #[should_panic(expected = "more arguments")]
    fn an_argument_without_a_placeholder_is_refused() {
        RunDir::new("/r").path(File::Fits, &["x"]);
    }

    #[test]
    fn a_missing_file_names_the_stage_that_makes_it() {
        let dir = tempfile::tempdir().unwrap();
        let run = RunDir::new(dir.path());
        for f in FILES {
            let args = vec!["s"; f.placeholders()];
            let err = run.require(f.file, &args).unwrap_err().to_string();
            let maker = f.written_by[0];
            assert!(
                err.contains(&format!("noncoax {}", maker.command())),
                "{}: {err}",
                f.path
            );
            assert!(err.contains("missing"), "{err}");
        }
        let err = run.require(File::Fits, &[]).unwrap_err().to_string();
        assert!(err.ends_with(&format!("run `noncoax fit {}`", dir.path().display())));
        std::fs::write(run.fits_json(), "[]").unwrap();
        assert_eq!(run.require(File::Fits, &[]).unwrap(), run.fits_json());
        let v: Vec<u8> = run.read_json(File::Fits, &[]).unwrap();
        assert!(v.is_empty());
    }
}
