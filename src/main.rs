//! The `noncoax` command line: runs the study's stages on a run folder or
//! an ensemble (the `study` crate), with the report drawn by the `report`
//! crate.

use interchange::probe_table as external;
use interchange::{export, import};
use scene::Loaded;
use scene::sweep::Plan;
use study::set::{self, Done, RunSet};
use study::{slurm, sweep};

use anyhow::{Context, Result};
use clap::{ArgGroup, Args, CommandFactory, Parser, Subcommand, ValueEnum};
use run_folder::RunDir;
use std::path::{Path, PathBuf};

#[derive(Parser)]
#[command(
    name = "noncoax",
    version,
    about = "Non-coaxial plastic flow of 2D granular assemblies: DEM, stress probes, flow-rule calibration",
    after_help = "A scene is an embedded name (`noncoax scene --list`) or a TOML file; every key is listed by `noncoax scene --print NAME`."
)]
struct Cli {
    /// Worker threads (default: all cores; for `bench`, 1). Results do not
    /// depend on it.
    #[arg(long, global = true, value_name = "N")]
    threads: Option<usize>,
    #[command(subcommand)]
    command: Command,
}

/// The scene and the run folder, given the same way to `study` and
/// `prepare`.
#[derive(Args)]
struct SceneArgs {
    /// Scene: an embedded name (quick, default, paper) or a TOML file.
    #[arg(long = "scene", value_name = "SCENE", default_value = "default")]
    scene: String,
    /// The scene, as a positional argument (the same as `--scene`).
    #[arg(value_name = "SCENE", conflicts_with = "scene")]
    scene_positional: Option<String>,
    /// Run folder (default runs/<scene name>, for an ensemble
    /// runs/<scene name>-ensemble).
    #[arg(long, value_name = "RUN")]
    out: Option<PathBuf>,
    /// An ensemble over several packings: a count N (seeds 1 to N) or a
    /// list (1,4,7); one run folder per seed under RUN/seeds/, combined in
    /// RUN/ensemble.json. Overrides the scene's `seeds`.
    #[arg(long, value_name = "SEEDS")]
    seeds: Option<String>,
    /// Probe the states already prepared in this run folder instead of
    /// preparing them again: the scene may differ from that run's only in
    /// the later stages (probes, fit, rotation, report); the prepared files
    /// are linked into the new run folder.
    #[arg(long, value_name = "RUN", conflicts_with = "seeds")]
    states_from: Option<PathBuf>,
}

impl SceneArgs {
    fn scene(&self) -> &str {
        self.scene_positional.as_deref().unwrap_or(&self.scene)
    }
}

/// `noncoax import`'s arguments.
#[derive(Args)]
struct ImportArgs {
    /// The file.
    file: PathBuf,
    /// Its format (default: from the extension, .csv, .data or .lmp,
    /// .txt).
    #[arg(long, value_enum)]
    format: Option<interchange::Format>,
    /// What the packing becomes.
    #[arg(long = "as", value_enum, default_value_t = import::ImportAs::State)]
    as_: import::ImportAs,
    /// The scene whose contact law, friction and stages the run takes
    /// (embedded name or TOML file); its disc count and radius range are
    /// replaced by the file's.
    #[arg(long, value_name = "SCENE", default_value = "default")]
    scene: String,
    /// The new run folder.
    #[arg(long, value_name = "RUN")]
    out: PathBuf,
    /// The largest overlap accepted, as a fraction of the smaller radius
    /// of the pair.
    #[arg(long, default_value_t = import::Tolerances::default().overlap)]
    overlap_tol: f64,
    /// The largest pressure of the imported overlaps accepted, as a
    /// multiple of the scene's p0 at its k̄ (above it the units differ).
    #[arg(long, default_value_t = import::Tolerances::default().pressure)]
    pressure_tol: f64,
    /// The stress the imported state relaxes at, `XX,YY,XY` (tension
    /// positive, the file's frame, the scene's units); default: the
    /// file's (the CSV export's `# stress` line), else that of the
    /// imported contact forces.
    #[arg(long, value_name = "XX,YY,XY", allow_hyphen_values = true)]
    stress: Option<String>,
}

