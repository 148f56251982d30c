//! End to end on a tiny scene: prepare → probe → fit, checking physics and
//! the promises of the run folder (determinism across threads, resuming).

use plasticity::{StressBasis, Sym2};
use probe::probes::ProbeRow;
use run_folder::RunDir;
use run_folder::read_csv;
use scene::Scene;
use std::path::Path;
use std::process::Command;

use crate::common;

use common::{copy_dir, write_scene};

/// Three hundred discs, one stored state (η = 0.3), nine directions.
fn tiny_scene() -> Scene {
    common::small_scene("tiny", 300, &[0.3])
}

#[test]
fn tiny_study_end_to_end() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = tiny_scene();
    let a = RunDir::new(tmp.path().join("a"));
    let prepared = loading::prepare(&scene, &a).unwrap();

    // The loading programme: compaction to p0, isobaric path, η past 0.3.
    let p0 = scene.p0();
    let iso = &prepared.states[0];
    assert!(iso.converged && (iso.p / p0 - 1.0).abs() < 2.0 * scene.compaction.stress_tol);
    let curve: Vec<loading::LoadingRow> = read_csv(&a.loading_csv()).unwrap();
    // Up to the last stored state the servo holds p within 2e-3 and σxy
    // within 1e-3·p0. On the continuation through the peak (thirty times
    // faster, softening) a 300-disc packing slips in bursts the servo
    // catches only after the fact: most rows are held as closely, none
    // drifts by more than 5 %.
    let last_state = curve.iter().rposition(|r| !r.stored.is_empty()).unwrap();
    for r in &curve[..=last_state] {
        assert!(
            (r.p / p0 - 1.0).abs() < 2e-3,
            "p drifted on the isobaric path: {}",
            r.p / p0
        );
        assert!(r.sigma_xy.abs() < 1e-3 * p0, "σxy = {}", r.sigma_xy);
    }
    let mut after: Vec<f64> = curve[last_state + 1..]
        .iter()
        .map(|r| (r.p / p0 - 1.0).abs())
        .collect();
    assert!(!after.is_empty(), "the quick scene continues the curve");
    after.sort_by(f64::total_cmp);
    assert!(
        after[after.len() / 2] < 2e-3,
        "median drift {}",
        after[after.len() / 2]
    );
    assert!(
        after[after.len() - 1] < 0.05,
        "largest drift {}",
        after[after.len() - 1]
    );
    let state = &prepared.states[1];
    assert!(
        state.converged && (state.eta - 0.3).abs() < 1e-3,
        "{state:?}"
    );

    // Probes on one and two threads, in two copies of the prepared run.
    let b = RunDir::new(tmp.path().join("b"));
    copy_dir(a.root(), b.root());
    let checks = common::on_pool(1, || common::probe(&a).unwrap());
    common::on_pool(2, || common::probe(&b).unwrap());
    let csv = |r: &RunDir| std::fs::read(r.probe_csv("eta030")).unwrap();
    assert!(
        csv(&a) == csv(&b),
        "1 and 2 threads give different probe tables"
    );

    // Physics of the probe table.
    let rows: Vec<ProbeRow> = read_csv(&a.probe_csv("eta030")).unwrap();
    assert_eq!(rows.len(), 9);
    assert!(
        rows.iter()
            .all(|r| r.converged_all() && r.converged_elastic == Some(true))
    );
    let sigma = Sym2::new(state.sigma[0], state.sigma[1], state.sigma[2]);
    let basis = StressBasis::of(&sigma).unwrap();
    let c = |[xx, yy, xy]: [f64; 3]| basis.components(&Sym2::new(xx, yy, xy));
    for r in rows.iter().filter(|r| r.elevation_deg == 0.0) {
        let ds = c([r.dsig_xx, r.dsig_yy, r.dsig_xy]);
        assert!(
            ds.q.abs() < 1e-2 * ds.norm(),
            "in-plane probe has out-of-plane dσ"
        );
    }
    // (What the plastic strains show is checked on a larger packing over
    // the whole sphere, tests/coaxial_state.rs.)
    // Loading along ŝ (θ = 90° on the in-plane ring) strains plastically along ŝ.
    let along_s = rows
        .iter()
        .find(|r| r.elevation_deg == 0.0 && r.azimuth_deg == 90.0)
        .unwrap();
    let dp = c(along_s.plastic_strain().unwrap());
    let de = c(along_s.elastic_strain().unwrap());
    assert!(dp.s > 0.0, "plastic strain along ŝ: {dp:?}");
    assert!(de.s > 0.0, "elastic strain along ŝ: {de:?}");
    // Engine self-checks.
    let ch = &checks[0];
    assert!(
        ch.elastic_r2.unwrap() > 0.999,
        "elastic R² {:?}",
        ch.elastic_r2
    );
    assert!(ch.elastic_asymmetry.unwrap() < 0.05);
    // Doubling a probe doubles its elastic strain; only the plastic part
    // may grow faster (more contacts reach their limit), so the ratio
    // |dε(2Δσ)|/(2|dε(Δσ)|) departs from 1 by less than the plastic share of
    // the strain in that direction.
    let h = ch.homogeneity_ratio.unwrap();
    let doubled = scene::directions::homogeneity(&scene.probes);
    assert_eq!(doubled.len(), 1);
    let r = rows.iter().find(|r| r.index == doubled[0].index).unwrap();
    let share = plasticity::Sym2::from_array(r.plastic_strain().unwrap()).norm()
        / Sym2::new(r.deps_xx, r.deps_yy, r.deps_xy).norm();
    assert!(
        (h - 1.0).abs() < share,
        "homogeneity ratio {h}, plastic share {share}"
    );
    assert!(ch.null_drift_ratio.unwrap() < 0.05);

    // Fits and baselines.
    let (fits, table) = study::stages::fit(&a).unwrap();
    assert_eq!(fits.len(), 1);
    let f = &fits[0];
    assert!(f.k1_kbar > 0.0 && f.k1_kbar.is_finite());
    assert!(f.n1[1] > 0.5, "N̂1 mostly along ŝ: {:?}", f.n1);
    assert_eq!(table.len(), 4);
    assert!(a.root().join("fits.json").exists() && a.root().join("baselines.json").exists());
}

