//! Probes on a cluster: a Slurm job array whose task `i` runs batch `i` of
//! the run's probe tasks.
//!
//! `noncoax slurm plan RUN` (after `prepare`) writes `RUN/slurm/tasks.json`
//! (the batches) and `RUN/slurm/probe.sbatch` (the array script). Each array
//! task runs `noncoax probe RUN --task i`, which runs the probe runs of batch
//! `i` whose result file does not exist yet and writes each result
//! atomically, so a failed task is simply resubmitted. When the array is
//! done, `noncoax probe RUN` finds every result, runs nothing and writes the
//! tables; `fit` and `report` follow as for a local run. Results are the
//! same bytes as a local run's: every probe run is computed the same way
//! from the same checkpoint, wherever it runs.

use crate::set::{self, RunSet, SetTask};
use anyhow::{Context, Result, bail};
use probe::probes;
use run_folder::File;
use run_folder::RunDir;
use run_folder::{write_atomic, write_json};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The plan of a job array over the probe tasks of a run set (an
/// ensemble's name their seeds).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Plan<T = SetTask> {
    /// Probe runs per array task.
    pub batch: usize,
    /// The batches; array task `i` runs `batches[i]`.
    pub batches: Vec<Vec<T>>,
}

/// Options of the array script.
#[derive(Debug, Clone, PartialEq)]
pub struct ScriptOptions {
    /// Probe runs per array task.
    pub batch: usize,
    /// Slurm partition (none: the cluster's default).
    pub partition: Option<String>,
    /// Time limit of one array task, `HH:MM:SS`.
    pub time: String,
    /// Most array tasks running at once (none: no limit).
    pub max_parallel: Option<usize>,
}

/// Write the plan and the array script of a set; returns the script's
/// path. An ensemble gets one array over every seed's probes.
pub fn plan(set: &RunSet, opts: &ScriptOptions) -> Result<PathBuf> {
    let tasks = set::tasks(set)?;
    write_plan(&set.root, &tasks, &set.loaded.scene.name, opts)
}

/// Write the plan of `tasks` in `RUN/slurm/tasks.json` and the array script
/// that runs it (`noncoax probe RUN --task i`); returns the script's path.
pub fn write_plan<T: Serialize + Clone>(
    run: &RunDir,
    tasks: &[T],
    name: &str,
    opts: &ScriptOptions,
) -> Result<PathBuf> {
    if opts.batch == 0 {
        bail!("--batch must be at least 1");
    }
    let batches: Vec<Vec<T>> = tasks.chunks(opts.batch).map(<[T]>::to_vec).collect();
    let n = batches.len();
    write_json(
        &run.slurm_tasks(),
        &Plan {
            batch: opts.batch,
            batches,
        },
    )?;
    let exe = std::env::current_exe().context("locating the noncoax executable")?;
    let root = std::fs::canonicalize(run.root())
        .with_context(|| format!("resolving {}", run.root().display()))?;
    let logs = RunDir::new(&root).slurm_logs();
    std::fs::create_dir_all(&logs).with_context(|| format!("creating {}", logs.display()))?;
    let mut s = String::new();
    s.push_str("#!/bin/bash\n");
    s.push_str(&format!(
        "# Probes of {} as a job array: task i runs batch i of slurm/tasks.json.\n",
        root.display()
    ));
    s.push_str(&format!("#SBATCH --job-name=noncoax-{name}\n"));
    let limit = opts
        .max_parallel
        .map(|m| format!("%{m}"))
        .unwrap_or_default();
    s.push_str(&format!("#SBATCH --array=0-{}{limit}\n", n - 1));
    s.push_str("#SBATCH --ntasks=1\n#SBATCH --cpus-per-task=1\n");
    s.push_str(&format!("#SBATCH --time={}\n", opts.time));
    if let Some(p) = &opts.partition {
        s.push_str(&format!("#SBATCH --partition={p}\n"));
    }
    s.push_str(&format!("#SBATCH --output={}/%A_%a.out\n", logs.display()));
    s.push_str("set -euo pipefail\n");
    s.push_str(&format!(
        "exec {} --threads 1 probe {} --task \"$SLURM_ARRAY_TASK_ID\"\n",
        shell_quote(&exe),
        shell_quote(&root)
    ));
    let script = run.slurm_script();
    write_atomic(&script, s.as_bytes())?;
    Ok(script)
}

/// What a job array of a set will cost, from measured per-probe costs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Prediction {
    /// Probe runs in all.
    pub runs: usize,
    /// Array tasks.
    pub tasks: usize,
    /// Discs.
    pub discs: usize,
    /// Steps of one probe run (of a run with a direction; null probes run
    /// their fixed length).
    pub steps_per_run: f64,
    /// Where that figure comes from: `measured` (the mean of the runs this
    /// run already holds), `given` or `ramp` (the ramp alone: a lower
    /// bound).
    pub steps_from: String,
    /// One core's throughput assumed, particle-steps per second.
    pub core_rate: f64,
    /// Particle-steps of the whole array.
    pub particle_steps: f64,
    /// Core-hours of the whole array.
    pub core_hours: f64,
    /// Hours of the longest array task.
    pub task_hours: f64,
}

