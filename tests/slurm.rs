//! The job-array path without Slurm: `slurm plan` writes the batches and the
//! array script, `probe --task i` runs batch `i` (as the script does for
//! array task `i`), `slurm status` counts, and the gathered tables are those
//! of a local run. (`tests/slurm.sh` runs the same on a real one-node
//! cluster.)

use probe::probes::{self, Task};
use run_folder::RunDir;
use run_folder::read_json;
use scene::Scene;
use std::path::Path;
use std::process::Command;

use crate::common;

/// The plan as `slurm plan` writes it.
#[derive(serde::Deserialize)]
struct Plan {
    batch: usize,
    batches: Vec<Vec<Task>>,
}

use common::{failed, noncoax, ok};

fn status(run: &Path) -> String {
    ok(&noncoax(&["slurm", "status", run.to_str().unwrap()]))
        .trim()
        .to_owned()
}

#[test]
fn a_planned_array_run_task_by_task_gives_the_local_tables() {
    let tmp = tempfile::tempdir().unwrap();
    let scene: Scene = common::small_scene("array", 300, &[0.3]);
    let file = common::write_scene(tmp.path(), &scene);
    let (array, local) = (tmp.path().join("array"), tmp.path().join("local"));
    let (a, l) = (array.to_str().unwrap(), local.to_str().unwrap());

    // Before prepare there is nothing to plan, and no plan to report on.
    let err = failed(&noncoax(&["slurm", "plan", a]));
    assert!(err.contains("not a run folder"), "{err}");
    ok(&noncoax(&["prepare", file.to_str().unwrap(), "--out", a]));
    common::copy_dir(&array, &local);
    let err = failed(&noncoax(&["slurm", "status", a]));
    assert!(
        err.contains("slurm/tasks.json missing") && err.contains("noncoax slurm plan"),
        "{err}"
    );
    let err = failed(&noncoax(&["probe", a, "--task", "0"]));
    assert!(err.contains("slurm plan"), "{err}");
    let err = failed(&noncoax(&["slurm", "plan", a, "--batch", "0"]));
    assert!(err.contains("--batch"), "{err}");

    // The plan: the run's probe tasks in order, in batches of 6.
    let out = ok(&noncoax(&[
        "slurm",
        "plan",
        a,
        "--batch",
        "6",
        "--time",
        "00:10:00",
        "--partition",
        "short",
        "--max-parallel",
        "2",
    ]));
    let run = RunDir::new(&array);
    let records = loading::stored_states(&run).unwrap();
    let tasks = probes::tasks(&scene, &probes::probed_states(&scene, &records));
    assert_eq!(
        tasks.len(),
        20,
        "9 directions × 2 twins, a doubled one, a null probe"
    );
    let plan: Plan = read_json(&array.join("slurm").join("tasks.json")).unwrap();
    assert_eq!(plan.batch, 6);
    assert_eq!(
        plan.batches.iter().map(Vec::len).collect::<Vec<_>>(),
        [6, 6, 6, 2]
    );
    assert_eq!(plan.batches.concat(), tasks);
    let script_path = array.join("slurm").join("probe.sbatch");
    assert!(out.contains(&script_path.display().to_string()), "{out}");
    assert!(out.contains("submit with: sbatch"), "{out}");
    let script = std::fs::read_to_string(&script_path).unwrap();
    let root = std::fs::canonicalize(&array).unwrap();
    for line in [
        "#SBATCH --array=0-3%2",
        "#SBATCH --time=00:10:00",
        "#SBATCH --partition=short",
        "#SBATCH --job-name=noncoax-array",
        &format!("#SBATCH --output={}/slurm/logs/%A_%a.out", root.display()),
        &format!("probe '{}' --task \"$SLURM_ARRAY_TASK_ID\"", root.display()),
    ] {
        assert!(
            script.lines().any(|l| l.contains(line)),
            "no `{line}` in\n{script}"
        );
    }
    assert!(array.join("slurm").join("logs").is_dir());
    assert_eq!(status(&array), "0/4 array tasks done, 0/20 probe runs");

    // One array task: its batch, and nothing else.
    let out = ok(&noncoax(&["--threads", "1", "probe", a, "--task", "1"]));
    assert_eq!(out.trim(), "task 1: ran 6 probe runs");
    for (i, batch) in plan.batches.iter().enumerate() {
        for t in batch {
            assert_eq!(t.result_path(&run).exists(), i == 1, "{t:?}");
        }
    }
    assert_eq!(status(&array), "1/4 array tasks done, 6/20 probe runs");
    // The predicted cost: before any run, the ramp alone (a lower bound);
    // now, the mean steps of the runs done, which settle after the ramp.
    let ramp = scene.probes.ramp_steps as f64;
    let nulls = 4.0 * ramp;
    let mut before = scene.clone();
    before.name = "before".into();
    let fresh = tmp.path().join("fresh");
    ok(&noncoax(&[
        "prepare",
        common::write_scene(tmp.path(), &before).to_str().unwrap(),
        "--out",
        fresh.to_str().unwrap(),
    ]));
    let p = study::slurm::predict(&study::RunSet::open(&fresh).unwrap(), 6, 1e7, None).unwrap();
    assert_eq!((p.runs, p.tasks, p.steps_from.as_str()), (20, 4, "ramp"));
    let expect = 300.0 * (19.0 * ramp + nulls);
    assert!((p.particle_steps - expect).abs() < 1e-6 * expect, "{p:?}");
    assert!((p.core_hours - expect / 1e7 / 3600.0).abs() < 1e-12);
    let given = study::slurm::predict(
        &study::RunSet::open(&fresh).unwrap(),
        6,
        1e7,
        Some(3.0 * ramp),
    )
    .unwrap();
    assert_eq!(given.steps_from, "given");
    assert!(given.particle_steps > p.particle_steps);
    let m = study::slurm::predict(&study::RunSet::open(run.root()).unwrap(), 6, 1e7, None).unwrap();
    assert_eq!(m.steps_from, "measured");
    assert!(m.steps_per_run > ramp, "{m:?}");
    assert!(m.task_hours <= m.core_hours && m.task_hours > 0.0);
    assert!(
        study::slurm::predict(&study::RunSet::open(run.root()).unwrap(), 6, 0.0, None).is_err()
    );
    // A resubmitted task finds its work done.
    let out = ok(&noncoax(&["probe", a, "--task", "1"]));
    assert_eq!(out.trim(), "task 1: ran 0 probe runs");
    let err = failed(&noncoax(&["probe", a, "--task", "4"]));
    assert!(
        err.contains("task 4 is not in the plan (4 tasks, 0 to 3)"),
        "{err}"
    );

    // The script's own command runs an array task (Slurm sets the index).
    let out = Command::new("bash")
        .arg(&script_path)
        .env("SLURM_ARRAY_TASK_ID", "3")
        .output()
        .unwrap();
    assert_eq!(ok(&out).trim(), "task 3: ran 2 probe runs");
    for i in ["0", "2"] {
        ok(&noncoax(&["probe", a, "--task", i]));
    }
    assert_eq!(status(&array), "4/4 array tasks done, 20/20 probe runs");

    // Gathering finds every result and runs nothing; the tables are those
    // of the same probes run locally, byte for byte.
    let out = noncoax(&["probe", a]);
    ok(&out);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!err.contains("ran "), "the gathering ran probes: {err}");
    ok(&noncoax(&["probe", l]));
    let table = |root: &Path| std::fs::read(root.join("probes").join("eta030.csv")).unwrap();
    assert!(
        table(&array) == table(&local),
        "array and local tables differ"
    );
}
