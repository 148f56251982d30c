//! The rotation of the principal stress axes in DEM on a tiny scene: the
//! servo follows the moving targets at constant p and q, an interrupted
//! rotation resumes to the same rows bit for bit whatever the thread count,
//! storing and re-probing states along the way leaves the rows as they are,
//! every model on the path (the rule's two mechanisms against their hand
//! values on an exact rotation, double shearing's relation step by step),
//! and the command and the scene section behave.

use loading::rotation::{self, RotationRow};
use run_folder::RunDir;
use run_folder::read_csv;
use scene::Scene;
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
    let prepared = loading::prepare(&scene, &a).unwrap();
    let record = prepared.states.iter().find(|s| s.name == "eta030").unwrap();
    let b = RunDir::new(tmp.path().join("b"));
    copy_dir(a.root(), b.root());

    // a: interrupted after 4 ramps, then resumed; b: in one go on 2 threads.
    let part = rotation::rotate_state(&scene, &a, record, Some(4)).unwrap();
    assert_eq!((part.ran, part.rows.len(), part.complete()), (4, 5, false));
    // Its table is on disk, yet the rotation stage is not done: a study
    // would resume it, not take it as finished.
    let mut rotating = scene.clone();
    rotating.rotation.enabled = true;
    let loaded = scene::Loaded::new(rotating, "tiny-rotation").unwrap();
    let set = study::RunSet::single(&loaded, &a).unwrap();
    assert!(a.rotation_csv("eta030").exists());
    assert!(!study::set::complete(&set, false));
    let done = rotation::rotate_state(&scene, &a, record, None).unwrap();
    assert_eq!(done.ran, 16);
    assert!(done.complete());
    // The stage resumes nothing more and marks itself done.
    let stage = study::stages::rotate(&a).unwrap();
    assert_eq!(stage.iter().map(|o| o.ran).sum::<usize>(), 0);
    assert!(study::set::complete(&set, false));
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
    loading::prepare(&s, &RunDir::new(&run)).unwrap();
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
    let timings: run_folder::Timings = run_folder::read_json(&run.join("timings.json")).unwrap();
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

    // The predictions are the fitted rule and the state's elastic
    // compliance, integrated along the measured stresses. The plastic part
    // of each step by hand, from `fits.json` and the definitions of
    // `docs/conventions.md` written out here: in the frame of the step's
    // midpoint stress, `dε_p = K1·<m1_d·dσ_d + m1_s·dσ_s + m1_q·|dσ_q|>·N̂1
    // + K2·dσ_q·q̂` (K2 clamped at 0, as the fit does).
    let d = results::RunData::load(&run).unwrap();
    let states = results::rotation::load(&d).unwrap();
    assert_eq!(states.len(), 1);
    let st = &states[0];
    let fit = &d.probed[0].fit;
    let kbar = d.probed[0].record.kbar;
    let r2 = 2f64.sqrt();
    let unit = |v: [f64; 3]| {
        let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        v.map(|x| x / n)
    };
    let frame = |sig: &plasticity::Sym2| {
        let m = 0.5 * (sig.xx + sig.yy);
        [
            [1.0 / r2, 1.0 / r2, 0.0],
            unit([sig.xx - m, sig.yy - m, r2 * sig.xy]),
            unit([-r2 * sig.xy, r2 * sig.xy, sig.xx - sig.yy]),
        ]
    };
    let (k1, k2) = (fit.k1_kbar / kbar, fit.k2_kbar.max(0.0) / kbar);
    let (n1, m1) = (unit(fit.n1), unit(fit.m1));
    let state = &st.predictions[0];
    assert_eq!(state.model, results::rotation::PathModel::State);
    let mut acc = [0.0; 3];
    for i in 1..st.rows.len() {
        let (a, b) = (st.rows[i - 1].sigma(), st.rows[i].sigma());
        let f = frame(&((a + b) * 0.5));
        let ds = b - a;
        let dsm = [ds.xx, ds.yy, r2 * ds.xy];
        let c: Vec<f64> = f
            .iter()
            .map(|u| u[0] * dsm[0] + u[1] * dsm[1] + u[2] * dsm[2])
            .collect();
        let load = (m1[0] * c[0] + m1[1] * c[1] + m1[2] * c[2].abs()).max(0.0);
        let (pd, ps, pq) = (k1 * load * n1[0], k1 * load * n1[1], k2 * c[2]);
        for (j, x) in acc.iter_mut().enumerate() {
            *x += pd * f[0][j] + ps * f[1][j] + pq * f[2][j];
        }
        let got = state.points[i].eps_plastic;
        let want = plasticity::Sym2::new(acc[0], acc[1], acc[2] / r2);
        assert!(
            (got - want).norm() <= 1e-9 * want.norm().max(1e-30),
            "row {i}: plastic {got:?} against {want:?} by hand"
        );
        // The elastic part: the state's compliance in the midpoint frame.
        let basis = plasticity::StressBasis::of(&((a + b) * 0.5)).unwrap();
        let e = st.elastic.at(&basis).apply(&ds);
        assert!((state.points[i].deps.elastic - e).norm() <= 1e-12 * e.norm());
    }

    // The error measure: zero for a DEM path that is the model's own.
    let mut own = st.clone();
    for (r, p) in own.rows.iter_mut().zip(&state.points) {
        let e = p.eps();
        (r.eps_xx, r.eps_yy, r.eps_xy) = (e.xx, e.yy, e.xy);
    }
    for i in 1..own.rows.len() {
        assert_eq!(results::rotation::strain_error(&own, state, i), Some(0.0));
    }
    assert_eq!(results::rotation::holds_up_to(&own, state), (20.0, true));

    // The CSV twin: 5° and 15° reached, 45° and 90° not; a coaxial rule
    // predicts (nearly) no plastic strain on this path.
    let rows: Vec<std::collections::HashMap<String, String>> =
        read_csv(&run.root().join("tables/rotation.csv")).unwrap();
    assert_eq!(rows.len(), results::rotation::PathModel::ALL.len());
    for r in &rows {
        assert!(!r["error_5deg"].is_empty() && !r["error_15deg"].is_empty());
        assert!(r["error_45deg"].is_empty() && r["error_90deg"].is_empty());
        let up_to: f64 = r["holds_up_to_deg"].parse().unwrap();
        assert!((0.0..=20.0).contains(&up_to));
    }
    let coaxial = rows.iter().find(|r| r["model"] == "coaxial").unwrap();
    let e: f64 = coaxial["plastic_error_15deg"].parse().unwrap();
    assert!(e > 0.9 && e < 1.1, "coaxial plastic error {e}");

    // Double shearing along the path: each step's plastic strain has the
    // DEM's deviatoric components in the frame of the step's midpoint
    // stress and the volumetric one of its relation, A times the ŝ part;
    // so the angle of its plastic rate is the DEM's.
    let a = d.probed[0]
        .double_shearing
        .expect("double shearing calibrated")
        .a();
    let ds = st
        .predictions
        .iter()
        .find(|p| p.model == results::rotation::PathModel::DoubleShearing)
        .expect("double shearing on the path");
    for i in 1..st.rows.len() {
        let (s0, s1) = (st.rows[i - 1].sigma(), st.rows[i].sigma());
        let basis = plasticity::StressBasis::of(&((s0 + s1) * 0.5)).unwrap();
        let dem = st.rows[i].eps() - st.rows[i - 1].eps() - st.elastic.at(&basis).apply(&(s1 - s0));
        let (m, p) = (
            basis.components(&dem),
            basis.components(&ds.points[i].deps.plastic),
        );
        let scale = m.norm();
        assert!((p.s - m.s).abs() <= 1e-9 * scale && (p.q - m.q).abs() <= 1e-9 * scale);
        assert!(
            (p.d - a * m.s).abs() <= 1e-9 * scale,
            "step {i}: {p:?} against {m:?}"
        );
    }
    let metrics = results::rotation::metrics(st);
    let dsm = metrics
        .models
        .iter()
        .find(|m| m.model == results::rotation::PathModel::DoubleShearing)
        .unwrap();
    for e in dsm.psi_error_deg.iter().flatten() {
        assert!(e.abs() < 1e-6, "double shearing's angle error {e}°");
    }
}

