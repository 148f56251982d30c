//! `noncoax compare`: two runs on the same states, probe by probe. A run
//! against a copy of itself agrees exactly; against a run whose probes
//! were made another way (here: dynamic elastic twins against the static
//! solve, the question the command answers for YADE's probes) the figures
//! are those of the two runs' own files.

use results::compare::Comparison;
use run_folder::RunDir;
use scene::ElasticMethod;

use crate::common;

#[test]
fn two_runs_compare_probe_by_probe_and_fit_by_fit() {
    let tmp = tempfile::tempdir().unwrap();
    let mut scene = common::small_scene("compare", 300, &[0.3]);
    scene.probes.rings = 3;
    scene.probes.per_ring = 6;
    scene.probes.homogeneity_directions = 0;
    scene.probes.null_probe = false;
    scene.report.figures = false;
    scene.report.vtk = false;
    scene.probes.states = vec!["eta030".into()];
    let twins = RunDir::new(tmp.path().join("twins"));
    loading::prepare(&scene, &twins).unwrap();
    let mut statics = scene.clone();
    statics.probes.elastic = ElasticMethod::Static;
    let stat = RunDir::new(tmp.path().join("static"));
    assert!(loading::share_prepared(&statics, &twins, &stat).unwrap());
    for run in [&twins, &stat] {
        common::probe(run).unwrap();
        study::stages::fit(run).unwrap();
    }
    let copy = tmp.path().join("copy");
    common::copy_dir(twins.root(), &copy);
    let same = report::compare::write(
        &twins,
        &RunDir::new(&copy),
        ("a", "b"),
        &tmp.path().join("self"),
    )
    .unwrap();
    let s = &same.states[0];
    assert_eq!(s.paired, 19);
    for g in [s.total, s.elastic, s.plastic] {
        assert_eq!(
            (g.relative_rms, g.median, g.max, g.slope),
            (0.0, 0.0, 0.0, 1.0)
        );
    }
    assert_eq!((s.k1_ratio, s.k2_ratio, s.m1_difference), (1.0, 1.0, 0.0));
    // The command, the other way of finding the elastic part.
    let out = tmp.path().join("cmp");
    let o = common::ok(&common::noncoax(&[
        "compare",
        twins.root().to_str().unwrap(),
        stat.root().to_str().unwrap(),
        "--labels",
        "twins,static",
        "--out",
        out.to_str().unwrap(),
    ]));
    assert!(o.contains("eta030"), "{o}");
    let c: Comparison =
        serde_json::from_str(&std::fs::read_to_string(out.join("comparison.json")).unwrap())
            .unwrap();
    let s = &c.states[0];
    // The same total runs: the total strains agree bit for bit.
    assert_eq!(s.total.relative_rms, 0.0);
    // The elastic parts differ, by little.
    assert!(
        s.elastic.relative_rms > 0.0 && s.elastic.relative_rms < 0.1,
        "{:?}",
        s.elastic
    );
    let fit = |r: &RunDir| -> Vec<calib::FitRow> {
        run_folder::read_json(&r.root().join("fits.json")).unwrap()
    };
    let (fa, fb) = (fit(&twins), fit(&stat));
    assert_eq!(s.k1_ratio, fb[0].k1_kbar / fa[0].k1_kbar);
    assert_eq!(s.rule_b.m1, fb[0].m1);
    // The compliance of the static run is the static tensor on the probes.
    let (ca, cb) = (s.compliance_a.unwrap(), s.compliance_b.unwrap());
    assert!(cb[0][0] > 0.0 && cb[2][2] > 0.0);
    let rel = (ca[0][0] - cb[0][0]).abs() / cb[0][0];
    assert!(rel < 0.05, "C_dd of twins and static differ by {rel}");
    for f in [
        "comparison.md",
        "probes-eta030.csv",
        "figures/strains-eta030.svg",
    ] {
        assert!(out.join(f).exists(), "{f}");
    }
    let csv = std::fs::read_to_string(out.join("probes-eta030.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 19);
    // Runs on other states share nothing.
    let err = common::failed(&common::noncoax(&[
        "compare",
        twins.root().to_str().unwrap(),
        tmp.path().to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]));
    assert!(!err.is_empty());
}
