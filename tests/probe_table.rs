//! The probe table's frame columns: `dσ`, `dε` and `dε_p` on `(d̂, ŝ, q̂)`
//! of the state's stress beside the tensor components, and tables written
//! before those columns existed still read.

use plasticity::{StressBasis, Sym2};
use probe::RunDir;
use probe::probes::ProbeRow;
use probe::run::read_csv;

use crate::common;

#[test]
fn frame_columns_are_the_tensor_columns_on_the_states_frame() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = common::small_scene("frame", 300, &[0.3]);
    let run = RunDir::new(tmp.path().join("run"));
    probe::prepare(&scene, &run).unwrap();
    common::probe(&run).unwrap();
    let state = study::stages::states(&run)
        .unwrap()
        .into_iter()
        .find(|s| s.name == "eta030")
        .unwrap();
    let sigma = Sym2::new(state.sigma[0], state.sigma[1], state.sigma[2]);
    let basis = StressBasis::of(&sigma).unwrap();
    let rows: Vec<ProbeRow> = read_csv(&run.probe_csv("eta030")).unwrap();
    assert_eq!(rows.len(), 9);
    let size = scene.probes.size * state.p;
    let close = |a: f64, b: f64, scale: f64| (a - b).abs() <= 1e-9 * scale;
    for r in &rows {
        let ds = basis.components(&Sym2::new(r.dsig_xx, r.dsig_yy, r.dsig_xy));
        let de = basis.components(&Sym2::new(r.deps_xx, r.deps_yy, r.deps_xy));
        let [px, py, pxy] = r.plastic_strain().unwrap();
        let dp = basis.components(&Sym2::new(px, py, pxy));
        let got = |v: Option<f64>| v.expect("frame column written");
        let scale_e = de.norm();
        for (a, b, scale) in [
            (got(r.dsig_d), ds.d, size),
            (got(r.dsig_s), ds.s, size),
            (got(r.dsig_q), ds.q, size),
            (got(r.deps_d), de.d, scale_e),
            (got(r.deps_s), de.s, scale_e),
            (got(r.deps_q), de.q, scale_e),
            (got(r.deps_p_d), dp.d, scale_e),
            (got(r.deps_p_s), dp.s, scale_e),
            (got(r.deps_p_q), dp.q, scale_e),
        ] {
            assert!(close(a, b, scale), "direction {}: {a} against {b}", r.index);
        }
        // The frame is the state's: a probe at elevation φ has its
        // out-of-plane part Δσ·sin φ (the servo reaches the target to well
        // within 5 %).
        let expected_q = size * r.elevation_deg.to_radians().sin();
        assert!(
            (got(r.dsig_q) - expected_q).abs() < 0.05 * size,
            "direction {} at φ = {}°: dσ_q = {} against {expected_q}",
            r.index,
            r.elevation_deg,
            got(r.dsig_q)
        );
    }
    let pole = rows.iter().find(|r| r.elevation_deg == 90.0).unwrap();
    assert!(pole.dsig_d.unwrap().abs() < 0.05 * size && pole.dsig_s.unwrap().abs() < 0.05 * size);

    // A table without the frame columns (written before them) still reads.
    let text = std::fs::read_to_string(run.probe_csv("eta030")).unwrap();
    let header: Vec<&str> = text.lines().next().unwrap().split(',').collect();
    let keep = header.iter().position(|h| *h == "dsig_d").unwrap();
    let old: String = text
        .lines()
        .map(|l| l.split(',').take(keep).collect::<Vec<_>>().join(",") + "\n")
        .collect();
    let old_path = tmp.path().join("old.csv");
    std::fs::write(&old_path, old).unwrap();
    let old_rows: Vec<ProbeRow> = read_csv(&old_path).unwrap();
    assert_eq!(old_rows.len(), rows.len());
    assert_eq!(old_rows[0].dsig_xx, rows[0].dsig_xx);
    assert_eq!((old_rows[0].dsig_q, old_rows[0].deps_p_q), (None, None));
}