/// `noncoax bench`'s arguments.
#[derive(Args)]
struct BenchArgs {
    /// Discs (spheres with `--dimension 3`).
    #[arg(long, default_value_t = 16000)]
    n: usize,
    /// 2: discs (the `default` scene's packing); 3: spheres (`quick3d`'s).
    #[arg(long, default_value_t = 2, value_parser = clap::value_parser!(u8).range(2..=3))]
    dimension: u8,
    /// Steps to time.
    #[arg(long, default_value_t = 2000)]
    steps: u64,
    /// Also time one thread in the same process and report the ratio.
    #[arg(long)]
    baseline: bool,
    /// Print one JSON line.
    #[arg(long)]
    json: bool,
    /// What each step measures.
    #[arg(long, value_enum, default_value_t = Measure::Plain)]
    request: Measure,
    /// Time the static elastic solve of the packing (the network's
    /// tangent, its factorizations and the condensation, on one core)
    /// instead of steps.
    #[arg(long)]
    elastic: bool,
    /// Also write the timed packing as a LAMMPS data file, to time LAMMPS
    /// on the same packing (`benches/lammps/`).
    #[arg(long, value_name = "FILE")]
    lammps: Option<PathBuf>,
    /// Also write the timed packing of spheres (`--dimension 3`) as a YADE
    /// state file, to time YADE on the same packing
    /// (`tools/yade/noncoax_probe3d.py state=FILE bench=STEPS`).
    #[arg(long, value_name = "FILE")]
    yade: Option<PathBuf>,
}

/// Another code's probe table for `fit --probes` (docs/import.md).
#[derive(Args)]
struct ProbeTableArgs {
    /// The probe table (CSV): per probe the state's stress and k̄, the
    /// achieved stress increment, the total strain increment and the
    /// elastic one (or `--compliance`).
    #[arg(long, value_name = "FILE")]
    probes: Option<PathBuf>,
    /// Each state's elastic compliance (CSV: state, c11 … c33, Mandel), in
    /// place of the table's elastic strains.
    #[arg(long, value_name = "FILE", requires = "probes")]
    compliance: Option<PathBuf>,
    /// The scene whose `[fit]` options the fit takes.
    #[arg(
        long,
        value_name = "SCENE",
        default_value = "default",
        requires = "probes"
    )]
    scene: String,
    /// Which sign of the table's stresses is positive.
    #[arg(long, value_enum, default_value_t = external::Sign::Tension, requires = "probes")]
    stress_sign: external::Sign,
    /// Which sign of the table's strains is positive.
    #[arg(long, value_enum, default_value_t = external::Sign::Tension, requires = "probes")]
    strain_sign: external::Sign,
    /// The table's shear strain: the tensor component ε_xy or the
    /// engineering γ_xy = 2ε_xy.
    #[arg(long, value_enum, default_value_t = external::Shear::Tensor, requires = "probes")]
    shear: external::Shear,
}

/// What each step of `bench` measures.
#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
enum Measure {
    /// Nothing beyond forces and motion.
    Plain,
    /// The contact moment, as under stress control.
    Stress,
    /// Stress, force balance and energies.
    All,
}

impl Measure {
    fn request(self) -> dem_core::Request {
        match self {
            Measure::Plain => dem_core::Request::NONE,
            Measure::Stress => dem_core::Request {
                moment: true,
                ..dem_core::Request::NONE
            },
            Measure::All => dem_core::Request::ALL,
        }
    }
}

