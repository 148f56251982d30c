//! Seed ensembles on a small scene: each member is the run a study of that
//! seed alone makes, an interrupted ensemble resumes to the same results,
//! the job array covers every seed's probes, and a seed whose fit fails is
//! reported without stopping the others.

use results::ensemble::EnsembleResult;
use run_folder::read_json;
use scene::Scene;
use std::path::{Path, PathBuf};
use study::ensemble;
use study::set::SetTask;

use crate::common;

use common::{failed, noncoax, ok};

/// Three hundred discs, two stored states, nine directions.
fn scene() -> Scene {
    common::small_scene("ens", 300, &[0.15, 0.3])
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// The files of a run folder that hold its results: states, probe tables,
/// checks, elastic tensors and fits.
fn results(run: &Path) -> Vec<(String, Vec<u8>)> {
    let mut files = vec![
        "scene.toml".to_owned(),
        "states.json".into(),
        "checks.json".into(),
        "elastic.json".into(),
        "fits.json".into(),
        "baselines.json".into(),
        "fit-errors.json".into(),
    ];
    let mut tables: Vec<String> = std::fs::read_dir(run.join("probes"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".csv"))
        .map(|n| format!("probes/{n}"))
        .collect();
    tables.sort();
    assert!(tables.len() >= 2, "{tables:?}");
    files.extend(tables);
    files
        .into_iter()
        .map(|f| {
            let bytes = std::fs::read(run.join(&f))
                .unwrap_or_else(|e| panic!("{}/{f}: {e}", run.display()));
            (f, bytes)
        })
        .collect()
}

fn assert_same_results(a: &Path, b: &Path) {
    for ((f, x), (_, y)) in results(a).into_iter().zip(results(b)) {
        assert!(
            x == y,
            "{f} differs between {} and {}:\n{}\n{}",
            a.display(),
            b.display(),
            String::from_utf8_lossy(&x),
            String::from_utf8_lossy(&y)
        );
    }
}

/// The probe results of every seed (`RUN/seeds/*/probes/*/*.json`).
fn probe_results(root: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    for seed in std::fs::read_dir(root.join("seeds")).unwrap() {
        for state in std::fs::read_dir(seed.unwrap().path().join("probes")).unwrap() {
            let state = state.unwrap().path();
            if state.is_dir() {
                for f in std::fs::read_dir(&state).unwrap() {
                    out.push(f.unwrap().path());
                }
            }
        }
    }
    out.sort();
    out
}

#[test]
fn each_seed_of_an_ensemble_is_its_own_study_and_an_interrupted_ensemble_resumes_to_the_same() {
    let tmp = tempfile::tempdir().unwrap();
    let sc = scene();
    let file = common::write_scene(tmp.path(), &sc);
    let root = tmp.path().join("ens");

    // The ensemble of seeds 2 and 5 on two threads.
    let out = ok(&noncoax(&[
        "--threads",
        "2",
        "study",
        s(&file),
        "--seeds",
        "2,5",
        "--out",
        s(&root),
    ]));
    assert!(out.contains("over seeds [2, 5]"), "{out}");
    for f in [
        "ensemble.toml",
        "ensemble.json",
        "report.md",
        "timings.json",
    ] {
        assert!(root.join(f).exists(), "no {f}");
    }
    for f in [
        "ensemble-fits.csv",
        "ensemble-values.csv",
        "ensemble-scatter.csv",
    ] {
        assert!(root.join("tables").join(f).exists(), "no tables/{f}");
    }
    assert!(root.join("figures").join("ensemble-fits.png").exists());

    // Each seed alone, on one thread: the same results, byte for byte.
    for seed in [2u64, 5] {
        let mut one = sc.clone();
        one.seed = seed;
        let dir = tmp.path().join(format!("single{seed}"));
        std::fs::create_dir_all(&dir).unwrap();
        let f = common::write_scene(&dir, &one);
        let single = tmp.path().join(format!("s{seed}"));
        ok(&noncoax(&[
            "--threads",
            "1",
            "study",
            s(&f),
            "--out",
            s(&single),
        ]));
        assert_same_results(&ensemble::member_dir(&root, seed), &single);
        assert!(single.join("report.md").exists());
        assert!(ensemble::member_dir(&root, seed).join("report.md").exists());
    }

    // ensemble.json holds each seed's fitted values and their statistics.
    let r: EnsembleResult = read_json(&root.join("ensemble.json")).unwrap();
    assert_eq!((r.seeds.as_slice(), r.discs), (&[2, 5][..], 300));
    assert!(r.failures.is_empty(), "{:?}", r.failures);
    let fitted: Vec<_> = r.states.iter().filter(|s| !s.fitted.is_empty()).collect();
    assert_eq!(
        fitted.iter().map(|s| s.state.as_str()).collect::<Vec<_>>(),
        ["eta015", "eta030"]
    );
    for st in &fitted {
        let k1 = st.get("k1_kbar").unwrap();
        let mut seen = Vec::new();
        for seed in [2u64, 5] {
            let fits: Vec<calib::FitRow> =
                read_json(&ensemble::member_dir(&root, seed).join("fits.json")).unwrap();
            let f = fits.iter().find(|f| f.state == st.state).unwrap();
            let v = k1.values.iter().find(|v| v.seed == seed).unwrap();
            assert_eq!(v.value, f.k1_kbar);
            seen.push(f.k1_kbar);
        }
        let mean = (seen[0] + seen[1]) / 2.0;
        let std = (seen[0] - seen[1]).abs() / 2f64.sqrt();
        assert!((k1.mean.unwrap() - mean).abs() <= 1e-12 * mean.abs());
        assert!((k1.std.unwrap() - std).abs() <= 1e-9 * std.max(1e-300));
        assert!((k1.stderr.unwrap() - std / 2f64.sqrt()).abs() <= 1e-9 * std.max(1e-300));
        assert_eq!(st.get("porosity").unwrap().n, 2);
    }
    let report = std::fs::read_to_string(root.join("report.md")).unwrap();
    for text in [
        "[2](seeds/2/report.md)",
        "[5](seeds/5/report.md)",
        "| eta030 |",
        "![The fitted parameters against η",
    ] {
        assert!(report.contains(text), "no `{text}` in the report");
    }

    // An interrupted ensemble: half of every seed's probe results gone, the
    // tables, fits and the combined result not yet written, and one seed
    // not even prepared. Resumed, it gives the same results.
    let resumed = tmp.path().join("resumed");
    common::copy_dir(&root, &resumed);
    let results_before = probe_results(&resumed);
    for f in results_before.iter().step_by(2) {
        std::fs::remove_file(f).unwrap();
    }
    std::fs::remove_dir_all(ensemble::member_dir(&resumed, 5)).unwrap();
    for seed in [2u64] {
        let m = ensemble::member_dir(&resumed, seed);
        for f in ["fits.json", "checks.json", "probes/eta015.csv"] {
            std::fs::remove_file(m.join(f)).unwrap();
        }
    }
    std::fs::remove_file(resumed.join("ensemble.json")).unwrap();
    let out = noncoax(&["study", s(&file), "--seeds", "2,5", "--out", s(&resumed)]);
    ok(&out);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("ran "), "nothing was rerun: {err}");
    assert_eq!(
        probe_results(&resumed),
        probe_results(&root)
            .iter()
            .map(|p| resumed.join(p.strip_prefix(&root).unwrap()))
            .collect::<Vec<_>>()
    );
    for seed in [2u64, 5] {
        assert_same_results(
            &ensemble::member_dir(&root, seed),
            &ensemble::member_dir(&resumed, seed),
        );
    }
    assert_eq!(
        std::fs::read(root.join("ensemble.json")).unwrap(),
        std::fs::read(resumed.join("ensemble.json")).unwrap(),
        "the resumed ensemble's result differs"
    );

    // The root is an ensemble's: another scene, or a single run, is refused.
    let mut other = sc.clone();
    other.packing.n = 310;
    other.name = "other".into();
    let f = common::write_scene(tmp.path(), &other);
    let err = failed(&noncoax(&[
        "study",
        s(&f),
        "--seeds",
        "2",
        "--out",
        s(&root),
    ]));
    assert!(err.contains("different scene"), "{err}");
    let err = failed(&noncoax(&["study", s(&file), "--out", s(&root)]));
    assert!(err.contains("holds an ensemble"), "{err}");
    let err = failed(&noncoax(&[
        "study",
        s(&file),
        "--seeds",
        "1,1",
        "--out",
        s(&root),
    ]));
    assert!(err.contains("--seeds 1,1: seed 1 appears twice"), "{err}");
}