#[test]
fn the_rule_s_two_mechanisms_on_an_exact_rotation_are_its_hand_values() {
    // On an exact rotation at constant p and q each step's dσ, read in the
    // frame of its midpoint stress, lies along q̂: mechanism 1 loads with
    // M̂1·q̂·‖dσ‖ along N̂1 and mechanism 2 gives K2·‖dσ‖ along q̂. Per unit
    // of stress path, times k̄, the spans of the table are then
    // (K1·k̄·m1_q·N̂1_d, K1·k̄·m1_q·N̂1_s, K2·k̄) whatever the span.
    let (k1, k2, kbar) = (40.0, 6.0, 0.5);
    let n1 = plasticity::Components::new(0.2, 0.98, 0.0);
    let m1 = plasticity::Components::new(0.3, 0.9, 0.31);
    let rule = plasticity::NonCoaxialRule::new(k1, k2, n1, m1).unwrap();
    let c = plasticity::Compliance::new([[1.2, -0.2, 0.0], [-0.2, 1.1, 0.0], [0.0, 0.0, 1.4]]);
    let elastic = plasticity::ElasticCompliance::InStressFrame(c.rows());
    let model = plasticity::ElastoPlastic::new(elastic, rule).unwrap();
    let (p, q) = (4e-3, 1.2e-3);
    let path = plasticity::path::rotation_path(p, q, 0.0, 90f64.to_radians(), 90);
    let points = plasticity::path::integrate(&model, &path).unwrap();
    // A DEM path that is the model's own.
    let rows: Vec<RotationRow> = path
        .iter()
        .zip(&points)
        .enumerate()
        .map(|(i, (sig, pt))| {
            let e = pt.eps();
            RotationRow {
                row: i,
                step: i as u64,
                theta_deg: i as f64,
                target_xx: sig.xx,
                target_yy: sig.yy,
                target_xy: sig.xy,
                sigma_xx: sig.xx,
                sigma_yy: sig.yy,
                sigma_xy: sig.xy,
                p,
                q,
                eta: q / p,
                sigma_axis_deg: i as f64,
                stress_error: 0.0,
                eps_xx: e.xx,
                eps_yy: e.yy,
                eps_xy: e.xy,
                porosity: 0.15,
                coordination: 4.0,
                coordination_no_rattlers: 4.1,
                anisotropy: 0.1,
                fabric_axis_deg: i as f64,
                unbalanced: 0.0,
                kinetic_ratio: 0.0,
            }
        })
        .collect();
    let state = results::rotation::RotatedState {
        name: "eta030".into(),
        eta: q / p,
        rows,
        predictions: vec![results::rotation::Prediction {
            model: results::rotation::PathModel::State,
            points,
        }],
        elastic,
        kbar,
    };
    let m = results::rotation::metrics(&state);
    assert_eq!(m.spans.len(), 4);
    // The rule holds unit vectors.
    let (n1, m1) = (n1 * (1.0 / n1.norm()), m1 * (1.0 / m1.norm()));
    let want =
        plasticity::Components::new(k1 * kbar * m1.q * n1.d, k1 * kbar * m1.q * n1.s, k2 * kbar);
    for sp in &m.spans {
        let rule = sp.rule.unwrap();
        for (got, want) in [(rule, want), (sp.dem, want)] {
            assert!(
                (got - want).norm() < 1e-9 * want.norm(),
                "span {}–{}°: {got:?} against {want:?}",
                sp.from,
                sp.to
            );
        }
    }
    // The rule's own path has no error, in strain or in the angle of its
    // plastic rate: ψ = ½·atan2(K2, K1·m1_q·N̂1_s) ahead of the stress.
    let own = &m.models[0];
    for e in own.plastic.iter().chain(&own.total).flatten() {
        assert!(e.abs() < 1e-9, "{e}");
    }
    for e in own.psi_error_deg.iter().flatten() {
        assert!(e.abs() < 1e-9, "{e}");
    }
    let psi = 0.5 * (k2).atan2(k1 * m1.q * n1.s).to_degrees();
    for d in m.dem.iter().flatten() {
        let got = d.psi_plastic_deg.unwrap();
        assert!((got - psi).abs() < 1e-6, "ψ(dε_p) {got}° against {psi}°");
    }
}

