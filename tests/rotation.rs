//! The rotation of the principal stress axes in DEM on a tiny scene: the
//! servo follows the moving targets at constant p and q, the strain follows
//! the rotation, an interrupted rotation resumes to the same rows bit for
//! bit, the rows do not depend on the thread count, and the command and the
//! scene section behave.

use noncoax::pipeline;
use probe::rotation::{self, RotationRow};
use probe::run::read_csv;
use probe::{RunDir, Scene};
use std::process::Command;

mod common;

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

fn on_pool<T: Send>(threads: usize, f: impl FnOnce() -> T + Send) -> T {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
        .install(f)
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
    on_pool(2, || {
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
    let timings: pipeline::Timings = probe::run::read_json(&run.join("timings.json")).unwrap();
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
