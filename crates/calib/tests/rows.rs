//! The rows of `fits.json`: the keys the study's tables read, finite
//! numbers, compliances scaled by k̄.

use calib::synthetic::{SyntheticProbes, isotropic_compliance};
use calib::{FitOptions, FitRow, fit_state};
use plasticity::{Components, NonCoaxialRule, Sym2};

fn row(kbar: f64) -> (FitRow, calib::StateFit) {
    let rule = NonCoaxialRule::new(
        2.0,
        0.5,
        Components::new(0.3, 1.0, 0.0),
        Components::new(0.1, 0.9, 0.4),
    )
    .unwrap();
    let mut g = SyntheticProbes::new(Sym2::new(-0.7, -1.3, 0.0), isotropic_compliance(0.5, 1.2));
    g.noise = 0.02;
    let set = g.generate("eta=0.30", &rule).unwrap();
    let fit = fit_state(&set, &FitOptions::default()).unwrap();
    (FitRow::new(&fit, kbar).unwrap(), fit)
}

#[test]
fn row_has_the_keys_of_fits_json() {
    let (row, fit) = row(250.0);
    let v = serde_json::to_value(&row).unwrap();
    for key in [
        "state",
        "eta",
        "k1_kbar",
        "k2_kbar",
        "k2_over_k1",
        "m1",
        "n1",
        "k1_kbar_ci",
        "k2_kbar_ci",
        "k2_over_k1_ci",
        "m1_ci",
        "n1_ci",
        "r2_in_plane",
        "r2_out_of_plane",
        "n_probes",
        "n_converged",
        "elastic_r2",
    ] {
        assert!(v.get(key).is_some(), "missing key {key}");
    }
    assert_eq!(v["state"], "eta=0.30");
    assert!((v["eta"].as_f64().unwrap() - 0.3).abs() < 1e-12);
    assert_eq!(v["n_probes"], 151);
    assert_eq!(v["n_converged"], 151);
    for key in ["k1_kbar_ci", "k2_kbar_ci", "k2_over_k1_ci"] {
        let ci = v[key].as_array().unwrap();
        assert_eq!(ci.len(), 2, "{key}");
        assert!(ci[0].as_f64().unwrap() <= ci[1].as_f64().unwrap());
    }
    for key in ["m1_ci", "n1_ci"] {
        let ci = v[key].as_array().unwrap();
        assert_eq!(ci.len(), 3);
        assert!(ci.iter().all(|c| c.as_array().unwrap().len() == 2));
    }
    assert_eq!(v["m1"].as_array().unwrap().len(), 3);
    assert_eq!(v["n1"][2], 0.0);
    // Compliances times k̄; the ratio is dimensionless.
    assert!((row.k1_kbar - 250.0 * fit.k1()).abs() < 1e-12 * row.k1_kbar);
    assert!((row.k2_kbar - 250.0 * fit.k2()).abs() < 1e-12 * row.k2_kbar);
    let ci = row.k1_kbar_ci.unwrap();
    assert!(ci[0] <= row.k1_kbar && row.k1_kbar <= ci[1]);
    assert!((row.k2_over_k1 - fit.k2() / fit.k1()).abs() < 1e-15);
    assert!(row.elastic_r2.unwrap() > 1.0 - 1e-12);
    let back: FitRow = serde_json::from_value(v).unwrap();
    assert_eq!(back, row);
}

#[test]
fn without_bootstrap_intervals_are_null() {
    let rule = NonCoaxialRule::new(
        2.0,
        0.5,
        Components::new(0.3, 1.0, 0.0),
        Components::new(0.1, 0.9, 0.4),
    )
    .unwrap();
    let g = SyntheticProbes::new(Sym2::new(-0.7, -1.3, 0.0), isotropic_compliance(0.5, 1.2));
    let set = g.generate("s", &rule).unwrap();
    let opts = FitOptions {
        bootstrap: 0,
        ..FitOptions::default()
    };
    let row = FitRow::new(&fit_state(&set, &opts).unwrap(), 1.0).unwrap();
    let v = serde_json::to_value(&row).unwrap();
    assert!(v["k1_kbar_ci"].is_null() && v["m1_ci"].is_null());
    assert_eq!(v["bootstrap_resamples"], 0);
}

#[test]
fn the_state_fit_itself_serialises() {
    let (_, fit) = row(1.0);
    let text = serde_json::to_string(&fit).unwrap();
    assert!(text.contains("\"hinge\"") && text.contains("\"elastic\""));
}
