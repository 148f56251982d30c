//! The trade sweep on a tiny plan: it runs, resumes, and measures.

use results::sweep::{RunOutcome, TradeRow, state_rows};
use scene::sweep::Plan;
use study::sweep::tradeoff;

use crate::common;

fn tiny_base(dir: &std::path::Path) -> std::path::PathBuf {
    let mut s = common::small_scene("tiny", 250, &[0.3]);
    s.fit.insert("bootstrap".into(), toml::Value::Integer(20));
    common::write_scene(dir, &s)
}

#[test]
fn tiny_sweep_runs_resumes_and_measures() {
    let tmp = tempfile::tempdir().unwrap();
    let base = tiny_base(tmp.path());
    let text = format!(
        r#"
base = "{}"
seeds = [1, 2]
reference = "strict"
[[setting]]
name = "short"
set = {{ "probes.ramp_steps" = 300 }}
[[setting]]
name = "strict"
[[setting]]
name = "one-seed"
set = {{ "probes.size" = 2e-2 }}
seeds = [2]
"#,
        base.display()
    );
    let plan = Plan::from_toml(&text, "test").unwrap();
    let out = tmp.path().join("sweep");
    let rows = tradeoff(&plan, &out).unwrap();
    assert_eq!(rows.len(), 3);
    // A setting with its own seeds runs those only, and is paired with the
    // reference on them.
    let one = rows.iter().find(|r| r.setting == "one-seed").unwrap();
    assert_eq!(one.seeds, 1);
    assert!(!out.join("one-seed").join("s1").exists());
    assert!(one.k1_distance > 0.0, "a larger probe changes K1");
    let strict = rows.iter().find(|r| r.setting == "strict").unwrap();
    let short = rows.iter().find(|r| r.setting == "short").unwrap();
    assert_eq!(strict.seeds, 2);
    assert_eq!(
        strict.error, 0.0,
        "the reference is at distance 0 from itself"
    );
    assert!(short.error > 0.0, "a shorter ramp changes the fits");
    assert!(strict.k1_scatter > 0.0, "two packings differ");
    assert!(strict.particle_steps > 0.0);
    assert!(
        short.particle_steps < strict.particle_steps,
        "a shorter ramp takes fewer steps"
    );
    for f in [
        "tradeoff.csv",
        "tradeoff.md",
        "runs.json",
        "pareto.png",
        "pareto.svg",
    ] {
        assert!(out.join(f).exists(), "{f}");
    }
    // "strict" changes only probe settings: it probed the very states of
    // "short", which it did not prepare again.
    for seed in [1, 2] {
        let run = |s: &str| out.join(s).join(format!("s{seed}"));
        let read = |p: std::path::PathBuf| std::fs::read(&p).unwrap();
        assert_eq!(
            read(run("short").join("states.json")),
            read(run("strict").join("states.json"))
        );
        assert_eq!(
            read(run("short").join("states").join("eta030.bin")),
            read(run("strict").join("states").join("eta030.bin"))
        );
        let t: std::collections::BTreeMap<String, f64> =
            serde_json::from_slice(&read(run("strict").join("timings.json"))).unwrap();
        assert!(!t.contains_key("prepare"), "prepared again: {t:?}");
    }
    // A second call finds every run done (runs nothing: no fit is
    // rewritten) and gives the same table.
    let fitted = |out: &std::path::Path| {
        let mut stamps = Vec::new();
        for setting in ["short", "strict"] {
            for seed in [1, 2] {
                let f = out.join(setting).join(format!("s{seed}")).join("fits.json");
                stamps.push(std::fs::metadata(&f).and_then(|m| m.modified()).unwrap());
            }
        }
        stamps
    };
    let stamps = fitted(&out);
    let again = tradeoff(&plan, &out).unwrap();
    assert_eq!(fitted(&out), stamps, "a finished run was run again");
    let strip = |v: &[TradeRow]| {
        v.iter()
            .map(|r| (r.k1_distance, r.k1_scatter, r.particle_steps))
            .collect::<Vec<_>>()
    };
    assert_eq!(strip(&rows), strip(&again));
    // The per-state scatter is the one of the seeds' own fits.
    let runs: Vec<RunOutcome> =
        serde_json::from_slice(&std::fs::read(out.join("runs.json")).unwrap()).unwrap();
    let per_state = state_rows(&plan, &runs);
    let k1 = |seed: u64| {
        let f = out
            .join("strict")
            .join(format!("s{seed}"))
            .join("fits.json");
        let fits: Vec<calib::FitRow> = serde_json::from_slice(&std::fs::read(f).unwrap()).unwrap();
        fits.iter().find(|f| f.state == "eta030").unwrap().k1_kbar
    };
    let (a, b) = (k1(1), k1(2));
    let expected = (a - b).abs() / 2f64.sqrt() / ((a + b) / 2.0);
    let strict = per_state.iter().find(|r| r.setting == "strict").unwrap();
    assert!((strict.k1_scatter - expected).abs() < 1e-12 * expected);
    assert!((strict.k1_scatter_sqrt_n - expected * 250f64.sqrt()).abs() < 1e-9);
    let one = per_state.iter().find(|r| r.setting == "one-seed").unwrap();
    assert_eq!((one.seeds, one.k1_scatter), (1, 0.0));
    let csv = std::fs::read_to_string(out.join("states.csv")).unwrap();
    assert!(csv.lines().next().unwrap().contains("k1_scatter_sqrt_n"));
}

