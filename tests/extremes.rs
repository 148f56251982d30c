//! The extremes of the user's brief: each gives a finite, stable answer or a
//! clear error, never NaN passed on and never a hang (every stage has a
//! step cap).

use loading::StageError;
use plasticity::Sym2;
use probe::probes::Checks;
use probe::probes::ProbeRow;
use run_folder::RunDir;
use run_folder::read_csv;
use scene::Loaded;
use scene::Scene;

use crate::common;

/// A small scene: 300 discs, nine directions, one state at `eta`, a short
/// bootstrap.
fn small(name: &str, eta: f64) -> Scene {
    let mut s = common::small_scene(name, 300, &[eta]);
    s.seed = 3;
    s.fit.insert("bootstrap".into(), toml::Value::Integer(20));
    s
}

fn loaded(scene: Scene) -> Loaded {
    let fit = toml::Value::Table(scene.fit.clone()).try_into().unwrap();
    Loaded { scene, fit }
}

/// prepare and probe; the probe tables and checks.
fn probed(dir: &std::path::Path, scene: Scene) -> (RunDir, Vec<Checks>) {
    let run = RunDir::new(dir.join(&scene.name));
    study::stages::prepare(&loaded(scene), &run).unwrap();
    let checks = common::probe(&run).unwrap();
    (run, checks)
}

fn rows(run: &RunDir, state: &str) -> Vec<ProbeRow> {
    read_csv(&run.probe_csv(state)).unwrap()
}

fn all_finite(rows: &[ProbeRow]) -> bool {
    rows.iter().all(|r| {
        [
            r.dsig_xx, r.dsig_yy, r.dsig_xy, r.deps_xx, r.deps_yy, r.deps_xy,
        ]
        .into_iter()
        .chain(r.elastic_strain().expect("probed with elastic twins"))
        .all(|v| v.is_finite())
    })
}

fn compliance(r: &ProbeRow, elastic: bool) -> f64 {
    let de = if elastic {
        plasticity::Sym2::from_array(r.elastic_strain().expect("an elastic twin"))
    } else {
        Sym2::new(r.deps_xx, r.deps_yy, r.deps_xy)
    };
    de.norm() / Sym2::new(r.dsig_xx, r.dsig_yy, r.dsig_xy).norm()
}

#[test]
fn near_the_peak_the_compliance_is_large_but_finite() {
    let tmp = tempfile::tempdir().unwrap();
    let mut s = small("peak", 0.3);
    s.seed = 7;
    s.packing.n = 400;
    s.loading.stored_ratios = vec![0.3, 0.48];
    let (run, checks) = probed(tmp.path(), s);
    for st in ["eta030", "eta048"] {
        assert!(all_finite(&rows(&run, st)), "{st}");
    }
    let (fits, _) = study::stages::fit(&run).unwrap();
    let k1 = |st: &str| fits.iter().find(|f| f.state == st).unwrap().k1_kbar;
    assert!(
        k1("eta048") > 10.0 * k1("eta030"),
        "K1 grows towards the peak: {} vs {}",
        k1("eta048"),
        k1("eta030")
    );
    assert!(
        fits.iter()
            .all(|f| f.k1_kbar.is_finite() && f.k2_over_k1.is_finite())
    );
    for c in &checks {
        assert!(
            c.homogeneity_ratio.unwrap().is_finite() && c.null_drift_ratio.unwrap().is_finite()
        );
    }
}

#[test]
fn a_ratio_above_the_peak_is_a_clear_error() {
    let tmp = tempfile::tempdir().unwrap();
    let mut s = small("above", 0.3);
    s.seed = 7;
    s.packing.n = 400;
    s.loading.stored_ratios = vec![0.3, 0.7];
    s.loading.max_axial_strain = 0.03;
    let run = RunDir::new(tmp.path().join("above"));
    match loading::prepare(&s, &run) {
        Err(e @ StageError::PeakBelowTarget { .. }) => {
            let msg = e.to_string();
            assert!(msg.contains("peaked") && msg.contains("0.7"), "{msg}");
        }
        other => panic!("expected PeakBelowTarget, got {other:?}"),
    }
    // The states below the peak were stored and stay usable.
    assert!(run.state("eta030").exists());
}

