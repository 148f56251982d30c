//! The probe ramp: its shape and its length in wave crossings of the cell.

use noncoax::pipeline;
use probe::RunDir;
use probe::probes::ProbeRow;
use probe::run::{read_csv, read_json};
use probe::scene::{ElasticMethod, RampShape};
use probe::statics::StateElastic;

mod common;

/// A stress wave crosses a cell `√N` times wider in `√N` times as long: the
/// crossing from each state's own elastic tensor, at 250 and 1,000 discs.
#[test]
fn the_wave_crossing_grows_as_the_width_of_the_cell() {
    let tmp = tempfile::tempdir().unwrap();
    let crossing = |n: usize| {
        let scene = common::small_scene(&format!("w{n}"), n, &[0.2]);
        let run = RunDir::new(tmp.path().join(format!("w{n}")));
        probe::prepare(&scene, &run).unwrap();
        let records = pipeline::states(&run).unwrap();
        let t = probe::statics::elastic_tensors(&run, &records).unwrap();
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
    probe::prepare(&scene, &linear).unwrap();
    let mut cosine_scene = scene.clone();
    cosine_scene.probes.ramp_shape = RampShape::Cosine;
    let cosine = RunDir::new(tmp.path().join("cosine"));
    assert!(probe::share_prepared(&cosine_scene, &linear, &cosine).unwrap());
    pipeline::probe(&linear).unwrap();
    pipeline::probe(&cosine).unwrap();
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