#[test]
fn bad_plans_are_refused_with_the_reason() {
    for (text, needle) in [
        (
            "base = \"quick\"\nseeds = []\nreference = \"a\"\n[[setting]]\nname = \"a\"\n",
            "seeds",
        ),
        (
            "base = \"quick\"\nseeds = [1]\nreference = \"b\"\n[[setting]]\nname = \"a\"\n",
            "reference",
        ),
        (
            "base = \"quick\"\nseeds = [1]\nreference = \"a\"\n[[setting]]\nname = \"a\"\nsett = {}\n",
            "sett",
        ),
        (
            "base = \"quick\"\nseeds = [1]\nreference = \"a\"\n[[setting]]\nname = \"a\"\nseeds = []\n",
            "setting \"a\" has an empty `seeds`",
        ),
    ] {
        let e = Plan::from_toml(text, "t").unwrap_err().to_string();
        assert!(e.contains(needle), "{e}");
    }
    let plan = Plan::from_toml(
        "base = \"quick\"\nseeds = [1]\nreference = \"a\"\n[[setting]]\nname = \"a\"\nset = { \"packing.r_min\" = -1.0 }\n",
        "t",
    )
    .unwrap();
    let e = format!("{:#}", plan.scene(&plan.setting[0], 1).unwrap_err());
    assert!(e.contains("packing.r_min"), "{e}");
    // The embedded plan parses and each of its scenes is valid.
    let plan = Plan::from_toml(scene::sweep::DEFAULT_PLAN, "embedded").unwrap();
    for s in &plan.setting {
        plan.scene(s, 1).unwrap();
    }
}

#[test]
fn states_are_shared_only_between_equal_preparations() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = common::small_scene("share", 120, &[0.2]);
    let source = run_folder::RunDir::new(tmp.path().join("source"));
    let target = run_folder::RunDir::new(tmp.path().join("target"));
    // Not prepared yet: nothing to share.
    std::fs::create_dir_all(source.root()).unwrap();
    std::fs::write(source.scene(), scene.to_toml()).unwrap();
    let err = loading::share_prepared(&scene, &source, &target).unwrap_err();
    assert!(
        err.to_string().contains("has not finished preparing"),
        "{err}"
    );
    loading::prepare(&scene, &source).unwrap();
    // Another packing: refused, naming the difference.
    let mut other = scene.clone();
    other.packing.n = 130;
    let err = loading::share_prepared(&other, &source, &target).unwrap_err();
    assert!(err.to_string().contains("n = 130"), "{err}");
    assert!(!target.scene().exists(), "a refused share wrote nothing");
    // Other probe settings: shared, and prepare finds the loading complete.
    let mut probes = scene.clone();
    probes.probes.ramp_steps *= 2;
    assert!(loading::share_prepared(&probes, &source, &target).unwrap());
    let again = loading::prepare(&probes, &target).unwrap();
    assert!(again.resumed_complete);
    assert_eq!(
        std::fs::read(source.states_json()).unwrap(),
        std::fs::read(target.states_json()).unwrap()
    );
    assert!(
        !loading::share_prepared(&probes, &source, &target).unwrap(),
        "a run with a loading of its own is left alone"
    );
}

/// Every committed plan reads, and every setting of it makes a valid scene
/// for each of its seeds (a plan that would fail after hours of the sweep
/// fails here in a second).
#[test]
fn every_committed_plan_makes_valid_scenes() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("data/tradeoff");
    let mut plans = 0;
    for e in std::fs::read_dir(&dir).unwrap() {
        let path = e.unwrap().path();
        if path.extension().is_none_or(|x| x != "toml") {
            continue;
        }
        let text = std::fs::read_to_string(&path).unwrap();
        let plan = Plan::from_toml(&text, &path.display().to_string())
            .unwrap_or_else(|e| panic!("{}: {e:#}", path.display()));
        for s in &plan.setting {
            for &seed in plan.seeds_of(s) {
                plan.scene(s, seed)
                    .unwrap_or_else(|e| panic!("{}: {}: {e:#}", path.display(), s.name));
            }
        }
        plans += 1;
    }
    assert!(plans >= 8, "{plans} plans");
}