#[derive(Subcommand)]
enum Command {
    /// The whole study: prepare, probe, fit, rotate (where the scene asks)
    /// and report, resuming where a previous run stopped.
    Study(SceneArgs),
    /// Make the packing, compact it, load it and store states.
    Prepare(SceneArgs),
    /// Stress-probe the stored states of a run (resumes).
    Probe {
        /// The run folder.
        run: PathBuf,
        /// Run only batch `TASK` of the run's job-array plan (`noncoax slurm
        /// plan`), without gathering the tables.
        #[arg(long)]
        task: Option<usize>,
    },
    /// Run the probes as a Slurm job array.
    Slurm {
        #[command(subcommand)]
        command: SlurmCommand,
    },
    /// Fit the flow rule and the baselines to the probes of a run, or, with
    /// `--probes`, to another code's probe table (into a new run folder).
    Fit {
        /// The run folder (with `--probes`: the folder to make).
        run: PathBuf,
        #[command(flatten)]
        table: ProbeTableArgs,
    },
    /// Rotate the principal stress axes of the stored states at constant p
    /// and q (the scene's `[rotation]`), resuming: RUN/rotation/<state>.csv.
    Rotate {
        /// The run folder.
        run: PathBuf,
    },
    /// Build the report of a run (figures, tables, VTK files, report.md,
    /// report.html) from its files.
    Report {
        /// The run folder.
        run: PathBuf,
        /// Then write the report's committed form into DIR: the run's JSON,
        /// TOML and CSV files, the tables, the figures as SVG, report.md
        /// pointing at them and report.html; no binaries, PNGs, VTK files
        /// or ensemble members.
        #[arg(long, value_name = "DIR")]
        for_commit: Option<PathBuf>,
    },
    /// Write a stored state's discs and cell for another code.
    Export {
        /// The run folder.
        run: PathBuf,
        /// The state (as in RUN/states.json: iso, eta015, …).
        state: String,
        /// File format.
        #[arg(long, value_enum, default_value_t = interchange::Format::Csv)]
        format: interchange::Format,
        /// Output file (default RUN/export/<state>.csv or .data); for
        /// `vtk` the folder of its three files (default RUN/export/<state>.vtk/).
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Read another code's packing (LAMMPS data, CSV, or the YADE snippet's
    /// text), check it and make it the packing of a new run folder:
    /// RUN/scene.toml and RUN/import.bin, which `prepare` compacts and
    /// loads (`--as packing`) or relaxes at its own stress as the state
    /// `imported` (`--as state`).
    Import(ImportArgs),
    /// Compare two runs probed on the same states, probe by probe and fit
    /// by fit (total, elastic and plastic strains; K1, K2, M̂1, N̂1; the
    /// elastic compliance): DIR/comparison.md, comparison.json,
    /// probes-<state>.csv, figures/.
    Compare {
        /// Run A (the reference).
        a: PathBuf,
        /// Run B.
        b: PathBuf,
        /// Output folder.
        #[arg(long)]
        out: PathBuf,
        /// Names of A and B in the tables and figures, as `A,B`.
        #[arg(long, default_value = "A,B")]
        labels: String,
    },
    /// Measure engine throughput on a dense packing (particle-steps per
    /// second), on `--threads` threads (default 1: the serial engine).
    Bench(BenchArgs),
    /// Sweep the accuracy knobs of a scene over several seeds and tabulate
    /// cost against accuracy (resumes).
    Tradeoff {
        /// The plan (TOML); default: the embedded plan.
        #[arg(long)]
        plan: Option<PathBuf>,
        /// Output folder.
        #[arg(long)]
        out: PathBuf,
    },
    /// Scenes: list the embedded ones, print one with every key, or write
    /// the reference of the keys.
    #[command(group(ArgGroup::new("what").required(true)))]
    Scene {
        /// Print a scene (embedded name or file) with every key, its value
        /// and a comment on its meaning, unit and accepted values.
        #[arg(long, value_name = "SCENE", group = "what")]
        print: Option<String>,
        /// List the embedded scenes.
        #[arg(long, group = "what")]
        list: bool,
        /// Print the reference of every key as Markdown (docs/scene.md).
        #[arg(long, group = "what")]
        markdown: bool,
    },
    /// Print a shell completion script.
    Completions {
        /// The shell.
        #[arg(value_enum)]
        shell: clap_complete::Shell,
    },
    /// Print the man page (roff), or write one page per command into a
    /// folder.
    Man {
        /// Folder for noncoax.1 and a page per subcommand.
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
    },
}

fn main() -> std::process::ExitCode {
    // The error and its causes on one line, without a backtrace whatever
    // RUST_BACKTRACE says: the messages name the file, field or stage.
    match run(Cli::parse()) {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("Error: {e:#}");
            std::process::ExitCode::FAILURE
        }
    }
}

#[derive(Subcommand)]
enum SlurmCommand {
    /// Write the job-array plan and sbatch script of a prepared run.
    Plan {
        /// The run folder.
        run: PathBuf,
        /// Probe runs per array task.
        #[arg(long, default_value_t = 8)]
        batch: usize,
        /// Slurm partition.
        #[arg(long)]
        partition: Option<String>,
        /// Time limit of one array task.
        #[arg(long, default_value = "04:00:00")]
        time: String,
        /// Most array tasks running at once.
        #[arg(long)]
        max_parallel: Option<usize>,
        /// Submit the array with sbatch.
        #[arg(long)]
        submit: bool,
        /// One core's throughput for the predicted cost, particle-steps per
        /// second (the default is conservative: this machine's cores ran the
        /// paper study's probe runs at 13.9 M each, docs/paper-scale.md).
        #[arg(long, default_value_t = 12e6)]
        core_rate: f64,
        /// Steps of one probe run for the predicted cost, where the run holds
        /// no finished probe run to measure it from (default: the ramp alone,
        /// a lower bound).
        #[arg(long)]
        steps_per_run: Option<f64>,
    },
    /// How many array tasks and probe runs are done.
    Status {
        /// The run folder.
        run: PathBuf,
        /// Print one JSON object (tasks, tasks_done, runs, runs_done).
        #[arg(long)]
        json: bool,
    },
}