#[test]
fn the_isotropic_state_is_probed_in_the_reference_frame() {
    let tmp = tempfile::tempdir().unwrap();
    let mut s = small("iso", 0.3);
    s.probes.states = vec!["iso".into(), "eta030".into()];
    let (run, _) = probed(tmp.path(), s);
    let iso = rows(&run, "iso");
    assert!(all_finite(&iso));
    assert!(iso.iter().all(|r| r.converged_all()));
    // Isotropic elasticity: the same elastic compliance along ±ŝ.
    let c = |az: f64| {
        compliance(
            iso.iter()
                .find(|r| r.elevation_deg == 0.0 && r.azimuth_deg == az)
                .unwrap(),
            true,
        )
    };
    assert!(
        (c(90.0) / c(270.0) - 1.0).abs() < 0.1,
        "{} vs {}",
        c(90.0),
        c(270.0)
    );
    // The fit refuses the isotropic state (ŝ undefined) as data and fits the other.
    let (fits, _) = study::stages::fit(&run).unwrap();
    assert_eq!(fits.len(), 1);
    let failures: Vec<calib::FitFailure> =
        run_folder::read_json(&run.root().join("fit-errors.json")).unwrap();
    assert_eq!(failures.len(), 1);
    assert!(
        failures[0].error.contains("isotropic"),
        "{}",
        failures[0].error
    );
}

#[test]
fn probe_sizes_from_1e_5_to_1e_1() {
    let tmp = tempfile::tempdir().unwrap();
    let mut elastic = Vec::new();
    for size in [1e-5_f64, 1e-3, 1e-1] {
        let mut s = small(&format!("size{}", size.log10().round() as i32), 0.3);
        s.probes.size = size;
        s.probes.stress_tol = size / 50.0;
        // Equilibrium must be judged against the probe's own force changes.
        s.probes.unbalanced_tol = s.probes.unbalanced_tol.min(size / 20.0);
        // And the stored state must be at rest to well within it: its drift
        // over a probe's duration would otherwise swamp a tiny probe.
        s.loading.unbalanced_tol = 1e-7;
        s.loading.stress_tol = 1e-7;
        s.probes.homogeneity_directions = 0;
        s.probes.null_probe = false;
        let (run, _) = probed(tmp.path(), s);
        let r = rows(&run, "eta030");
        assert!(all_finite(&r), "size {size}");
        assert!(r.iter().all(|r| r.converged_all()), "size {size}");
        let along_s = r
            .iter()
            .find(|r| r.elevation_deg == 0.0 && r.azimuth_deg == 90.0)
            .unwrap();
        elastic.push(compliance(along_s, true));
    }
    // The elastic response is linear: the same compliance from 1e-5·p to 1e-3·p.
    assert!((elastic[0] / elastic[1] - 1.0).abs() < 0.05, "{elastic:?}");
    assert!(elastic[2].is_finite() && elastic[2] > 0.0);
}

#[test]
fn stiffness_levels_from_1e_5_to_1e_2() {
    let tmp = tempfile::tempdir().unwrap();
    for level in [1e-5_f64, 1e-2] {
        let mut s = small(&format!("stiff{}", level.log10().round() as i32), 0.2);
        s.compaction.pressure_kbar = level;
        let (run, checks) = probed(tmp.path(), s);
        let r = rows(&run, "eta020");
        assert!(
            all_finite(&r) && r.iter().all(|r| r.converged),
            "p/k̄ = {level}"
        );
        assert!(
            checks[0].elastic_r2.unwrap() > 0.99,
            "p/k̄ = {level}: {checks:?}"
        );
    }
}

/// The probe of the in-plane ring at azimuth `az` (90°: along ŝ, loading;
/// 270°: along −ŝ, unloading).
fn in_plane(rows: &[ProbeRow], az: f64) -> &ProbeRow {
    rows.iter()
        .find(|r| r.elevation_deg == 0.0 && r.azimuth_deg == az)
        .unwrap()
}

fn norm(a: [f64; 3]) -> f64 {
    Sym2::from_array(a).norm()
}

