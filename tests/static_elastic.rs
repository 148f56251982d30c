//! The static elastic tensor of real DEM states against the dynamic
//! elastic twins it replaces.

use probe::elastic::StateElastic;
use probe::probes::ProbeRow;
use run_folder::RunDir;
use run_folder::{read_csv, read_json};
use scene::ElasticMethod;

use crate::common;

use common::copy_dir;

#[test]
fn static_compliance_is_the_limit_of_the_dynamic_twins() {
    let tmp = tempfile::tempdir().unwrap();
    let mut scene = common::small_scene("twins", 300, &[0.15, 0.3]);
    // Small probes, so that the twins' own finite-size effect (contacts
    // that open or close under the probe, about 1 % at Δσ = 1e-2·p) stays
    // below the tolerance.
    scene.probes.size = 3e-3;
    let dynamic = RunDir::new(tmp.path().join("dynamic"));
    loading::prepare(&scene, &dynamic).unwrap();
    // A copy of the same stored states, probed with the static tensor.
    let stat = RunDir::new(tmp.path().join("static"));
    copy_dir(dynamic.root(), stat.root());
    let checks = common::probe(&dynamic).unwrap();

    // Every state has a tensor, the isotropic one included, and on the
    // probed states it is the twins' compliance to well within a per cent
    // (the twins' own fit scatters by about 0.1 %).
    let tensors: Vec<StateElastic> = read_json(&dynamic.elastic_json()).unwrap();
    assert_eq!(
        tensors.iter().map(|t| t.state.as_str()).collect::<Vec<_>>(),
        ["iso", "eta015", "eta030"]
    );
    for t in &tensors {
        let e = t
            .tensor
            .as_ref()
            .unwrap_or_else(|| panic!("{}: {:?}", t.state, t.error));
        assert!(e.residual < 1e-10 && e.condition.is_finite());
        assert!(e.moduli.bulk > 0.0 && e.moduli.shear_dev > 0.0 && e.moduli.shear_xy > 0.0);
        assert!(
            e.symmetry_defect < 0.02,
            "{}: defect {}",
            t.state,
            e.symmetry_defect
        );
    }
    // Shearing softens the network in the direction of the deviator.
    let g = |name: &str| {
        tensors
            .iter()
            .find(|t| t.state == name)
            .unwrap()
            .tensor
            .as_ref()
            .unwrap()
            .moduli
            .shear_dev
    };
    assert!(
        g("eta030") < g("iso"),
        "G_dev {} at η = 0.3 against {} at iso",
        g("eta030"),
        g("iso")
    );
    for c in &checks {
        let d = c.static_vs_twins.expect("both compliances exist");
        assert!(
            d < 0.01,
            "{}: ‖C_static − C_twins‖/‖C_twins‖ = {d}",
            c.state
        );
    }

    // The static switch: no twin runs, elastic strains C·dσ, the same fit
    // to within its bootstrap interval.
    let mut s =
        scene::Scene::from_toml(&std::fs::read_to_string(stat.scene()).unwrap(), "scene").unwrap();
    s.probes.elastic = ElasticMethod::Static;
    std::fs::write(stat.scene(), s.to_toml()).unwrap();
    common::probe(&stat).unwrap();
    let twin_files = std::fs::read_dir(stat.probe_dir("eta030"))
        .unwrap()
        .filter(|e| {
            e.as_ref()
                .unwrap()
                .file_name()
                .to_string_lossy()
                .contains("elastic")
        })
        .count();
    assert_eq!(twin_files, 0, "a static study runs no elastic twins");
    let rows: Vec<ProbeRow> = read_csv(&stat.probe_csv("eta030")).unwrap();
    let c = &tensors[2].tensor.as_ref().unwrap().compliance;
    for r in &rows {
        let want = c.apply(&plasticity::Sym2::new(r.dsig_xx, r.dsig_yy, r.dsig_xy));
        let got = r.elastic_strain().unwrap();
        for (g, w) in got.iter().zip([want.xx, want.yy, want.xy]) {
            assert!(
                (g - w).abs() <= 1e-12 * want.norm(),
                "{got:?} against {want:?}"
            );
        }
        assert!(r.dsig_e_xx.is_none() && r.steps_elastic.is_none());
    }
    // Probe by probe, every component of the static elastic strain is the
    // twin's, to the twins' own finite-size effect (contacts opening and
    // closing under the probe, well below 1 % at this size).
    let twins: Vec<ProbeRow> = read_csv(&dynamic.probe_csv("eta030")).unwrap();
    let mut compared = 0;
    for r in &rows {
        let Some(t) = twins.iter().find(|t| t.index == r.index) else {
            continue;
        };
        let (Some(s), Some(e)) = (r.elastic_strain(), t.elastic_strain()) else {
            continue;
        };
        let norm = e.iter().map(|x| x * x).sum::<f64>().sqrt();
        for k in 0..3 {
            assert!(
                (s[k] - e[k]).abs() <= 1e-2 * norm,
                "direction {}: component {k} static {} against the twin's {} (norm {norm})",
                r.index,
                s[k],
                e[k]
            );
        }
        compared += 1;
    }
    assert_eq!(compared, rows.len(), "every probe has its twin");
    let (fd, _) = study::stages::fit(&dynamic).unwrap();
    let (fs, _) = study::stages::fit(&stat).unwrap();
    for (a, b) in fd.iter().zip(&fs) {
        let [lo, hi] = a.k1_kbar_ci.expect("bootstrap interval");
        let slack = 0.5 * (hi - lo);
        assert!(
            b.k1_kbar > lo - slack && b.k1_kbar < hi + slack,
            "{}: K1·k̄ static {} against dynamic {} [{lo}, {hi}]",
            a.state,
            b.k1_kbar,
            a.k1_kbar
        );
        assert!((b.k1_kbar / a.k1_kbar - 1.0).abs() < 0.1);
    }
}
