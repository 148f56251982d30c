//! The probe table's frame columns: `dσ`, `dε` and `dε_p` on `(d̂, ŝ, q̂)`
//! of the state's stress beside the tensor components, and tables written
//! before those columns existed still read.

use plasticity::Sym2;
use probe::probes::ProbeRow;
use run_folder::RunDir;
use run_folder::read_csv;

use crate::common;

/// The components `(A:d̂, A:ŝ, A:q̂)` of `a` on the frame of `sigma`, from
/// the definitions of `docs/conventions.md` written out here (Mandel
/// vectors, `d̂ = [1, 1, 0]/√2`, `ŝ` the unit deviator,
/// `q̂ ∝ [−√2σxy, √2σxy, σxx − σyy]`), not from the library's frame.
fn frame(sigma: &Sym2, a: &Sym2) -> [f64; 3] {
    let r2 = 2f64.sqrt();
    let unit = |v: [f64; 3]| {
        let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        v.map(|x| x / n)
    };
    let m = 0.5 * (sigma.xx + sigma.yy);
    let d = [1.0 / r2, 1.0 / r2, 0.0];
    let s = unit([sigma.xx - m, sigma.yy - m, r2 * sigma.xy]);
    let q = unit([-r2 * sigma.xy, r2 * sigma.xy, sigma.xx - sigma.yy]);
    let v = [a.xx, a.yy, r2 * a.xy];
    let dot = |u: [f64; 3]| u[0] * v[0] + u[1] * v[1] + u[2] * v[2];
    [dot(d), dot(s), dot(q)]
}

#[test]
fn frame_columns_are_the_tensor_columns_on_the_states_frame() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = common::small_scene("frame", 300, &[0.3]);
    let run = RunDir::new(tmp.path().join("run"));
    loading::prepare(&scene, &run).unwrap();
    common::probe(&run).unwrap();
    let state = loading::stored_states(&run)
        .unwrap()
        .into_iter()
        .find(|s| s.name == "eta030")
        .unwrap();
    let sigma = Sym2::new(state.sigma[0], state.sigma[1], state.sigma[2]);
    let rows: Vec<ProbeRow> = read_csv(&run.probe_csv("eta030")).unwrap();
    assert_eq!(rows.len(), 9);
    let size = scene.probes.size * state.p;
    let close = |a: f64, b: f64, scale: f64| (a - b).abs() <= 1e-9 * scale;
    for r in &rows {
        let ds = frame(&sigma, &Sym2::new(r.dsig_xx, r.dsig_yy, r.dsig_xy));
        let de = frame(&sigma, &Sym2::new(r.deps_xx, r.deps_yy, r.deps_xy));
        // The plastic strain as the total less the elastic, from the table's
        // own tensor columns.
        let e = [
            r.deps_e_xx.unwrap(),
            r.deps_e_yy.unwrap(),
            r.deps_e_xy.unwrap(),
        ];
        let dp = frame(
            &sigma,
            &Sym2::new(r.deps_xx - e[0], r.deps_yy - e[1], r.deps_xy - e[2]),
        );
        let got = |v: Option<f64>| v.expect("frame column written");
        let scale_e = (de[0] * de[0] + de[1] * de[1] + de[2] * de[2]).sqrt();
        for (a, b, scale) in [
            (got(r.dsig_d), ds[0], size),
            (got(r.dsig_s), ds[1], size),
            (got(r.dsig_q), ds[2], size),
            (got(r.deps_d), de[0], scale_e),
            (got(r.deps_s), de[1], scale_e),
            (got(r.deps_q), de[2], scale_e),
            (got(r.deps_p_d), dp[0], scale_e),
            (got(r.deps_p_s), dp[1], scale_e),
            (got(r.deps_p_q), dp[2], scale_e),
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