#[test]
fn one_job_array_runs_every_seeds_probes() {
    let tmp = tempfile::tempdir().unwrap();
    let mut sc = common::small_scene("arr", 300, &[0.3]);
    // The scene names its ensemble.
    sc.seeds = vec![3, 1];
    let file = common::write_scene(tmp.path(), &sc);
    let (array, local) = (tmp.path().join("array"), tmp.path().join("local"));
    let out = ok(&noncoax(&["prepare", s(&file), "--out", s(&array)]));
    assert!(out.contains("seed 3:") && out.contains("seed 1:"), "{out}");
    common::copy_dir(&array, &local);

    ok(&noncoax(&["slurm", "plan", s(&array), "--batch", "7"]));
    #[derive(serde::Deserialize)]
    struct Plan {
        batches: Vec<Vec<SetTask>>,
    }
    let plan: Plan = read_json(&array.join("slurm").join("tasks.json")).unwrap();
    let tasks: Vec<SetTask> = plan.batches.concat();
    let ens = study::RunSet::open(&array).unwrap();
    assert_eq!(tasks, study::set::tasks(&ens).unwrap());
    // 9 directions × 2 twins, a doubled one and a null probe, per seed.
    assert_eq!(tasks.len(), 40);
    assert_eq!(tasks.iter().filter(|t| t.seed == Some(3)).count(), 20);
    assert_eq!(tasks.iter().filter(|t| t.seed == Some(1)).count(), 20);
    assert_eq!(plan.batches.len(), 6);
    let script = std::fs::read_to_string(array.join("slurm").join("probe.sbatch")).unwrap();
    assert!(script.contains("#SBATCH --array=0-5"), "{script}");
    let status = |p: &Path| ok(&noncoax(&["slurm", "status", s(p)])).trim().to_owned();
    assert_eq!(status(&array), "0/6 array tasks done, 0/40 probe runs");

    // Array task 2 holds the last probes of seed 3 and the first of seed 1.
    let out = ok(&noncoax(&[
        "--threads",
        "1",
        "probe",
        s(&array),
        "--task",
        "2",
    ]));
    assert_eq!(out.trim(), "task 2: ran 7 probe runs");
    let seeds: Vec<u64> = plan.batches[2].iter().filter_map(|t| t.seed).collect();
    assert!(seeds.contains(&3) && seeds.contains(&1), "{seeds:?}");
    assert_eq!(status(&array), "1/6 array tasks done, 7/40 probe runs");
    for i in 0..6 {
        ok(&noncoax(&["probe", s(&array), "--task", &i.to_string()]));
    }
    assert_eq!(status(&array), "6/6 array tasks done, 40/40 probe runs");
    let err = failed(&noncoax(&["probe", s(&array), "--task", "6"]));
    assert!(
        err.contains("task 6 is not in the plan (6 tasks, 0 to 5)"),
        "{err}"
    );

    // Gathering runs nothing, and the tables are those of a local run.
    let out = noncoax(&["probe", s(&array)]);
    ok(&out);
    assert!(!String::from_utf8_lossy(&out.stderr).contains("ran "));
    ok(&noncoax(&["probe", s(&local)]));
    for seed in [3u64, 1] {
        let t = |root: &Path| {
            std::fs::read(
                ensemble::member_dir(root, seed)
                    .join("probes")
                    .join("eta030.csv"),
            )
            .unwrap()
        };
        assert!(
            t(&array) == t(&local),
            "seed {seed}: array and local tables differ"
        );
    }
    // Then fit and report as for one run.
    ok(&noncoax(&["fit", s(&array)]));
    let out = ok(&noncoax(&["report", s(&array)]));
    assert!(out.contains("eta030"), "{out}");
    let r: EnsembleResult = read_json(&array.join("ensemble.json")).unwrap();
    assert_eq!(r.seeds, [3, 1]);
}

