//! Another code's probes (`noncoax fit --probes`): the probe table of one of
//! our runs gives our fit exactly; the same table in other units and sign
//! and shear conventions gives the same fit with the convention given, and
//! is refused with the wrong one; elastic strains from a compliance; the
//! report of such a folder.

use crate::common::{failed, noncoax, ok, small_scene, write_scene};
use interchange::probe_table::{self, ComplianceRow, Convention, Shear, Sign, TableRow};
use plasticity::Sym2;
use plasticity::flow::Compliance;
use run_folder::RunDir;
use run_folder::{read_csv, write_csv};
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

fn tmp(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("external-probes")
        .join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// A probed and fitted tiny run: 200 discs, the state eta030, nine
/// directions with dynamic elastic twins.
fn run() -> &'static RunDir {
    static R: OnceLock<RunDir> = OnceLock::new();
    R.get_or_init(|| {
        let dir = tmp("source");
        let scene = small_scene("external-source", 200, &[0.3]);
        let file = write_scene(&dir, &scene);
        let loaded = scene::load_scene(file.to_str().unwrap()).unwrap();
        let run = RunDir::new(dir.join("run"));
        study::stages::prepare(&loaded, &run).unwrap();
        crate::common::probe(&run).unwrap();
        study::stages::fit(&run).unwrap();
        run
    })
}

fn json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// Write `rows` as a table in a new folder `name` and make its run there
/// with `convention`, under the source run's scene.
fn fitted(name: &str, rows: &[TableRow], convention: &Convention) -> anyhow::Result<RunDir> {
    let dir = tmp(name);
    let table = dir.join("probes.csv");
    write_csv(&table, rows).unwrap();
    let out = RunDir::new(dir.join("run"));
    let loaded = scene::run_scene(run()).unwrap();
    probe_table::write_run(&table, None, convention, &loaded, &out)?;
    study::stages::fit(&out)?;
    Ok(out)
}

#[test]
fn our_own_probe_table_gives_our_fit_exactly() {
    let rows = probe_table::table_of_run(run()).unwrap();
    assert_eq!(rows.len(), 9);
    let out = fitted("ours", &rows, &Convention::OURS).unwrap();
    assert_eq!(json(&out.fits_json()), json(&run().fits_json()));
    assert_eq!(json(&out.baselines_json()), json(&run().baselines_json()));
    // The probe tables the fit read are ours, but for what the table does
    // not carry (steps, the twins' own stress increments, directions).
    let theirs: Vec<probe::probes::ProbeRow> = read_csv(&out.probe_csv("eta030")).unwrap();
    let ours: Vec<probe::probes::ProbeRow> = read_csv(&run().probe_csv("eta030")).unwrap();
    for (a, b) in theirs.iter().zip(&ours) {
        assert_eq!(a.plastic_strain(), b.plastic_strain());
        assert_eq!((a.dsig_q, a.deps_p_q), (b.dsig_q, b.deps_p_q));
        assert!(
            (a.elevation_deg - b.elevation_deg).abs() < 2.0,
            "{a:?} {b:?}"
        );
    }
    // A second `fit` of the folder fits the same.
    study::stages::fit(&out).unwrap();
    assert_eq!(json(&out.fits_json()), json(&run().fits_json()));
}

/// `rows` as another code writes them: compression positive, stresses in
/// units a thousand times smaller, engineering shear strain.
fn soil_mechanics(rows: &[TableRow]) -> Vec<TableRow> {
    let s = |v: f64| -1000.0 * v;
    let e = |v: f64| -v;
    rows.iter()
        .map(|r| TableRow {
            sigma_xx: s(r.sigma_xx),
            sigma_yy: s(r.sigma_yy),
            sigma_xy: s(r.sigma_xy),
            kbar: 1000.0 * r.kbar,
            dsig_xx: s(r.dsig_xx),
            dsig_yy: s(r.dsig_yy),
            dsig_xy: s(r.dsig_xy),
            deps_xx: e(r.deps_xx),
            deps_yy: e(r.deps_yy),
            deps_xy: 2.0 * e(r.deps_xy),
            deps_e_xx: r.deps_e_xx.map(e),
            deps_e_yy: r.deps_e_yy.map(e),
            deps_e_xy: r.deps_e_xy.map(|v| 2.0 * e(v)),
            ..r.clone()
        })
        .collect()
}

const SOIL: Convention = Convention {
    stress: Sign::Compression,
    strain: Sign::Compression,
    shear: Shear::Engineering,
};

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * b.abs().max(1e-3)
}

#[test]
fn another_codes_units_and_conventions_give_the_same_fit() {
    let rows = soil_mechanics(&probe_table::table_of_run(run()).unwrap());
    let out = fitted("soil", &rows, &SOIL).unwrap();
    let ours: Vec<calib::FitRow> = run_folder::read_json(&run().fits_json()).unwrap();
    let theirs: Vec<calib::FitRow> = run_folder::read_json(&out.fits_json()).unwrap();
    let (a, b) = (&theirs[0], &ours[0]);
    assert!(close(a.k1_kbar, b.k1_kbar), "{} {}", a.k1_kbar, b.k1_kbar);
    assert!(close(a.k2_kbar, b.k2_kbar), "{} {}", a.k2_kbar, b.k2_kbar);
    for k in 0..3 {
        assert!(
            close(a.m1[k], b.m1[k]) && close(a.n1[k], b.n1[k]),
            "{a:?} {b:?}"
        );
    }
    // The command line, with the convention as options.
    let dir = tmp("soil-cli");
    let table = dir.join("probes.csv");
    write_csv(&table, &rows).unwrap();
    let scene = run().scene();
    let said = ok(&noncoax(&[
        "fit",
        dir.join("run").to_str().unwrap(),
        "--probes",
        table.to_str().unwrap(),
        "--scene",
        scene.to_str().unwrap(),
        "--stress-sign",
        "compression",
        "--strain-sign",
        "compression",
        "--shear",
        "engineering",
    ]));
    assert!(
        said.contains("1 states from") && said.contains("eta030"),
        "{said}"
    );
    assert_eq!(
        json(&dir.join("run").join("fits.json")),
        json(&out.fits_json())
    );
}

