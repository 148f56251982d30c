//! The source's recipe in three dimensions, on a small `quick3d`: the
//! compaction reaches `p0` (the stiffness number κ = 200), the loading
//! holds the mean stress and the Lode parameter, the states are stored at
//! their ratios without shear; a run killed during the loading resumes to
//! the same states byte for byte, whatever the thread count; and the later
//! stages say they are the plane's; the YADE file of a 3D state carries its
//! first force evaluation.

use dem_cell::SphereAssembly;
use loading::recipe::{SphereLoadingRow, lode_of};
use plasticity::Sym3;
use run_folder::{RunDir, read_csv, read_json};
use scene::Scene;
use std::process::Command;

use crate::common::write_scene;

/// Two hundred and fifty spheres, two stored states.
fn small() -> Scene {
    let mut s = Scene::resolve("quick3d").unwrap();
    s.name = "small3d".into();
    s.packing.n = 250;
    s.loading.stored_ratios = vec![0.35, 0.7];
    s.loading.checkpoint_interval = 2000;
    s
}

#[test]
fn the_3d_recipe_holds_the_mean_stress_and_the_lode_parameter() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = small();
    let run = RunDir::new(tmp.path().join("run"));
    loading::prepare(&scene, &run).unwrap();
    let p0 = scene.p0();
    assert!((p0 - 5e-3 * 0.75 / 1.5).abs() < 1e-15, "κ = k̄/(p0·d̄) = 200");
    let records: Vec<loading::StateRecord<[f64; 6]>> = read_json(&run.states_json()).unwrap();
    let names: Vec<&str> = records.iter().map(|r| r.name.as_str()).collect();
    assert_eq!(names, ["iso", "eta035", "eta070"]);
    for r in &records {
        let [xx, yy, zz, yz, xz, xy] = r.sigma;
        let sigma = Sym3::new(xx, yy, zz, yz, xz, xy);
        assert!(r.converged, "{}", r.name);
        assert!(
            (sigma.pressure() / p0 - 1.0).abs() < 2e-4,
            "{}: {sigma:?}",
            r.name
        );
        assert!(
            yz.abs().max(xz.abs()).max(xy.abs()) < 2e-4 * p0,
            "{}",
            r.name
        );
        if r.name != "iso" {
            assert!((sigma.q() / (r.eta * p0) - 1.0).abs() < 1e-3, "{}", r.name);
            assert!((lode_of(&sigma) - 0.5).abs() < 2e-3, "{}: b", r.name);
            assert!(-zz > -xx && -xx > -yy, "z major, y minor: {sigma:?}");
        }
        // The state file is a sphere assembly at that stress.
        let a = SphereAssembly::open(&run.state(&r.name)).unwrap();
        let (s, _) = a.stress();
        assert!((s.pressure() / p0 - 1.0).abs() < 2e-4);
        assert!((4.5..8.0).contains(&a.summary().coordination));
    }
    let curve: Vec<SphereLoadingRow> = read_csv(&run.loading_csv()).unwrap();
    let last = curve.iter().rposition(|r| !r.stored.is_empty()).unwrap();
    assert!(last > 3, "rows of the loading");
    for r in &curve[1..=last] {
        assert!((r.p / p0 - 1.0).abs() < 5e-3, "p drifted: {r:?}");
        if r.eta > 0.2 {
            assert!((r.lode - 0.5).abs() < 0.02, "b drifted: {r:?}");
        }
    }
    assert!(curve[last].axial_strain > 0.0 && curve[last].eta >= 0.7 - 1e-3);
}

