//! The probe ramp: its shape and its length in wave crossings of the cell.

use probe::elastic::StateElastic;
use probe::probes::ProbeRow;
use run_folder::RunDir;
use run_folder::{read_csv, read_json};
use scene::{ElasticMethod, RampShape};

use crate::common;

/// A stress wave crosses a cell `√N` times wider in `√N` times as long: the
/// crossing from each state's own elastic tensor, at 250 and 1,000 discs.
#[test]
fn the_wave_crossing_grows_as_the_width_of_the_cell() {
    let tmp = tempfile::tempdir().unwrap();
    let crossing = |n: usize| {
        let scene = common::small_scene(&format!("w{n}"), n, &[0.2]);
        let run = RunDir::new(tmp.path().join(format!("w{n}")));
        loading::prepare(&scene, &run).unwrap();
        let records = loading::stored_states(&run).unwrap();
        let t = probe::elastic::elastic_tensors(&run, &records).unwrap();
        t[0].wave_crossing_steps
            .expect("the isotropic state has a tensor")
    };
    let (small, large) = (crossing(250), crossing(1000));
    let ratio = large / small;
    assert!(
        (ratio - 2.0).abs() < 0.2,
        "{small} → {large}: ratio {ratio}"
    );
    // A few hundred steps at these sizes: the cell is some 25 discs wide
    // and a wave moves less than a disc per step.
    assert!(small > 25.0 && small < 2000.0, "{small}");
}

/// A cosine ramp reaches the same stress increment as a linear one, and the
/// same quasi-static strain to well within the probe's own precision.
#[test]
fn a_cosine_ramp_reaches_the_probe_of_a_linear_one() {
    let tmp = tempfile::tempdir().unwrap();
    let mut scene = common::small_scene("ramp", 300, &[0.3]);
    scene.probes.elastic = ElasticMethod::Static;
    scene.probes.states = vec!["eta030".into()];
    let linear = RunDir::new(tmp.path().join("linear"));
    loading::prepare(&scene, &linear).unwrap();
    let mut cosine_scene = scene.clone();
    cosine_scene.probes.ramp_shape = RampShape::Cosine;
    let cosine = RunDir::new(tmp.path().join("cosine"));
    assert!(loading::share_prepared(&cosine_scene, &linear, &cosine).unwrap());
    common::probe(&linear).unwrap();
    common::probe(&cosine).unwrap();
    let rows = |r: &RunDir| -> Vec<ProbeRow> { read_csv(&r.probe_csv("eta030")).unwrap() };
    let (a, b) = (rows(&linear), rows(&cosine));
    assert_eq!(a.len(), b.len());
    let norm = |v: [f64; 3]| (v[0] * v[0] + v[1] * v[1] + 2.0 * v[2] * v[2]).sqrt();
    let mut worst = 0.0f64;
    for (x, y) in a.iter().zip(&b) {
        assert!(x.converged && y.converged);
        let ds = [
            x.dsig_xx - y.dsig_xx,
            x.dsig_yy - y.dsig_yy,
            x.dsig_xy - y.dsig_xy,
        ];
        let size = norm([x.dsig_xx, x.dsig_yy, x.dsig_xy]);
        assert!(norm(ds) < 0.02 * size, "{ds:?} of {size}");
        let de = [
            x.deps_xx - y.deps_xx,
            x.deps_yy - y.deps_yy,
            x.deps_xy - y.deps_xy,
        ];
        worst = worst.max(norm(de) / norm([x.deps_xx, x.deps_yy, x.deps_xy]));
    }
    assert!(worst < 0.1, "strains differ by up to {worst}");
    // The two are different runs: the shape was applied.
    assert_ne!(a[0].deps_xx, b[0].deps_xx);
    let checks: Vec<probe::probes::Checks> = read_json(&cosine.checks_json()).unwrap();
    let tensors: Vec<StateElastic> = read_json(&cosine.elastic_json()).unwrap();
    let crossing = tensors
        .iter()
        .find(|t| t.state == "eta030")
        .and_then(|t| t.wave_crossing_steps)
        .unwrap();
    let ramp = checks[0].ramp_crossings.unwrap();
    assert!((ramp * crossing - scene.probes.ramp_steps as f64).abs() < 1e-6);
}