#[test]
fn a_wrong_convention_is_caught() {
    let rows = soil_mechanics(&probe_table::table_of_run(run()).unwrap());
    // Compression-positive stresses read as tension positive: a state in
    // tension.
    let err = format!(
        "{:#}",
        fitted("wrong-stress", &rows, &Convention::OURS).unwrap_err()
    );
    assert!(
        err.contains("probes.csv, line 2: state eta030 has the pressure")
            && err.contains("--stress-sign"),
        "{err}"
    );
    // The stress's sign right, the strain's wrong: negative elastic work.
    let wrong = Convention {
        strain: Sign::Tension,
        ..SOIL
    };
    let err = format!("{:#}", fitted("wrong-strain", &rows, &wrong).unwrap_err());
    assert!(
        err.contains("probes.csv, line 2: the elastic work") && err.contains("--strain-sign"),
        "{err}"
    );
    // The command line says the same.
    let dir = tmp("wrong-cli");
    let table = dir.join("probes.csv");
    write_csv(&table, &rows).unwrap();
    let err = failed(&noncoax(&[
        "fit",
        dir.join("run").to_str().unwrap(),
        "--probes",
        table.to_str().unwrap(),
        "--scene",
        run().scene().to_str().unwrap(),
    ]));
    assert!(err.contains("--stress-sign"), "{err}");
    // Our own run folder is never overwritten.
    let err = failed(&noncoax(&[
        "fit",
        run().root().to_str().unwrap(),
        "--probes",
        table.to_str().unwrap(),
    ]));
    assert!(err.contains("probes of its own"), "{err}");
}

#[test]
fn elastic_strains_from_a_compliance() {
    let mut rows = probe_table::table_of_run(run()).unwrap();
    // The constant compliance of the twins, given in place of their strains.
    let ds: Vec<Sym2> = rows
        .iter()
        .map(|r| Sym2::new(r.dsig_xx, r.dsig_yy, r.dsig_xy))
        .collect();
    let de: Vec<Sym2> = rows
        .iter()
        .map(|r| {
            Sym2::new(
                r.deps_e_xx.unwrap(),
                r.deps_e_yy.unwrap(),
                r.deps_e_xy.unwrap(),
            )
        })
        .collect();
    let c: Compliance = calib::fit_linear(&ds, &de).unwrap().compliance;
    for r in &mut rows {
        (r.deps_e_xx, r.deps_e_yy, r.deps_e_xy) = (None, None, None);
    }
    let m = c.rows();
    let crow = ComplianceRow {
        state: "eta030".into(),
        c11: m[0][0],
        c12: m[0][1],
        c13: m[0][2],
        c21: m[1][0],
        c22: m[1][1],
        c23: m[1][2],
        c31: m[2][0],
        c32: m[2][1],
        c33: m[2][2],
    };
    let dir = tmp("compliance");
    let (table, cfile) = (dir.join("probes.csv"), dir.join("compliance.csv"));
    write_csv(&table, &rows).unwrap();
    write_csv(&cfile, &[crow]).unwrap();
    let out = RunDir::new(dir.join("run"));
    let loaded = scene::run_scene(run()).unwrap();
    // Without the compliance there is no elastic response.
    let err = format!(
        "{:#}",
        probe_table::write_run(&table, None, &Convention::OURS, &loaded, &out).unwrap_err()
    );
    assert!(err.contains("line 2: no elastic response"), "{err}");
    probe_table::write_run(&table, Some(&cfile), &Convention::OURS, &loaded, &out).unwrap();
    let got: Vec<probe::probes::ProbeRow> = read_csv(&out.probe_csv("eta030")).unwrap();
    for (r, d) in got.iter().zip(&ds) {
        let e = c.apply(d);
        assert_eq!(r.elastic_strain(), Some([e.xx, e.yy, e.xy]));
    }
    let (fits, _) = study::stages::fit(&out).unwrap();
    let ours: Vec<calib::FitRow> = run_folder::read_json(&run().fits_json()).unwrap();
    // The twins' own strains and their constant compliance differ little.
    assert!((fits[0].k1_kbar / ours[0].k1_kbar - 1.0).abs() < 0.2);
}

#[test]
fn the_report_of_another_codes_probes() {
    let rows = probe_table::table_of_run(run()).unwrap();
    let out = fitted("report", &rows, &Convention::OURS).unwrap();
    let r = report::report(&out).unwrap();
    let text = std::fs::read_to_string(&r.markdown).unwrap();
    assert!(text.contains("**The probes of another code**"), "{text}");
    // The fit's figures and tables, and the comparison with the source.
    for f in ["k1-eta030.png", "k2-eta030.png", "envelopes-eta030.png"] {
        assert!(out.figures_dir().join(f).exists(), "{f}");
    }
    assert!(out.comparison_json().exists());
    // Ours says nothing of the kind.
    let ours = report::report(run()).unwrap();
    let text = std::fs::read_to_string(&ours.markdown).unwrap();
    assert!(!text.contains("probes of another code"));
}