#[test]
fn a_killed_3d_preparation_resumes_to_the_same_states_on_any_thread_count() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = small();
    let file = write_scene(tmp.path(), &scene);
    let exe = env!("CARGO_BIN_EXE_noncoax");
    let prepare = |dir: &std::path::Path, threads: &str| {
        Command::new(exe)
            .args([
                "--threads",
                threads,
                "prepare",
                file.to_str().unwrap(),
                "--out",
            ])
            .arg(dir)
            .output()
            .unwrap()
    };
    let full = tmp.path().join("full");
    assert!(prepare(&full, "1").status.success());
    // Kill a run once the loading has checkpointed past the compaction.
    let cut = tmp.path().join("cut");
    let mut child = Command::new(exe)
        .args(["--threads", "2", "prepare", file.to_str().unwrap(), "--out"])
        .arg(&cut)
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let ckpt = RunDir::new(cut.clone()).loading_checkpoint();
    let t0 = std::time::Instant::now();
    while !ckpt.exists() && t0.elapsed().as_secs() < 120 {
        std::thread::sleep(std::time::Duration::from_millis(2));
    }
    std::thread::sleep(std::time::Duration::from_millis(50));
    child.kill().unwrap();
    child.wait().unwrap();
    let stored = |dir: &std::path::Path| std::fs::read_dir(dir.join("states")).unwrap().count();
    assert!(stored(&cut) < 3, "killed before the last state");
    let out = prepare(&cut, "2");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    for name in ["iso", "eta035", "eta070"] {
        let file = format!("states/{name}.bin");
        let a = std::fs::read(full.join(&file)).unwrap();
        let b = std::fs::read(cut.join(&file)).unwrap();
        assert!(a == b, "{name} differs after resuming");
    }
    assert_eq!(
        std::fs::read(full.join("loading.csv")).unwrap(),
        std::fs::read(cut.join("loading.csv")).unwrap()
    );
}

#[test]
fn a_3d_study_prepares_and_says_the_later_stages_are_the_planes() {
    let tmp = tempfile::tempdir().unwrap();
    let mut scene = small();
    scene.packing.n = 120;
    scene.loading.stored_ratios = vec![0.35];
    let file = write_scene(tmp.path(), &scene);
    let out = Command::new(env!("CARGO_BIN_EXE_noncoax"))
        .args(["study", file.to_str().unwrap(), "--out"])
        .arg(tmp.path().join("run"))
        .output()
        .unwrap();
    let said = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(out.status.success(), "{said}");
    assert!(
        said.contains("dimension = 3: the states are prepared"),
        "{said}"
    );
    assert!(tmp.path().join("run/states/eta035.bin").exists());
    // A disc assembly is not read from a sphere state.
    let e = dem_cell::Assembly::load(&tmp.path().join("run/states/eta035.bin")).unwrap_err();
    assert!(e.to_string().contains("noncoax/assembly3d"), "{e}");
    // The state for YADE: its first force evaluation's stress is the
    // state's (up to the motion of the last step), every contact listed
    // with its spring; other formats are refused.
    let run = RunDir::new(tmp.path().join("run"));
    let text = interchange::yade3d::export(&run, "eta035").unwrap();
    let y: interchange::yade3d::State3 = serde_json::from_str(&text).unwrap();
    assert_eq!(
        (y.format.as_str(), y.spheres.x.len()),
        ("noncoax-yade3d", 120)
    );
    let records: Vec<loading::StateRecord<[f64; 6]>> = read_json(&run.states_json()).unwrap();
    let record = records.iter().find(|r| r.name == "eta035").unwrap();
    for (got, want) in y.stress.iter().zip(record.sigma) {
        assert!(
            (got - want).abs() < 1e-4 * record.p,
            "{:?} against {:?}",
            y.stress,
            record.sigma
        );
    }
    let c = &y.contacts;
    assert!(c.a.len() > 100 && c.tangential_force.len() == c.a.len());
    assert!(c.a.iter().zip(&c.b).all(|(a, b)| a < b));
    let out = tmp.path().join("x.csv");
    let e =
        interchange::export::export(&run, "eta035", interchange::Format::Csv, &out).unwrap_err();
    assert!(e.to_string().contains("--format yade"), "{e}");
}