/// Predict the cost of the set's array with `batch` runs per task at
/// `core_rate` particle-steps per second per core. The steps of a probe run
/// are the mean of those the set already holds, else `steps_per_run`, else
/// the ramp alone.
pub fn predict(
    set: &RunSet,
    batch: usize,
    core_rate: f64,
    steps_per_run: Option<f64>,
) -> Result<Prediction> {
    if batch == 0 {
        bail!("--batch must be at least 1");
    }
    if !(core_rate.is_finite() && core_rate > 0.0) {
        bail!("--core-rate must be a positive number, got {core_rate}");
    }
    let scene = &set.loaded.scene;
    let tasks = set::tasks(set)?;
    let mut done: Vec<f64> = Vec::new();
    for t in tasks.iter().filter(|t| t.task.kind != probes::Kind::Null) {
        let run = &set.member(t.seed)?.run;
        if t.task.result_path(run).exists() {
            done.push(probes::read_result(run, &t.task)?.steps as f64);
        }
    }
    let (steps, from) = if !done.is_empty() {
        (done.iter().sum::<f64>() / done.len() as f64, "measured")
    } else if let Some(s) = steps_per_run {
        (s, "given")
    } else {
        (scene.probes.ramp_steps as f64, "ramp")
    };
    let cost = |t: &SetTask| match t.task.kind {
        probes::Kind::Null => probes::null_steps(scene) as f64,
        _ => steps,
    };
    let n = scene.packing.n as f64;
    let batches: Vec<f64> = tasks
        .chunks(batch)
        .map(|b| b.iter().map(cost).sum::<f64>() * n)
        .collect();
    let particle_steps: f64 = batches.iter().sum();
    let longest = batches.iter().copied().fold(0.0, f64::max);
    Ok(Prediction {
        runs: tasks.len(),
        tasks: batches.len(),
        discs: scene.packing.n,
        steps_per_run: steps,
        steps_from: from.into(),
        core_rate,
        particle_steps,
        core_hours: particle_steps / core_rate / 3600.0,
        task_hours: longest / core_rate / 3600.0,
    })
}

fn shell_quote(p: &Path) -> String {
    format!("'{}'", p.display().to_string().replace('\'', "'\\''"))
}

/// The job-array plan of a run folder or an ensemble root.
pub fn read_plan<T: serde::de::DeserializeOwned>(run: &RunDir) -> Result<Plan<T>> {
    Ok(run.read_json(File::SlurmTasks, &[])?)
}

/// Batch `index` of a plan.
pub fn batch<T>(plan: &Plan<T>, index: usize) -> Result<&[T]> {
    let batch = plan.batches.get(index).with_context(|| {
        format!(
            "task {index} is not in the plan ({} tasks, 0 to {})",
            plan.batches.len(),
            plan.batches.len().saturating_sub(1)
        )
    })?;
    Ok(batch)
}

/// Run batch `index` of the set's plan (the body of one array task).
pub fn run_batch(set: &RunSet, index: usize) -> Result<usize> {
    let plan: Plan = read_plan(&set.root)?;
    set::run_tasks(set, batch(&plan, index)?)
}

/// How far an array has got.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Status {
    /// Array tasks in the plan.
    pub tasks: usize,
    /// Array tasks whose probe runs have all finished.
    pub tasks_done: usize,
    /// Probe runs in the plan.
    pub runs: usize,
    /// Probe runs finished.
    pub runs_done: usize,
}

/// Count finished array tasks and probe runs.
pub fn status(set: &RunSet) -> Result<Status> {
    let plan: Plan = read_plan(&set.root)?;
    Ok(count(&plan, |t| {
        set::result_path(set, t).is_ok_and(|p| p.exists())
    }))
}

/// The array tasks and probe runs of `plan` that are `done`.
pub fn count<T>(plan: &Plan<T>, done: impl Fn(&T) -> bool) -> Status {
    Status {
        tasks: plan.batches.len(),
        tasks_done: plan.batches.iter().filter(|b| b.iter().all(&done)).count(),
        runs: plan.batches.iter().map(Vec::len).sum(),
        runs_done: plan.batches.iter().flatten().filter(|t| done(t)).count(),
    }
}

/// Submit the job-array script `script` with `sbatch`; its output.
pub fn submit(script: &Path) -> Result<String> {
    let out = std::process::Command::new("sbatch")
        .arg(script)
        .output()
        .context("running sbatch (is Slurm installed?)")?;
    if !out.status.success() {
        anyhow::bail!("sbatch failed: {}", String::from_utf8_lossy(&out.stderr));
    }
    Ok(String::from_utf8_lossy(&out.stdout).into_owned())
}