fn warn_loading_rate(loaded: &Loaded) {
    if let Some(w) = loaded.scene.loading_rate_warning() {
        eprintln!("warning: {w}");
    }
}

/// Print each member's outcome of a stage, under its seed for an ensemble.
fn for_each<T>(set: &RunSet, out: &[(u64, T)], print: impl Fn(&T)) {
    for (seed, t) in out {
        if set.is_ensemble() {
            println!("seed {seed}:");
        }
        print(t);
    }
}

fn print_prepared(set: &RunSet, prepared: &[(u64, loading::Prepared)]) {
    let p0 = set.loaded.scene.p0();
    for (seed, prepared) in prepared {
        if set.is_ensemble() {
            println!("seed {seed}: {} states stored", prepared.states.len());
            continue;
        }
        if prepared.resumed_complete {
            println!("{}: states already prepared", set.root.root().display());
        }
        for s in &prepared.states {
            println!(
                "{:>8}  η {:.4}  p/p0 {:.5}  porosity {:.4}  z {:.3} ({:.3} w/o rattlers)  a {:.3}  steps {}  {}",
                s.name,
                s.eta,
                s.p / p0,
                s.porosity,
                s.coordination,
                s.coordination_no_rattlers,
                s.anisotropy,
                s.steps,
                if s.converged {
                    "converged"
                } else {
                    "NOT CONVERGED"
                }
            );
        }
    }
}

fn print_checks(checks: &[probe::probes::Checks]) {
    for c in checks {
        let f = |v: Option<f64>| v.map_or("-".to_owned(), |v| format!("{v:.4}"));
        println!(
            "{:>8}  η {:.3}  elastic R² {}  asymmetry {}  homogeneity {}  drift {}  converged {}/{}",
            c.state,
            c.eta,
            f(c.elastic_r2),
            f(c.elastic_asymmetry),
            f(c.homogeneity_ratio),
            f(c.null_drift_ratio),
            c.n_converged,
            c.n_probes
        );
    }
}

fn print_fits(fits: &[calib::FitRow]) {
    for f in fits {
        println!(
            "{:>8}  η {:.3}  K1·k̄ {:.4}  K2·k̄ {:.4}  K2/K1 {:.3}  M1 [{:.3}, {:.3}, {:.3}]  N1 [{:.3}, {:.3}, {:.3}]",
            f.state,
            f.eta.unwrap_or(0.0),
            f.k1_kbar,
            f.k2_kbar,
            f.k2_over_k1,
            f.m1[0],
            f.m1[1],
            f.m1[2],
            f.n1[0],
            f.n1[1],
            f.n1[2]
        );
    }
}

fn print_rotations(out: &[loading::rotation::Outcome]) {
    for o in out {
        let Some(last) = o.rows.last() else { continue };
        let worst = o.rows.iter().map(|r| r.stress_error).fold(0.0, f64::max);
        println!(
            "{:>8}  θ {:.1}°  {} rows  {} steps  ε ({:.3e}, {:.3e}, {:.3e})  fabric axis {:.1}°  a {:.3}  largest stress error {:.1e}·p{}",
            o.state,
            last.theta_deg,
            o.rows.len(),
            last.step,
            last.eps_xx,
            last.eps_yy,
            last.eps_xy,
            last.fabric_axis_deg,
            last.anisotropy,
            worst,
            if o.ran == 0 { "  (already done)" } else { "" }
        );
    }
}

fn print_report(r: &report::Report) {
    println!(
        "report: {} ({} files in {:.1} s)",
        r.markdown.display(),
        r.files.len(),
        r.seconds
    );
}

