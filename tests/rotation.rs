//! The rotation of the principal stress axes in DEM on a tiny scene: the
//! servo follows the moving targets at constant p and q, the strain follows
//! the rotation, an interrupted rotation resumes to the same rows bit for
//! bit, the rows do not depend on the thread count, and the command and the
//! scene section behave.

use probe::rotation::{self, RotationRow};
use probe::run::read_csv;
use probe::{RunDir, Scene};
use std::process::Command;

use crate::common;

use common::{copy_dir, write_scene};

/// Three hundred discs, one stored state (η = 0.3), a rotation of 20° in
/// steps of 2° and back.
fn scene() -> Scene {
    let mut s = common::small_scene("tiny-rotation", 300, &[0.3]);
    s.rotation.final_angle_deg = 20.0;
    s.rotation.step_deg = 2.0;
    s.rotation.back = true;
    s.rotation.checkpoint_rows = 3;
    s
}

#[test]
fn the_servo_follows_the_rotation_and_an_interrupted_rotation_resumes_bit_for_bit() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = scene();
    let a = RunDir::new(tmp.path().join("a"));
    let prepared = probe::prepare(&scene, &a).unwrap();
    let record = prepared.states.iter().find(|s| s.name == "eta030").unwrap();
    let b = RunDir::new(tmp.path().join("b"));
    copy_dir(a.root(), b.root());

    // a: interrupted after 4 ramps, then resumed; b: in one go on 2 threads.
    let part = rotation::rotate_state(&scene, &a, record, Some(4)).unwrap();
    assert_eq!((part.ran, part.rows.len(), part.complete()), (4, 5, false));
    let done = rotation::rotate_state(&scene, &a, record, None).unwrap();
    assert_eq!(done.ran, 16);
    assert!(done.complete());
    common::on_pool(2, || {
        rotation::rotate(&scene, &b, &prepared.states).unwrap()
    });
    let csv = |r: &RunDir| std::fs::read(r.rotation_csv("eta030")).unwrap();
    assert!(
        csv(&a) == csv(&b),
        "an interrupted rotation, or another thread count, changed the rows"
    );
    // Done is done.
    let again = rotation::rotate_state(&scene, &a, record, None).unwrap();
    assert_eq!(again.ran, 0);

    // 0°, 2°, …, 20°, 18°, …, 0°.
    let rows: Vec<RotationRow> = read_csv(&a.rotation_csv("eta030")).unwrap();
    assert_eq!(rows.len(), 21);
    assert_eq!(rows[10].theta_deg, 20.0);
    assert_eq!(rows[20].theta_deg, 0.0);
    assert!(rows[0].eps().norm() < 1e-14, "{:?}", rows[0].eps());
    for r in &rows {
        // The servo holds p and q and turns the axes with the targets.
        assert!(
            r.stress_error < 2e-3,
            "row {}: stress error {:e}·p",
            r.row,
            r.stress_error
        );
        assert!(
            (r.p / record.p - 1.0).abs() < 2e-3,
            "row {}: p/p_state {}",
            r.row,
            r.p / record.p
        );
        assert!(
            (r.q / record.q - 1.0).abs() < 1e-2,
            "row {}: q/q_state {}",
            r.row,
            r.q / record.q
        );
        assert!(
            (r.sigma_axis_deg - r.theta_deg).abs() < 0.5,
            "row {}: stress axis {}° at θ = {}°",
            r.row,
            r.sigma_axis_deg,
            r.theta_deg
        );
        let (s, t) = (
            r.target(),
            rotation::Plan::new(&scene, record, 1.0).target(r.theta_deg),
        );
        assert!(
            (s - t).norm() <= 1e-12 * t.norm(),
            "row {}: target {s:?} against {t:?}",
            r.row
        );
    }
    // Turning the axes counter-clockwise turns the deviatoric strain with
    // them: the shear strain grows with σxy > 0, and x (turning towards the
    // major compression) shortens relative to y.
    let top = &rows[10];
    assert!(top.eps_xy > 0.0, "ε_xy = {:e} at 20°", top.eps_xy);
    assert!(top.eps_xx - top.eps_yy < 0.0, "{top:?}");
    // Back at 0°, some strain remains: the rotation is not elastic.
    let end = &rows[20];
    assert!(end.eps().norm() > 1e-3 * top.eps().norm(), "{end:?}");
}