#[test]
fn a_seed_whose_fit_fails_is_reported_and_the_others_go_on() {
    // Probing only the isotropic state: no seed can be fitted (the rule has
    // no frame there), and the ensemble says so instead of stopping.
    let tmp = tempfile::tempdir().unwrap();
    let mut sc = common::small_scene("iso", 250, &[0.3]);
    sc.probes.states = vec!["iso".into()];
    sc.probes.rings = 1;
    let file = common::write_scene(tmp.path(), &sc);
    let root = tmp.path().join("ens");
    ok(&noncoax(&[
        "study",
        s(&file),
        "--seeds",
        "2",
        "--out",
        s(&root),
    ]));
    let r: EnsembleResult = read_json(&root.join("ensemble.json")).unwrap();
    assert_eq!(r.failures.len(), 2, "{:?}", r.failures);
    assert!(
        r.failures
            .iter()
            .all(|f| f.state == "iso" && f.error.contains("isotropic"))
    );
    let iso = r.states.iter().find(|s| s.state == "iso").unwrap();
    assert_eq!(iso.failed, [1, 2]);
    assert!(iso.fit.is_empty());
    let report = std::fs::read_to_string(root.join("report.md")).unwrap();
    assert!(report.contains("## Fits that failed"), "{report}");
    assert!(report.contains("**seed 2, state iso"), "{report}");
}