/// An ensemble's combined statistics (nothing for a single run).
fn print_ensemble(set: &RunSet) -> Result<()> {
    if !set.is_ensemble() {
        return Ok(());
    }
    let r: results::ensemble::EnsembleResult =
        set.root.read_json(run_folder::File::EnsembleResult, &[])?;
    let f = |s: Option<&results::stats::Stat>| match s {
        Some(results::stats::Stat {
            mean: Some(m),
            std: Some(sd),
            ..
        }) => format!("{m:.4} ± {sd:.4}"),
        Some(results::stats::Stat { mean: Some(m), .. }) => format!("{m:.4}"),
        _ => "-".into(),
    };
    for s in r.states.iter().filter(|s| !s.fitted.is_empty()) {
        println!(
            "{:>8}  η {}  seeds {}/{}  K1·k̄ {}  K2·k̄ {}  K2/K1 {}",
            s.state,
            f(s.get("eta")),
            s.fitted.len(),
            s.seeds.len(),
            f(s.get("k1_kbar")),
            f(s.get("k2_kbar")),
            f(s.get("k2_over_k1"))
        );
    }
    for x in &r.failures {
        println!("seed {} state {} not fitted: {}", x.seed, x.state, x.error);
    }
    Ok(())
}

fn run(cli: Cli) -> Result<()> {
    if let Some(n) = cli.threads {
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build_global()
            .context("setting up the thread pool")?;
    }
    match cli.command {
        Command::Study(args) => study(&args),
        Command::Prepare(args) => prepare(&args),
        Command::Probe { run, task } => probe(&run, task),
        Command::Slurm { command } => slurm(command),
        Command::Fit { run, table } => fit(&run, &table),
        Command::Rotate { run } => rotate(&run),
        Command::Report { run, for_commit } => report(&run, for_commit.as_deref()),
        Command::Compare { a, b, out, labels } => compare(a, b, &out, &labels),
        Command::Export {
            run,
            state,
            format,
            out,
        } => export_state(RunDir::new(run), &state, format, out),
        Command::Import(args) => import_packing(&args),
        Command::Bench(args) => bench(&args, cli.threads.unwrap_or(1)),
        Command::Tradeoff { plan, out } => tradeoff(plan.as_deref(), &out),
        Command::Scene {
            print,
            list,
            markdown,
        } => {
            let text = match (print, list, markdown) {
                (Some(name), _, _) => scene::loaded::scene_listing(&name)?,
                (None, true, _) => scene::loaded::scene_list()?,
                (None, false, true) => scene::loaded::scene_reference()?,
                (None, false, false) => String::new(),
            };
            print!("{text}");
            Ok(())
        }
        Command::Completions { shell } => {
            let out = &mut std::io::stdout();
            clap_complete::generate(shell, &mut Cli::command(), "noncoax", out);
            Ok(())
        }
        Command::Man { out } => man(out),
    }
}

/// `noncoax study`.
fn study(args: &SceneArgs) -> Result<()> {
    let (loaded, set) = open_set(args)?;
    let what = if set.is_ensemble() {
        format!(
            "ensemble of scene `{}` over seeds {:?}",
            loaded.scene.name, set.loaded.scene.seeds
        )
    } else {
        format!("study of scene `{}`", loaded.scene.name)
    };
    println!("{what} in {}", set.root.root().display());
    warn_loading_rate(&loaded);
    let show = |d: &Done<'_>| match d {
        Done::Prepared(p) => print_prepared(&set, p),
        Done::Probed(c) => for_each(&set, c, |c| print_checks(c)),
        Done::Fitted(f) => for_each(&set, f, |f| print_fits(f)),
        Done::Rotated(r) => for_each(&set, r, |r| print_rotations(r)),
        Done::Reported(_) => {}
        Done::Skipped(why) => println!("{why}"),
    };
    let options = set::StudyOptions {
        report: true,
        on_stage: Some(&show),
    };
    let outcome = set::study(&set, &options)?;
    let times: Vec<String> = outcome
        .times
        .iter()
        .map(|(stage, s)| format!("{stage} {s:.1} s"))
        .collect();
    println!("wall time: {}", times.join(", "));
    print_ensemble(&set)?;
    if let Some(r) = &outcome.report {
        print_report(r);
    }
    Ok(())
}

/// `noncoax prepare`.
fn prepare(args: &SceneArgs) -> Result<()> {
    let (loaded, set) = open_set(args)?;
    warn_loading_rate(&loaded);
    let prepared = set::prepare(&set).context("prepare")?;
    print_prepared(&set, &prepared);
    Ok(())
}

/// `noncoax probe`: every probe of the run, or one job-array task's.
fn probe(run: &Path, task: Option<usize>) -> Result<()> {
    let set = RunSet::open(run)?;
    match task {
        None => for_each(&set, &set::probe(&set)?, |c| print_checks(c)),
        Some(i) => println!("task {i}: ran {} probe runs", slurm::run_batch(&set, i)?),
    }
    Ok(())
}