#[test]
fn the_rotate_command_runs_the_scene_section_and_the_scene_checks_it() {
    let tmp = tempfile::tempdir().unwrap();
    let mut s = scene();
    s.rotation.back = false;
    s.rotation.final_angle_deg = 4.0;
    let run = tmp.path().join("run");
    probe::prepare(&s, &RunDir::new(&run)).unwrap();
    let exe = env!("CARGO_BIN_EXE_noncoax");
    let out = Command::new(exe)
        .args(["rotate", run.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("eta030") && text.contains("θ 4.0°"), "{text}");
    let again = Command::new(exe)
        .args(["rotate", run.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(String::from_utf8_lossy(&again.stdout).contains("already done"));
    let timings: probe::run::Timings = probe::run::read_json(&run.join("timings.json")).unwrap();
    assert!(timings.contains_key("rotate"));

    // A scene that names a state it does not store, or rotates faster than
    // the servo may strain, is refused with the field.
    let mut bad = scene();
    bad.rotation.states = vec!["eta099".into()];
    let path = write_scene(tmp.path(), &bad);
    let err = Scene::resolve(path.to_str().unwrap())
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("rotation.states") && err.contains("eta099"),
        "{err}"
    );
    let mut fast = scene();
    fast.rotation.inertial_number = 2.0 * fast.servo.max_inertial;
    let err = fast.validate("test").unwrap_err().to_string();
    assert!(err.contains("rotation.inertial_number"), "{err}");
    let mut iso = scene();
    iso.rotation.states = vec!["iso".into()];
    let err = iso.validate("test").unwrap_err().to_string();
    assert!(err.contains("isotropic"), "{err}");
}

#[test]
fn a_study_with_the_rotation_stage_reports_it_against_every_model() {
    let tmp = tempfile::tempdir().unwrap();
    let mut s = common::small_scene("tiny-rotation-report", 300, &[0.3]);
    s.rotation.enabled = true;
    s.rotation.final_angle_deg = 20.0;
    s.rotation.step_deg = 5.0;
    let file = write_scene(tmp.path(), &s);
    let run = RunDir::new(tmp.path().join("run"));
    let out = Command::new(env!("CARGO_BIN_EXE_noncoax"))
        .args(["study", "--scene", file.to_str().unwrap(), "--out"])
        .arg(run.root())
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        stdout.contains("rotate "),
        "the study runs the rotation stage: {stdout}"
    );

    let md = std::fs::read_to_string(run.root().join("report.md")).unwrap();
    let section = md
        .split("## Rotation of the principal stress axes")
        .nth(1)
        .expect("a rotation section")
        .split("\n## ")
        .next()
        .unwrap();
    for model in rotation_models() {
        assert!(
            section.contains(&format!("| eta030 | 0.3000 | {model} |")),
            "{model}: {section}"
        );
    }
    assert!(section.contains("figures/rotation-eta030.png"));
    assert!(run.root().join("figures/rotation-eta030.svg").exists());

    // The predictions are the fitted rule and the elastic compliance of the
    // twins, integrated along the measured stresses.
    let d = report::RunData::load(&run).unwrap();
    let states = report::rotation::load(&d).unwrap();
    assert_eq!(states.len(), 1);
    let st = &states[0];
    let fit = &d.probed[0].fit;
    let kbar = d.probed[0].record.kbar;
    let rule = plasticity::NonCoaxialRule::new(
        fit.k1_kbar / kbar,
        fit.k2_kbar.max(0.0) / kbar,
        plasticity::Components::new(fit.n1[0], fit.n1[1], 0.0),
        plasticity::Components::new(fit.m1[0], fit.m1[1], fit.m1[2]),
    )
    .unwrap();
    let set = &d.probed[0].set;
    let used = &d.probed[0].used;
    let ds: Vec<_> = used.iter().map(|&i| set.samples[i].dsigma).collect();
    let de: Vec<_> = used.iter().map(|&i| set.samples[i].deps_e).collect();
    let c = calib::fit_linear(&ds, &de).unwrap().compliance;
    let elastic = plasticity::ElasticCompliance::in_stress_frame_of(&c, &set.sigma).unwrap();
    let model = plasticity::ElastoPlastic::new(elastic, rule).unwrap();
    let path: Vec<_> = st.rows.iter().map(RotationRow::sigma).collect();
    let want = plasticity::path::integrate(&model, &path).unwrap();
    let state = &st.predictions[0];
    assert_eq!(state.model, report::rotation::PathModel::State);
    assert_eq!(state.points, want);

    // The error measure: zero for a DEM path that is the model's own.
    let mut own = st.clone();
    for (r, p) in own.rows.iter_mut().zip(&state.points) {
        let e = p.eps();
        (r.eps_xx, r.eps_yy, r.eps_xy) = (e.xx, e.yy, e.xy);
    }
    for i in 1..own.rows.len() {
        assert_eq!(report::rotation::strain_error(&own, state, i), Some(0.0));
    }
    assert_eq!(report::rotation::holds_up_to(&own, state), (20.0, true));

    // The CSV twin: 5° and 15° reached, 45° and 90° not; a coaxial rule
    // predicts (nearly) no plastic strain on this path.
    let rows: Vec<std::collections::HashMap<String, String>> =
        read_csv(&run.root().join("tables/rotation.csv")).unwrap();
    assert_eq!(rows.len(), 4);
    for r in &rows {
        assert!(!r["error_5deg"].is_empty() && !r["error_15deg"].is_empty());
        assert!(r["error_45deg"].is_empty() && r["error_90deg"].is_empty());
        let up_to: f64 = r["holds_up_to_deg"].parse().unwrap();
        assert!((0.0..=20.0).contains(&up_to));
    }
    let coaxial = rows.iter().find(|r| r["model"] == "coaxial").unwrap();
    let e: f64 = coaxial["plastic_error_15deg"].parse().unwrap();
    assert!(e > 0.9 && e < 1.1, "coaxial plastic error {e}");
}

fn rotation_models() -> Vec<&'static str> {
    report::rotation::PathModel::ALL
        .iter()
        .map(|m| m.name())
        .collect()
}