#[test]
fn friction_from_zero_to_no_sliding() {
    // μ = 0: a packing that slides freely still gives finite, fittable
    // plastic strains.
    let tmp = tempfile::tempdir().unwrap();
    let mut s = small("mu0", 0.1);
    s.friction.shearing = scene::Mu::Value(0.0);
    let (run, _) = probed(tmp.path(), s);
    assert!(all_finite(&rows(&run, "eta010")));
    let (fits, _) = study::stages::fit(&run).unwrap();
    assert!(fits[0].k1_kbar.is_finite() && fits[0].k1_kbar > 0.0);

    // The study's friction: plastic strain comes from sliding, so at
    // η = 0.3 loading along ŝ strains plastically about as much as
    // elastically (here twice as much), while unloading along −ŝ, which
    // pushes no contact towards its limit, leaves less plastic strain than
    // the state drifts by in a probe's time (the null probe).
    let (run, _) = probed(tmp.path(), small("mu0577", 0.3));
    let r = rows(&run, "eta030");
    let (load, unload) = (in_plane(&r, 90.0), in_plane(&r, 270.0));
    let plastic = |row: &ProbeRow| norm(row.plastic_strain().unwrap());
    let elastic = |row: &ProbeRow| norm(row.elastic_strain().unwrap());
    assert!(
        plastic(load) > 0.5 * elastic(load),
        "loading: |dε_p| = {:e}, |dε_e| = {:e}",
        plastic(load),
        elastic(load)
    );
    let null = probe::probes::read_result(
        &run,
        &probe::probes::Task {
            state: "eta030".into(),
            kind: probe::probes::Kind::Null,
            direction: 0,
            twin: probe::probes::Twin::Total,
        },
    )
    .unwrap();
    assert!(
        plastic(unload) < norm(null.deps),
        "unloading: |dε_p| = {:e}, drift {:e}",
        plastic(unload),
        norm(null.deps)
    );

    // Sliding suppressed in the total runs too: then a total run and its
    // elastic twin are the same computation (same checkpoint, controls and
    // friction), so they agree bit for bit and dε_p is exactly zero. This
    // checks that a twin differs from its total run by the friction alone.
    let mut s = small("nosliding", 0.1);
    s.friction.shearing = scene::Mu::Named(scene::MuName::NoSliding);
    assert_eq!(s.friction.elastic, s.friction.shearing);
    let (run, _) = probed(tmp.path(), s);
    let r = rows(&run, "eta010");
    assert!(all_finite(&r));
    for row in &r {
        let task = |twin| probe::probes::Task {
            state: "eta010".into(),
            kind: probe::probes::Kind::Direction,
            direction: row.index,
            twin,
        };
        let total = probe::probes::read_result(&run, &task(probe::probes::Twin::Total)).unwrap();
        let mut twin =
            probe::probes::read_result(&run, &task(probe::probes::Twin::Elastic)).unwrap();
        twin.task = total.task.clone();
        assert_eq!(total, twin, "direction {}", row.index);
        assert_eq!(row.plastic_strain(), Some([0.0; 3]));
    }
    // No plastic mechanism to fit: a clear error, not NaN.
    let err = study::stages::fit(&run).unwrap_err().to_string();
    assert!(err.contains("loading"), "{err}");
}

#[test]
fn radius_ratio_one_and_large_and_few_discs() {
    let tmp = tempfile::tempdir().unwrap();
    let mut mono = small("mono", 0.1);
    mono.packing.r_max = mono.packing.r_min;
    // On a monodisperse packing every contact is as stiff and light as the
    // critical step assumes, and at quick's probe time step 0.5 no probe
    // settles (0 of 9, measured): it probes at the preparation's.
    mono.probes.dt_safety = scene::Inherited::INTEGRATION;
    mono.probes.damping = scene::Inherited::INTEGRATION;
    let mut wide = small("wide", 0.1);
    wide.packing.r_min = 0.2;
    let mut few = small("few", 0.1);
    few.packing.n = 12;
    for s in [mono, wide, few] {
        let name = s.name.clone();
        let (run, checks) = probed(tmp.path(), s);
        assert!(all_finite(&rows(&run, "eta010")), "{name}");
        let r2 = checks[0].elastic_r2;
        assert!(r2.is_some_and(|r| r > 0.99), "{name}: {checks:?}");
    }
}

#[test]
fn too_few_discs_to_fill_the_cell_is_a_clear_error() {
    let mut s = small("two", 0.1);
    s.packing.n = 1;
    let err = s.validate("test").unwrap_err().to_string();
    assert!(err.contains("packing.n"), "{err}");
}