/// `noncoax fit`, with `--probes` from another code's probe table first.
fn fit(run: &Path, table: &ProbeTableArgs) -> Result<()> {
    if let Some(probes) = &table.probes {
        let loaded = scene::load_scene(&table.scene)?;
        let convention = external::Convention {
            stress: table.stress_sign,
            strain: table.strain_sign,
            shear: table.shear,
        };
        let compliance = table.compliance.as_deref();
        let out = RunDir::new(run);
        let states = external::write_run(probes, compliance, &convention, &loaded, &out)?;
        println!(
            "{}: {} states from {}",
            run.display(),
            states.len(),
            probes.display()
        );
    }
    let set = RunSet::open(run)?;
    for_each(&set, &set::fit(&set)?, |f| print_fits(f));
    Ok(())
}

/// `noncoax rotate`.
fn rotate(run: &Path) -> Result<()> {
    let set = RunSet::open(run)?;
    for_each(&set, &set::rotate(&set)?, |r| print_rotations(r));
    Ok(())
}

/// `noncoax report`.
fn report(run: &Path, for_commit: Option<&Path>) -> Result<()> {
    let set = RunSet::open(run)?;
    let r = set::report(&set)?;
    print_ensemble(&set)?;
    print_report(&r);
    if let Some(dir) = for_commit {
        let files = report::commit::write(&set.root, dir)?;
        println!("committed form: {} ({} files)", dir.display(), files.len());
    }
    Ok(())
}

/// `noncoax export`.
fn export_state(
    run: RunDir,
    state: &str,
    format: interchange::Format,
    out: Option<PathBuf>,
) -> Result<()> {
    let out = out.unwrap_or_else(|| export::default_path(&run, state, format));
    export::export(&run, state, format, &out)?;
    println!("{}", out.display());
    Ok(())
}

/// `noncoax tradeoff`.
fn tradeoff(plan: Option<&Path>, out: &Path) -> Result<()> {
    let rows = sweep::tradeoff(&Plan::read(plan)?, out)?;
    println!(
        "{} settings; table in {}",
        rows.len(),
        out.join("tradeoff.md").display()
    );
    Ok(())
}

/// `noncoax compare`.
fn compare(a: PathBuf, b: PathBuf, out: &Path, labels: &str) -> Result<()> {
    let Some((la, lb)) = labels.split_once(',') else {
        anyhow::bail!("--labels {labels}: give two names as A,B");
    };
    let c = report::compare::write(&RunDir::new(a), &RunDir::new(b), (la, lb), out)?;
    for s in &c.states {
        println!(
            "{:>8}  {} probes  K1 {lb}/{la} {:.3}  K2 {:.3}  M1 Δ {:.3}  plastic strain rms {:.3}  elastic {:.3}",
            s.state,
            s.paired,
            s.k1_ratio,
            s.k2_ratio,
            s.m1_difference,
            s.plastic.relative_rms,
            s.elastic.relative_rms
        );
    }
    println!("{}", out.join("comparison.md").display());
    Ok(())
}

/// `noncoax import`.
fn import_packing(args: &ImportArgs) -> Result<()> {
    let file = &args.file;
    let format = match args.format {
        Some(f) => f,
        None => interchange::Format::of_path(file)?,
    };
    let loaded = scene::load_scene(&args.scene)?;
    let stress = args
        .stress
        .as_deref()
        .map(|t| t.parse().map_err(|e| anyhow::anyhow!("--stress {t}: {e}")))
        .transpose()?;
    let tol = import::Tolerances {
        overlap: args.overlap_tol,
        pressure: args.pressure_tol,
        stress,
        ..import::Tolerances::default()
    };
    let run = RunDir::new(&args.out);
    let done = import::import(file, format, &loaded.scene, args.as_, &run, &tol)?;
    let c = &done.checked;
    println!(
        "{}: {} discs, {} contacts, largest overlap {:.3e} of a radius, p = {:.3e}·k̄ (tangential forces start at zero)",
        file.display(),
        done.scene.packing.n,
        c.contacts,
        c.max_overlap,
        c.p_over_kbar
    );
    if args.as_ == import::ImportAs::State {
        let t = c.target;
        println!(
            "relaxes at {} stress [{:.6e}, {:.6e}, {:.6e}] (xx, yy, xy)",
            c.target_from, t.xx, t.yy, t.xy
        );
    }
    println!(
        "{}: next `noncoax prepare {} --out {}`",
        run.root().display(),
        run.scene().display(),
        run.root().display()
    );
    Ok(())
}