#[test]
fn a_rotation_reprobed_along_the_way_keeps_its_rows_and_fits_each_angle() {
    let tmp = tempfile::tempdir().unwrap();
    let mut s = common::small_scene("tiny-rotation-reprobe", 300, &[0.3]);
    s.rotation.final_angle_deg = 20.0;
    s.rotation.step_deg = 5.0;
    let plain = RunDir::new(tmp.path().join("plain"));
    let prepared = loading::prepare(&s, &plain).unwrap();
    let probed = RunDir::new(tmp.path().join("reprobed"));
    copy_dir(plain.root(), probed.root());
    rotation::rotate(&s, &plain, &prepared.states).unwrap();

    // The whole study on the other copy: probes, fit, the rotation with
    // its re-probes, the report.
    s.rotation.enabled = true;
    s.rotation.reprobe_deg = vec![10.0, 20.0];
    s.rotation.reprobe_rings = 3;
    s.rotation.reprobe_per_ring = 8;
    std::fs::write(probed.scene(), s.to_toml()).unwrap();
    let file = write_scene(tmp.path(), &s);
    common::ok(&common::noncoax(&[
        "study",
        "--scene",
        file.to_str().unwrap(),
        "--out",
        probed.root().to_str().unwrap(),
    ]));
    // Storing relaxes a copy: the rotation's rows are the same bit for bit.
    let csv = |r: &RunDir| std::fs::read(r.rotation_csv("eta030")).unwrap();
    assert!(csv(&plain) == csv(&probed), "storing changed the rotation");

    let rows: Vec<RotationRow> = read_csv(&probed.rotation_csv("eta030")).unwrap();
    for angle in [0.0, 10.0, 20.0] {
        let sub = probed.rotated_run(angle);
        let records: Vec<loading::StateRecord> = run_folder::read_json(&sub.states_json()).unwrap();
        assert_eq!(records.len(), 1);
        let rec = &records[0];
        assert!(rec.converged, "{angle}°: {rec:?}");
        // The stored state holds the stress of its angle: η of the state,
        // the least compressive axis at θ.
        let sig = plasticity::Sym2::new(rec.sigma[0], rec.sigma[1], rec.sigma[2]);
        let axis = sig.principal_angle().to_degrees();
        let off = (axis - angle + 90.0).rem_euclid(180.0) - 90.0;
        assert!(off.abs() < 0.5, "{angle}°: stress axis at {axis}°");
        assert!((rec.eta - 0.3).abs() < 2e-3, "{angle}°: η {}", rec.eta);
        // Probed in the 25 directions of 3 rings of 8 and the pole, and
        // fitted.
        let table: Vec<probe::probes::ProbeRow> = read_csv(&sub.probe_csv("eta030")).unwrap();
        assert_eq!(table.len(), 25);
        let fits: Vec<calib::FitRow> = run_folder::read_json(&sub.fits_json()).unwrap();
        assert_eq!(fits.len(), 1, "{angle}°");
        assert!(fits[0].k1_kbar > 0.0);
        if angle > 0.0 {
            let row = rows.iter().find(|r| r.theta_deg == angle).unwrap();
            assert!((rec.p / row.p - 1.0).abs() < 2e-3);
        }
    }
    // At 0° the stored state itself.
    assert_eq!(
        std::fs::read(probed.rotated_run(0.0).state("eta030")).unwrap(),
        std::fs::read(probed.state("eta030")).unwrap()
    );
    // Done is done: nothing runs again.
    let before = std::fs::read(probed.rotated_run(20.0).fits_json()).unwrap();
    study::stages::rotate(&probed).unwrap();
    assert_eq!(
        std::fs::read(probed.rotated_run(20.0).fits_json()).unwrap(),
        before
    );

    // The report's table: one row per angle, ratios of 1 at 0°.
    let t: Vec<std::collections::HashMap<String, String>> =
        read_csv(&probed.root().join("tables/rotation-reprobe.csv")).unwrap();
    let angles: Vec<&str> = t.iter().map(|r| r["theta_deg"].as_str()).collect();
    assert_eq!(angles, ["0", "10", "20"]);
    assert_eq!(t[0]["k1_ratio"], "1");

    // Angles that are no row end, or beyond the path, are refused with the
    // field.
    for bad in [7.0, 25.0, 0.0] {
        let mut b = s.clone();
        b.rotation.reprobe_deg = vec![bad];
        let err = b.validate("test").unwrap_err().to_string();
        assert!(err.contains("rotation.reprobe_deg"), "{bad}: {err}");
    }
}

fn rotation_models() -> Vec<&'static str> {
    results::rotation::PathModel::ALL
        .iter()
        .map(|m| m.name())
        .collect()
}