#[test]
fn killed_probe_run_resumes_to_the_same_table() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = tiny_scene();
    let scene_file = write_scene(tmp.path(), &scene);
    let exe = env!("CARGO_BIN_EXE_noncoax");
    let full = tmp.path().join("full");
    let cut = tmp.path().join("cut");
    let status = Command::new(exe)
        .args([
            "prepare",
            scene_file.to_str().unwrap(),
            "--out",
            full.to_str().unwrap(),
        ])
        .status()
        .unwrap();
    assert!(status.success());
    copy_dir(&full, &cut);
    let status = Command::new(exe)
        .args(["--threads", "2", "probe", full.to_str().unwrap()])
        .status()
        .unwrap();
    assert!(status.success());
    // Start the same probes, kill the process once some results exist.
    let mut child = Command::new(exe)
        .args(["--threads", "1", "probe", cut.to_str().unwrap()])
        .spawn()
        .unwrap();
    let dir = cut.join("probes").join("eta030");
    let results = |dir: &Path| {
        std::fs::read_dir(dir).map_or(0, |d| {
            d.filter(|e| {
                e.as_ref()
                    .is_ok_and(|e| e.file_name().to_string_lossy().ends_with(".json"))
            })
            .count()
        })
    };
    let t0 = std::time::Instant::now();
    while results(&dir) < 4 && t0.elapsed().as_secs() < 120 {
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    let done = results(&dir);
    let total = results(&full.join("probes").join("eta030"));
    assert!(
        done >= 4 && done < total,
        "killed with {done} of {total} results"
    );
    assert!(
        !cut.join("probes").join("eta030.csv").exists(),
        "killed before the table was written"
    );
    // The resumed run finds the finished results, runs only the others,
    // and says so.
    let out = Command::new(exe)
        .args(["probe", cut.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains(&format!("ran {} probe runs", total - done))
            && err.contains(&format!("({done} already done)")),
        "{done} of {total} done before resuming: {err}"
    );
    let a = std::fs::read(full.join("probes").join("eta030.csv")).unwrap();
    let b = std::fs::read(cut.join("probes").join("eta030.csv")).unwrap();
    assert!(
        a == b,
        "resumed table differs (killed after {done} result files)"
    );
    // A finished run runs nothing more.
    let out = Command::new(exe)
        .args(["probe", cut.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!err.contains("ran "), "{err}");
}

#[test]
fn bad_scene_files_name_the_field() {
    let tmp = tempfile::tempdir().unwrap();
    let cases = [
        ("name = \"x\"\n[packing]\nnn = 3\n", "nn"),
        ("name = \"x\"\n[packing]\nr_min = -1.0\n", "packing.r_min"),
        ("name = \"x\"\n[packing]\nr_max = nan\n", "packing.r_max"),
        (
            "name = \"x\"\n[loading]\nstored_ratios = [0.3, 0.2]\n",
            "stored_ratios[1]",
        ),
        (
            "name = \"x\"\n[compaction]\npressure_kbar = 0.0\n",
            "compaction.pressure_kbar",
        ),
        (
            "name = \"x\"\n[probes]\nsize = 1e-5\nunbalanced_tol = 1e-7\nstress_tol = 1e-4\n",
            "probes.stress_tol",
        ),
        (
            "name = \"x\"\n[probes]\nsize = 1e-5\n",
            "probes.unbalanced_tol",
        ),
        (
            "name = \"x\"\n[friction]\nshearing = -0.5\n",
            "friction.shearing",
        ),
        ("name = \"x\"\n[fit]\nbootstrapp = 3\n", "bootstrapp"),
        (
            "name = \"x\"\n[probes]\nstates = [\"eta099\"]\n",
            "probes.states",
        ),
    ];
    for (text, needle) in cases {
        let path = tmp.path().join("bad.toml");
        std::fs::write(&path, text).unwrap();
        let err = match scene::load_scene(path.to_str().unwrap()) {
            Ok(_) => panic!("accepted: {text}"),
            Err(e) => format!("{e:#}"),
        };
        assert!(
            err.contains(needle),
            "error for {text:?} does not name {needle}: {err}"
        );
    }
    // A typo'd key names the line too.
    std::fs::write(
        tmp.path().join("typo.toml"),
        "name = \"x\"\n\n[packing]\nn = 10\ndensty = 2.0\n",
    )
    .unwrap();
    let err = format!(
        "{:#}",
        scene::load_scene(tmp.path().join("typo.toml").to_str().unwrap())
            .err()
            .unwrap()
    );
    assert!(err.contains("line 5") && err.contains("densty"), "{err}");
    let missing = format!("{:#}", scene::load_scene("no-such-scene").err().unwrap());
    assert!(missing.contains("no-such-scene"), "{missing}");
}

#[test]
fn killed_prepare_resumes_to_the_same_states() {
    let tmp = tempfile::tempdir().unwrap();
    let mut scene = Scene::resolve("quick").unwrap();
    scene.name = "resume".into();
    // Rolling checkpoints often, so that the kill lands between two of them.
    scene.loading.checkpoint_interval = 300;
    // Fast loading away from the stored ratios: the resumed part changes
    // rate twice (fast after eta015, slow from η = 0.20), from the
    // checkpoint.
    scene.loading.fast_inertial_number = 10.0 * scene.loading.inertial_number;
    scene.loading.slow_window = 0.1;
    let scene_file = write_scene(tmp.path(), &scene);
    let exe = env!("CARGO_BIN_EXE_noncoax");
    let (full, cut) = (tmp.path().join("full"), tmp.path().join("cut"));
    let prepare = |out: &Path| {
        Command::new(exe)
            .args([
                "prepare",
                scene_file.to_str().unwrap(),
                "--out",
                out.to_str().unwrap(),
            ])
            .output()
            .unwrap()
    };
    assert!(prepare(&full).status.success());
    let mut child = Command::new(exe)
        .args([
            "prepare",
            scene_file.to_str().unwrap(),
            "--out",
            cut.to_str().unwrap(),
        ])
        .stdout(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let t0 = std::time::Instant::now();
    while !cut.join("states").join("eta015.bin").exists() && t0.elapsed().as_secs() < 120 {
        std::thread::sleep(std::time::Duration::from_millis(2));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    assert!(
        !cut.join("states").join("eta040.bin").exists(),
        "killed before the last state"
    );
    // What was done before the kill: the compacted state, and a loading
    // checkpoint to resume from.
    assert!(
        cut.join("loading.bin").exists(),
        "a resume point was written"
    );
    let stamp = |f: &str| {
        std::fs::metadata(cut.join(f))
            .and_then(|m| m.modified())
            .unwrap()
    };
    let iso = stamp("states/iso.bin");
    assert!(prepare(&cut).status.success());
    // Resumed, not restarted: the compaction was not run again (its
    // state was not rewritten), and the states are those of a run never
    // killed.
    assert_eq!(stamp("states/iso.bin"), iso, "the compaction was redone");
    let files = [
        "states/iso.bin",
        "states/eta015.bin",
        "states/eta030.bin",
        "states/eta040.bin",
        "loading.csv",
        "states.json",
    ];
    for f in files {
        let a = std::fs::read(full.join(f)).unwrap();
        let b = std::fs::read(cut.join(f)).unwrap();
        assert!(a == b, "{f} differs after resuming");
    }
    // Once complete, prepare finds everything done, says so and writes
    // nothing.
    let before: Vec<_> = files.iter().map(|f| stamp(f)).collect();
    let again = prepare(&cut);
    assert!(again.status.success());
    let text = String::from_utf8_lossy(&again.stdout);
    assert!(text.contains("states already prepared"), "{text}");
    assert_eq!(
        files.map(stamp).to_vec(),
        before,
        "a complete run was rewritten"
    );
    // A different scene is refused in a folder that holds a run, whatever
    // stage it is at, and the folder is left as it was.
    let mut other = scene.clone();
    other.seed += 1;
    let other_file = tmp.path().join("other.toml");
    std::fs::write(&other_file, other.to_toml()).unwrap();
    for stage in ["prepare", "study"] {
        let mut args = vec![stage];
        if stage == "study" {
            args.push("--scene");
        }
        args.extend([other_file.to_str().unwrap(), "--out", cut.to_str().unwrap()]);
        let out = Command::new(exe)
            .args(&args)
            .env("RUST_BACKTRACE", "0")
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{stage} accepted another scene");
        assert!(
            err.contains("different scene") && err.contains("seed"),
            "{stage}: {err}"
        );
        assert_eq!(files.map(stamp).to_vec(), before, "{stage} touched the run");
    }
}

#[test]
fn a_curve_only_scene_runs_the_loading_and_reports_it_alone() {
    let tmp = tempfile::tempdir().unwrap();
    let mut scene = common::small_scene("curve", 300, &[0.3]);
    scene.loading.curve_only = true;
    scene.loading.max_axial_strain = 0.02;
    let file = write_scene(tmp.path(), &scene);
    let out = tmp.path().join("run");
    let status = Command::new(env!("CARGO_BIN_EXE_noncoax"))
        .args([
            "study",
            "--scene",
            file.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ])
        .env("RUST_BACKTRACE", "0")
        .output()
        .unwrap();
    assert!(
        status.status.success(),
        "{}",
        String::from_utf8_lossy(&status.stderr)
    );
    let run = RunDir::new(&out);
    // The loading went on to the strain asked for (to within the recording
    // interval), and nothing was stored for probing.
    let curve: Vec<loading::LoadingRow> = read_csv(&run.loading_csv()).unwrap();
    let last = curve.last().unwrap();
    assert!(
        (0.019..0.021).contains(&last.axial_strain),
        "{}",
        last.axial_strain
    );
    let states = loading::stored_states(&run).unwrap();
    assert_eq!(states.len(), 1, "{states:?}");
    for absent in ["probes", "fits.json", "checks.json", "baselines.json"] {
        assert!(!out.join(absent).exists(), "{absent} written");
    }
    // The later stages say why there is nothing to do.
    for stage in ["probe", "fit"] {
        let o = Command::new(env!("CARGO_BIN_EXE_noncoax"))
            .args([stage, out.to_str().unwrap()])
            .env("RUST_BACKTRACE", "0")
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(
            !o.status.success() && err.contains("curve_only"),
            "{stage}: {err}"
        );
    }
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(md.contains("figures/loading.png") && md.contains("loading curve only"));
    assert!(!md.contains("## Fitted flow rule"));
    assert!(out.join("figures").join("loading.png").exists());
}

#[test]
fn a_scene_without_elastic_twins_probes_but_does_not_fit() {
    let tmp = tempfile::tempdir().unwrap();
    let mut scene = tiny_scene();
    scene.name = "no-twins".into();
    scene.probes.elastic_twin = false;
    let file = write_scene(tmp.path(), &scene);
    let out = tmp.path().join("run");
    let exe = env!("CARGO_BIN_EXE_noncoax");
    let run_cmd = |args: &[&str]| {
        Command::new(exe)
            .args(args)
            .env("RUST_BACKTRACE", "0")
            .output()
            .unwrap()
    };
    let study = run_cmd(&[
        "study",
        "--scene",
        file.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(
        study.status.success(),
        "{}",
        String::from_utf8_lossy(&study.stderr)
    );
    let run = RunDir::new(&out);
    // Total responses only: the elastic and plastic columns are empty, not
    // zeros passed off as measurements.
    let rows: Vec<ProbeRow> = read_csv(&run.probe_csv("eta030")).unwrap();
    assert_eq!(rows.len(), 9);
    for r in &rows {
        assert!(r.deps_xx.is_finite() && r.converged_all());
        assert_eq!((r.elastic_strain(), r.plastic_strain()), (None, None));
        assert_eq!((r.steps_elastic, r.converged_elastic), (None, None));
    }
    // No elastic twin was run.
    let names: Vec<String> = std::fs::read_dir(run.probe_dir("eta030"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert!(
        names.iter().any(|n| n.ends_with("-total.json")),
        "{names:?}"
    );
    assert!(!names.iter().any(|n| n.contains("elastic")), "{names:?}");
    assert!(!out.join("fits.json").exists());
    // Asked for a fit anyway, the stage names the switch.
    let fit = run_cmd(&["fit", out.to_str().unwrap()]);
    assert!(!fit.status.success());
    let err = String::from_utf8_lossy(&fit.stderr);
    assert!(err.contains("probes.elastic_twin = false"), "{err}");
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(md.contains("## Engine self-checks") && !md.contains("## Fitted flow rule"));
    assert!(md.contains("probes/eta030.csv"));
}

/// The one study order, called as a library (as the tradeoff sweeps and
/// seed ensembles call it): each scene runs the stages it asks for, and
/// says which it skipped.
#[test]
fn the_study_runs_the_stages_its_scene_asks_for() {
    let tmp = tempfile::tempdir().unwrap();
    let mut curve = common::small_scene("curve-only", 300, &[0.3]);
    curve.loading.curve_only = true;
    curve.loading.max_axial_strain = 0.02;
    let mut twinless = tiny_scene();
    twinless.name = "twinless".into();
    twinless.probes.elastic_twin = false;
    let cases = [
        (curve, vec!["prepare"], vec!["prepared", "skipped"]),
        (
            twinless,
            vec!["prepare", "probe"],
            vec!["prepared", "probed", "skipped"],
        ),
        (
            tiny_scene(),
            vec!["prepare", "probe", "fit"],
            vec!["prepared", "probed", "fitted"],
        ),
    ];
    for (scene, stages, events) in cases {
        let loaded = scene::load_scene_text(&scene.to_toml(), &scene.name).unwrap();
        let run = RunDir::new(tmp.path().join(&scene.name));
        let seen = std::cell::RefCell::new(Vec::new());
        let record = |d: &study::Done<'_>| {
            seen.borrow_mut().push(match d {
                study::Done::Prepared(_) => "prepared",
                study::Done::Probed(_) => "probed",
                study::Done::Fitted(_) => "fitted",
                study::Done::Rotated(_) => "rotated",
                study::Done::Reported(_) => "reported",
                study::Done::Skipped(_) => "skipped",
            })
        };
        let options = study::StudyOptions {
            report: false,
            on_stage: Some(&record),
        };
        let set = study::RunSet::single(&loaded, &run).unwrap();
        let out = study::study(&set, &options).unwrap();
        let ran: Vec<&str> = out.times.iter().map(|(s, _)| *s).collect();
        assert_eq!(ran, stages, "{}", scene.name);
        assert_eq!(*seen.borrow(), events, "{}", scene.name);
        assert!(out.report.is_none() && !run.report_md().exists());
        assert_eq!(out.checks.is_empty(), !scene.has_probes(), "{}", scene.name);
        assert_eq!(out.fits.is_empty(), !scene.has_fits(), "{}", scene.name);
        assert_eq!(run.fits_json().exists(), scene.has_fits());
        assert!(!out.prepared[0].1.states.is_empty());
    }
}

/// The loading curve goes on through its peak after the last stored state
/// (`loading.continue_to_strain`) without touching the states: the same
/// checkpoints, and the shorter curve is the start of the longer one.
#[test]
fn continued_loading_passes_the_peak_and_leaves_the_states_alone() {
    let tmp = tempfile::tempdir().unwrap();
    let mut stop = common::small_scene("stop", 250, &[0.2]);
    stop.loading.continue_to_strain = 0.0;
    let mut go_on = stop.clone();
    go_on.loading.continue_to_strain = 0.04;
    let (a, b) = (
        run_folder::RunDir::new(tmp.path().join("stop")),
        run_folder::RunDir::new(tmp.path().join("go-on")),
    );
    loading::prepare(&stop, &a).unwrap();
    loading::prepare(&go_on, &b).unwrap();
    for f in ["states.json", "states/iso.bin", "states/eta020.bin"] {
        assert_eq!(
            std::fs::read(a.root().join(f)).unwrap(),
            std::fs::read(b.root().join(f)).unwrap(),
            "{f}"
        );
    }
    let rows = |r: &run_folder::RunDir| -> Vec<loading::LoadingRow> {
        run_folder::read_csv(&r.loading_csv()).unwrap()
    };
    let (short, long) = (rows(&a), rows(&b));
    assert!(long.len() > short.len());
    assert_eq!(short[..], long[..short.len()]);
    let last = long.last().unwrap();
    assert!(last.axial_strain >= 0.04, "{}", last.axial_strain);
    // Through the peak: the ratio rose well above the stored one and came
    // down from its maximum, while the packing dilated.
    let peak = long.iter().map(|r| r.eta).fold(0.0, f64::max);
    assert!(peak > 0.3, "peak {peak}");
    assert!(last.eta < peak, "{} at the end, peak {peak}", last.eta);
    assert!(last.volumetric_strain < 0.0, "dilation");
    assert!(long[short.len()..].iter().all(|r| r.stored.is_empty()));
}

/// `loading.fast_inertial_number`: the axial strain rate is the fast one
/// wherever the ratio is more than `loading.slow_window` below the next
/// stored ratio, and `loading.inertial_number` over that window; without it
/// the whole loading is at the slow rate.
#[test]
fn fast_loading_slows_down_over_a_window_before_each_stored_ratio() {
    let tmp = tempfile::tempdir().unwrap();
    let mut slow = common::small_scene("slow", 250, &[0.15, 0.3]);
    slow.loading.record_interval = 50;
    let mut fast = slow.clone();
    fast.name = "fast".into();
    fast.loading.fast_inertial_number = 8.0 * slow.loading.inertial_number;
    fast.loading.slow_window = 0.06;
    let rates = |scene: &Scene| -> (Vec<(f64, f64, usize)>, u64) {
        let run = run_folder::RunDir::new(tmp.path().join(&scene.name));
        let last = loading::prepare(scene, &run)
            .unwrap()
            .states
            .last()
            .unwrap()
            .step;
        let rows: Vec<loading::LoadingRow> = run_folder::read_csv(&run.loading_csv()).unwrap();
        // (η, axial strain per step, stored ratios passed) of each interval
        // between two rows of the loading (the rows of a stored state's
        // relaxation, at fixed stress, left out).
        let mut passed = 0;
        let mut out = Vec::new();
        for w in rows.windows(2) {
            if !w[1].stored.is_empty() {
                passed += 1;
            }
            if w[0].stored.is_empty() && w[1].stored.is_empty() && w[1].step > w[0].step {
                let rate = (w[1].axial_strain - w[0].axial_strain) / (w[1].step - w[0].step) as f64;
                out.push((w[1].eta, rate, passed));
            }
        }
        (out, last)
    };
    let ((r_slow, slow_steps), (r_fast, fast_steps)) = (rates(&slow), rates(&fast));
    let median = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    // The continuation after the last stored state (at its own rate) left out.
    let base = median(&mut r_slow.iter().filter(|r| r.2 < 2).map(|r| r.1).collect());
    let ratios = [0.15, 0.3];
    let (mut far, mut near) = (Vec::new(), Vec::new());
    for &(eta, rate, passed) in r_fast.iter().filter(|r| r.2 < 2) {
        // Keep clear of the switch itself (one interval straddles it).
        let to_go = ratios[passed] - eta;
        if to_go > fast.loading.slow_window + 0.02 {
            far.push(rate);
        } else if to_go < fast.loading.slow_window - 0.02 {
            near.push(rate);
        }
    }
    assert!(
        far.len() >= 3 && near.len() >= 3,
        "{} far, {} near",
        far.len(),
        near.len()
    );
    let (far, near) = (median(&mut far), median(&mut near));
    // The axial strain is rate controlled; its rate per step changes with
    // the cell's length only by the strain itself, a few per cent here.
    assert!(
        (far / base / 8.0 - 1.0).abs() < 0.03,
        "far {far:e}, slow {base:e}"
    );
    assert!(
        (near / base - 1.0).abs() < 0.03,
        "near {near:e}, slow {base:e}"
    );
    // Fewer steps to the last state.
    assert!(fast_steps < slow_steps, "{fast_steps} against {slow_steps}");
}

/// `--states-from`: a study with other probe settings probes the states
/// another run prepared, and one with another packing is refused.
#[test]
fn states_from_links_the_prepared_states_of_an_equal_preparation() {
    let tmp = tempfile::tempdir().unwrap();
    let exe = env!("CARGO_BIN_EXE_noncoax");
    let first = common::small_scene("first", 150, &[0.2]);
    let mut longer = first.clone();
    longer.name = "longer".into();
    longer.probes.ramp_steps *= 2;
    let mut other = first.clone();
    other.name = "other".into();
    other.packing.n = 160;
    let run = |scene: &Scene, out: &str, from: Option<&str>| {
        let file = write_scene(tmp.path(), scene);
        let mut args = vec![
            "prepare".to_owned(),
            file.display().to_string(),
            "--out".into(),
            tmp.path().join(out).display().to_string(),
        ];
        if let Some(f) = from {
            args.extend([
                "--states-from".into(),
                tmp.path().join(f).display().to_string(),
            ]);
        }
        Command::new(exe).args(&args).output().unwrap()
    };
    assert!(run(&first, "a", None).status.success());
    let linked = run(&longer, "b", Some("a"));
    assert!(linked.status.success());
    assert!(String::from_utf8_lossy(&linked.stdout).contains("(linked)"));
    let read = |p: &str| std::fs::read(tmp.path().join(p)).unwrap();
    assert_eq!(read("a/states.json"), read("b/states.json"));
    assert_eq!(read("a/states/eta020.bin"), read("b/states/eta020.bin"));
    let refused = run(&other, "c", Some("a"));
    assert!(!refused.status.success());
    let err = String::from_utf8_lossy(&refused.stderr);
    assert!(
        err.contains("--states-from") && err.contains("n = 160"),
        "{err}"
    );
}

/// `loading.continue_dt_safety` changes the curve past the last stored
/// state alone: the states are the same bit for bit, the curve up to them
/// too, and the continuation to the same strain takes about as many times
/// fewer steps as its time step is larger.
#[test]
fn the_continuation_time_step_leaves_the_states() {
    let tmp = tempfile::tempdir().unwrap();
    let fast = tiny_scene();
    let mut scene = fast.clone();
    scene.loading.continue_dt_safety = scene::Inherited::INTEGRATION;
    let safety = fast.loading.continue_dt_safety.own().unwrap();
    assert!(safety > 2.0 * scene.integration.dt_safety, "{safety}");
    let (a, b) = (
        RunDir::new(tmp.path().join("a")),
        RunDir::new(tmp.path().join("b")),
    );
    loading::prepare(&scene, &a).unwrap();
    loading::prepare(&fast, &b).unwrap();
    for name in ["iso", "eta030"] {
        let x = std::fs::read(a.state(name)).unwrap();
        let y = std::fs::read(b.state(name)).unwrap();
        assert!(x == y, "state {name} differs");
    }
    let rows = |r: &RunDir| -> Vec<loading::LoadingRow> { read_csv(&r.loading_csv()).unwrap() };
    let (x, y) = (rows(&a), rows(&b));
    let last = x.iter().rposition(|r| !r.stored.is_empty()).unwrap();
    assert_eq!(last, y.iter().rposition(|r| !r.stored.is_empty()).unwrap());
    for (p, q) in x[..=last].iter().zip(&y[..=last]) {
        assert_eq!(p.step, q.step);
        assert_eq!(p.eta.to_bits(), q.eta.to_bits());
    }
    let span = |v: &[loading::LoadingRow]| (v[v.len() - 1].step - v[last].step) as f64;
    let ratio = span(&x) / span(&y) / (safety / scene.integration.dt_safety);
    assert!((0.8..1.25).contains(&ratio), "{ratio}");
    let end = |v: &[loading::LoadingRow]| v[v.len() - 1].axial_strain;
    assert!(end(&x) >= scene.loading.continue_to_strain);
    assert!(end(&y) >= scene.loading.continue_to_strain);
}