/// `noncoax man`: the page on standard output, or one page per command
/// into a folder.
fn man(out: Option<PathBuf>) -> Result<()> {
    let Some(dir) = out else {
        return clap_mangen::Man::new(Cli::command())
            .render(&mut std::io::stdout())
            .context("writing the man page");
    };
    std::fs::create_dir_all(&dir).with_context(|| format!("creating {}", dir.display()))?;
    clap_mangen::generate_to(Cli::command(), &dir)
        .with_context(|| format!("writing the man pages into {}", dir.display()))?;
    println!("{}", dir.display());
    Ok(())
}

/// `noncoax slurm`.
fn slurm(command: SlurmCommand) -> Result<()> {
    match command {
        SlurmCommand::Plan {
            run,
            batch,
            partition,
            time,
            max_parallel,
            submit,
            core_rate,
            steps_per_run,
        } => {
            let set = RunSet::open(&run)?;
            let p = slurm::predict(&set, batch, core_rate, steps_per_run)?;
            println!(
                "predicted: {} probe runs in {} tasks, {:.0} steps per run ({}) × {} discs = {:.2e} particle-steps: {:.1} core-hours at {:.1} M per second per core; the longest task {:.2} h",
                p.runs,
                p.tasks,
                p.steps_per_run,
                p.steps_from,
                p.discs,
                p.particle_steps,
                p.core_hours,
                p.core_rate / 1e6,
                p.task_hours
            );
            let options = slurm::ScriptOptions {
                batch,
                partition,
                time,
                max_parallel,
            };
            let script = slurm::plan(&set, &options)?;
            println!("wrote {}", script.display());
            if submit {
                print!("{}", slurm::submit(&script)?);
            } else {
                println!("submit with: sbatch {}", script.display());
            }
            Ok(())
        }
        SlurmCommand::Status { run, json } => {
            let s = slurm::status(&RunSet::open(&run)?)?;
            if json {
                println!("{}", serde_json::to_string(&s)?);
            } else {
                println!(
                    "{}/{} array tasks done, {}/{} probe runs",
                    s.tasks_done, s.tasks, s.runs_done, s.runs
                );
            }
            Ok(())
        }
    }
}

/// The run set of `study` and `prepare` ([`set::open_study`]).
fn open_set(args: &SceneArgs) -> Result<(Loaded, RunSet)> {
    let loaded = scene::load_scene(args.scene())?;
    let (set, linked) = set::open_study(
        &loaded,
        args.seeds.as_deref(),
        args.out.as_deref(),
        args.states_from.as_deref(),
    )?;
    if let (true, Some(from)) = (linked, &args.states_from) {
        println!(
            "{}: the states of {} (linked)",
            set.root.root().display(),
            from.display()
        );
    }
    Ok((loaded, set))
}

/// `noncoax bench`: the engine's throughput, or with `--elastic` the
/// static solve's time.
fn bench(args: &BenchArgs, threads: usize) -> Result<()> {
    if args.elastic {
        return bench_static(args.n, args.json);
    }
    let (n, steps, base, request) = (args.n, args.steps, args.baseline, args.request.request());
    if let Some(file) = &args.lammps {
        bench_lammps(args, file)?;
    }
    if let Some(file) = &args.yade {
        bench_yade(args, file)?;
    }
    let m = if args.dimension == 3 {
        loading::bench::measure_in::<dem_core::Three, 6>(n, steps, threads, base, request)?
    } else {
        loading::bench::measure(n, steps, threads, base, request)?
    };
    if args.json {
        println!("{}", serde_json::to_string(&serde_json::to_value(&m)?)?);
        return Ok(());
    }
    let t = &m.throughput;
    println!(
        "n {}  threads {}  {:.2} M particle-steps/s  ({} steps in {:.2} s, coordination {:.2}, {} rebuilds; forces {:.0} %, integrate {:.0} %, neighbours {:.0} %)",
        t.n,
        t.threads,
        t.particle_steps_per_s / 1e6,
        t.steps,
        t.wall_s,
        t.coordination,
        t.rebuilds,
        100.0 * t.forces_share,
        100.0 * t.integrate_share,
        100.0 * t.neighbours_share
    );
    if let (Some(b), Some(x)) = (m.baseline_particle_steps_per_s, m.speedup) {
        println!(
            "one thread: {:.2} M particle-steps/s; speedup {x:.2}",
            b / 1e6
        );
    }
    Ok(())
}