/// `probes.dt_safety` and `probes.damping` are settings of the probe stage
/// alone: a run that changes them shares the stored states, its probes run
/// at the time step and damping asked for (`"integration"` gives the
/// states' own, bit for bit), and they answer the same quasi-static probe.
#[test]
fn the_probes_own_time_step_and_damping_share_the_states() {
    use scene::Inherited;
    let tmp = tempfile::tempdir().unwrap();
    let mut scene = common::small_scene("numerics", 300, &[0.3]);
    scene.probes.dt_safety = Inherited::INTEGRATION;
    scene.probes.damping = Inherited::INTEGRATION;
    scene.probes.elastic = ElasticMethod::Static;
    scene.probes.states = vec!["eta030".into()];
    scene.probes.directions = vec![0, 3, 8];
    let base = RunDir::new(tmp.path().join("base"));
    loading::prepare(&scene, &base).unwrap();
    let mut fast = scene.clone();
    fast.probes.dt_safety = Inherited::Value(0.4);
    fast.probes.damping = Inherited::Value(0.5);
    let other = RunDir::new(tmp.path().join("fast"));
    assert!(loading::share_prepared(&fast, &base, &other).unwrap());
    // The setup: the state's own numbers by default, the asked-for ones
    // otherwise.
    let a = dem_cell::Assembly::load(&base.state("eta030")).unwrap();
    let tasks = probe::probes::tasks(&scene, &[&loading::stored_states(&base).unwrap()[1]]);
    let own = probe::probes::setup(&scene, &tasks[0], &a).unwrap();
    assert_eq!(own.dt.to_bits(), a.state.params.dt.to_bits());
    assert_eq!(own.damping, a.state.params.damping);
    let set = probe::probes::setup(&fast, &tasks[0], &a).unwrap();
    let d = &a.state.discs;
    let critical = dem_core::critical_time_step(&a.state.params.law, d.min_mass(), d.max_radius());
    assert!((set.dt / critical - 0.4).abs() < 1e-12);
    assert!((a.state.params.dt / critical - scene.integration.dt_safety).abs() < 1e-12);
    assert_eq!(set.damping, 0.5);
    common::probe(&base).unwrap();
    common::probe(&other).unwrap();
    let rows = |r: &RunDir| -> Vec<ProbeRow> { read_csv(&r.probe_csv("eta030")).unwrap() };
    let (x, y) = (rows(&base), rows(&other));
    assert_eq!(x.len(), 3);
    for (x, y) in x.iter().zip(&y) {
        assert!(x.converged && y.converged);
        let e =
            |r: &ProbeRow| (r.deps_xx.powi(2) + r.deps_yy.powi(2) + 2.0 * r.deps_xy.powi(2)).sqrt();
        let de = ((x.deps_xx - y.deps_xx).powi(2)
            + (x.deps_yy - y.deps_yy).powi(2)
            + 2.0 * (x.deps_xy - y.deps_xy).powi(2))
        .sqrt();
        // Another run (not the same bits), the same answer within 5 %.
        assert!(de > 0.0);
        assert!(de < 0.05 * e(x), "direction {}: {de} of {}", x.index, e(x));
    }
    // A hold after the ramp: no probe ends before ramp + hold steps, and a
    // step cap that leaves no room for it is refused.
    let mut held = scene.clone();
    held.probes.hold_steps = 700;
    let hold = RunDir::new(tmp.path().join("hold"));
    assert!(loading::share_prepared(&held, &base, &hold).unwrap());
    common::probe(&hold).unwrap();
    let z = rows(&hold);
    assert_eq!(z.len(), 3);
    let ramp = scene.probes.ramp_steps;
    assert!(
        x.iter().any(|r| r.steps < ramp + 700),
        "the hold must matter here"
    );
    assert!(
        z.iter().all(|r| r.steps >= ramp + 700 && r.converged),
        "{z:?}"
    );
    let text = held.to_toml().replace(
        &format!("\nmax_steps = {}\n", held.probes.max_steps),
        &format!("\nmax_steps = {}\n", ramp + 700),
    );
    let err = scene::Scene::from_toml(&text, "s.toml")
        .unwrap_err()
        .to_string();
    assert!(err.contains("probes.hold_steps"), "{err}");
    // Past the measured stability limit, refused with the key's name.
    let text = fast.to_toml().replace(
        "dt_safety = 0.4",
        &format!("dt_safety = {}", 1.2 * scene::PROBE_DT_SAFETY_MAX),
    );
    let err = scene::Scene::from_toml(&text, "s.toml")
        .unwrap_err()
        .to_string();
    assert!(err.contains("probes.dt_safety"), "{err}");
}