/// `noncoax bench --lammps FILE`: the benchmark packing as a LAMMPS data
/// file.
fn bench_lammps(args: &BenchArgs, file: &Path) -> Result<()> {
    let dir = loading::bench::cache_dir();
    let scene = loading::bench::scene_in(args.dimension, args.n);
    let title = format!("the benchmark packing of noncoax bench --n {}", args.n);
    let density = scene.packing.density;
    let text = if args.dimension == 3 {
        let a = loading::bench::packing_in::<dem_core::Three, 6>(args.n, &dir)?;
        interchange::lammps3d::write(&a, &title, density)?
    } else {
        interchange::lammps::write(&loading::bench::packing(args.n, &dir)?, &title, density)?
    };
    run_folder::write_atomic(file, text.as_bytes())?;
    eprintln!("wrote {}", file.display());
    Ok(())
}

/// `noncoax bench --dimension 3 --yade FILE`: the benchmark packing of
/// spheres as a YADE state file (no probe plan).
fn bench_yade(args: &BenchArgs, file: &Path) -> Result<()> {
    if args.dimension != 3 {
        anyhow::bail!("--yade writes a packing of spheres: give --dimension 3");
    }
    let dir = loading::bench::cache_dir();
    let a = loading::bench::packing_in::<dem_core::Three, 6>(args.n, &dir)?;
    let title = format!(
        "the benchmark packing of noncoax bench --dimension 3 --n {}",
        args.n
    );
    let y = interchange::yade3d::state_file(&a, "bench", &title, Vec::new());
    run_folder::write_atomic(file, serde_json::to_string(&y)?.as_bytes())?;
    eprintln!("wrote {}", file.display());
    Ok(())
}

/// `noncoax bench --elastic`.
fn bench_static(n: usize, json: bool) -> Result<()> {
    let t = probe::elastic::time_static(n)?;
    if json {
        println!("{}", serde_json::to_string(&serde_json::to_value(t)?)?);
        return Ok(());
    }
    println!(
        "{n} discs: {} unknowns, {} contacts, {} rattlers; tangent {:.3} s, factorizations and condensation {:.3} s, total {:.3} s (one core); condition {:.1e}, residual {:.1e}",
        t.unknowns,
        t.contacts,
        t.rattlers,
        t.build_s,
        t.solve_s,
        t.total_s,
        t.condition,
        t.residual
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_command_line_definitions_are_consistent() {
        Cli::command().debug_assert();
    }

    #[test]
    fn study_and_prepare_take_the_scene_the_same_ways() {
        for cmd in ["study", "prepare"] {
            for args in [
                vec!["noncoax", cmd, "quick", "--out", "r"],
                vec!["noncoax", cmd, "--scene", "quick", "--out", "r"],
            ] {
                let cli = Cli::try_parse_from(&args).unwrap();
                let (Command::Study(a) | Command::Prepare(a)) = cli.command else {
                    panic!("{args:?}")
                };
                assert_eq!(
                    (a.scene(), a.out.as_deref()),
                    ("quick", Some(Path::new("r")))
                );
            }
            let Ok(Cli {
                command: Command::Study(a) | Command::Prepare(a),
                ..
            }) = Cli::try_parse_from(["noncoax", cmd])
            else {
                panic!("{cmd} without a scene")
            };
            assert_eq!(a.scene(), "default");
            assert!(
                Cli::try_parse_from(["noncoax", cmd, "quick", "--scene", "paper"]).is_err(),
                "{cmd}: two scenes accepted"
            );
        }
    }

    #[test]
    fn enum_options_list_their_choices_and_refuse_others() {
        let mut cmd = Cli::command();
        let bench = cmd.find_subcommand_mut("bench").unwrap().render_long_help();
        let text = bench.to_string();
        for word in ["plain", "stress", "all"] {
            assert!(text.contains(word), "{text}");
        }
        assert!(Cli::try_parse_from(["noncoax", "bench", "--request", "some"]).is_err());
        assert!(
            Cli::try_parse_from(["noncoax", "export", "r", "iso", "--format", "paraview"]).is_err()
        );
        let cli =
            Cli::try_parse_from(["noncoax", "export", "r", "iso", "--format", "lammps"]).unwrap();
        assert!(matches!(
            cli.command,
            Command::Export {
                format: interchange::Format::Lammps,
                ..
            }
        ));
        // One thread option, for every command.
        assert!(Cli::try_parse_from(["noncoax", "bench", "--engine-threads", "2"]).is_err());
        let cli = Cli::try_parse_from(["noncoax", "bench", "--threads", "2"]).unwrap();
        assert_eq!(cli.threads, Some(2));
    }
}
