//! The study's main result on a small multi-η study, asserted as a result
//! and not by signs alone: a `quick` study of a packing that is not one of
//! the committed ten-seed `quick` ensemble's (seed 11) must
//! - give K1 rising with η and K2 > 0;
//! - be non-coaxial by more than its own intervals: `M̂1·ŝ` and `N̂1·ŝ`
//!   bounded away from 0 by their bootstrap intervals, `M̂1` more than its
//!   interval away from `d̂` (coaxial flow has `M̂1 = N̂1 = d̂`);
//! - lie within the scatter between packings of that ensemble
//!   (`data/results/ensemble-scatter/quick-400/`): every fitted parameter
//!   within three of its standard deviations (widened by `√(1 + 1/n)` for
//!   the uncertainty of the ensemble's own mean), so that a change of the
//!   engine or of the procedure that moves the result by more than the
//!   sampling scatter fails here;
//! - and its non-coaxial rule must predict the probes it was not fitted to
//!   better than coaxial plasticity does, by a tenth at least
//!   (`baselines.json`, 5-fold cross-validation over the directions; 0.78,
//!   0.58 and 0.53 of coaxial plasticity's error at η = 0.15, 0.30, 0.40 as
//!   measured);
//! - and do so on a path it was not fitted to: with the principal axes of
//!   stress turned by 45° at constant p and q, the rule calibrated at each
//!   state predicts the accumulated plastic strain with less than 0.9 of
//!   coaxial plasticity's error at 5°, 15° and 45°, and the DEM's plastic
//!   strain rate is itself non-coaxial (its axes ahead of the stress's by
//!   between 5° and 40°; coaxial flow has 0°, a rate purely along q̂ 45°).

use crate::common::{noncoax, ok};
use std::collections::HashMap;
use std::path::Path;

/// `(state, quantity) → (n, mean, std)` of the committed ensemble's
/// `tables/ensemble-fits.csv`.
fn ensemble() -> HashMap<(String, String), (f64, f64, f64)> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("data/results/ensemble-scatter/quick-400/tables/ensemble-fits.csv");
    let mut reader = csv::Reader::from_path(&path).unwrap();
    let mut out = HashMap::new();
    for rec in reader.records() {
        let rec = rec.unwrap();
        let num = |i: usize| rec[i].parse::<f64>().ok();
        if let (Some(n), Some(mean), Some(std)) = (num(2), num(3), num(4)) {
            out.insert((rec[0].to_string(), rec[1].to_string()), (n, mean, std));
        }
    }
    out
}

fn json(path: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    serde_json::from_str(&text).unwrap()
}

fn f(v: &serde_json::Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

#[test]
fn a_small_study_gives_the_main_result_within_the_scatter_between_packings() {
    let dir = tempfile::tempdir().unwrap();
    let scene = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("data/scenes/quick.toml"),
    )
    .unwrap()
    .replace("seed = 7", "seed = 11");
    assert!(scene.contains("seed = 11"), "quick.toml names its seed");
    assert!(!scene.contains("[rotation]"), "quick.toml has no rotation");
    let scene = format!("{scene}\n[rotation]\nenabled = true\nfinal_angle_deg = 45.0\n");
    let scene_file = dir.path().join("quick-11.toml");
    std::fs::write(&scene_file, scene).unwrap();
    let run = dir.path().join("run");
    ok(&noncoax(&[
        "study",
        scene_file.to_str().unwrap(),
        "--out",
        run.to_str().unwrap(),
    ]));
    let fits = json(&run.join("fits.json"));
    let fits = fits.as_array().unwrap();
    assert_eq!(fits.len(), 3, "three stored states");
    let ensemble = ensemble();

    let k1: Vec<f64> = fits.iter().map(|r| f(&r["k1_kbar"])).collect();
    assert!(
        k1.windows(2).all(|w| w[1] > w[0]),
        "K1 rises with η: {k1:?}"
    );
    for r in fits {
        let state = r["state"].as_str().unwrap();
        assert!(f(&r["k2_kbar"]) > 0.0, "{state}: K2 {}", r["k2_kbar"]);
        // Non-coaxial by more than the intervals: the ŝ components' intervals
        // exclude 0, and M̂1·d̂'s interval excludes 1 (M̂1 = d̂).
        let ci = |key: &str, i: usize| [f(&r[key][i][0]), f(&r[key][i][1])];
        let [m1s_lo, _] = ci("m1_ci", 1);
        let [n1s_lo, _] = ci("n1_ci", 1);
        let [_, m1d_hi] = ci("m1_ci", 0);
        assert!(
            m1s_lo > 0.0,
            "{state}: M̂1·ŝ interval reaches 0: {}",
            r["m1_ci"]
        );
        assert!(
            n1s_lo > 0.0,
            "{state}: N̂1·ŝ interval reaches 0: {}",
            r["n1_ci"]
        );
        assert!(
            m1d_hi < 0.9,
            "{state}: M̂1 within its interval of d̂: {}",
            r["m1_ci"]
        );

        // Within the scatter between packings of the committed ensemble.
        let values = [
            ("k1_kbar", f(&r["k1_kbar"])),
            ("k2_kbar", f(&r["k2_kbar"])),
            ("m1_d", f(&r["m1"][0])),
            ("m1_s", f(&r["m1"][1])),
            ("m1_q", f(&r["m1"][2])),
            ("n1_d", f(&r["n1"][0])),
            ("n1_s", f(&r["n1"][1])),
        ];
        for (q, v) in values {
            let (n, mean, std) = ensemble[&(state.to_string(), q.to_string())];
            assert!(n >= 10.0 && std > 0.0, "{state} {q}: n {n}, std {std}");
            let z = (v - mean) / (std * (1.0 + 1.0 / n).sqrt());
            assert!(
                z.abs() < 3.0,
                "{state} {q}: {v} is {z:.2} standard deviations from the ensemble's {mean} ± {std}"
            );
        }
    }

    // Out of sample, on the DEM's own probes, the non-coaxial rule beats
    // coaxial plasticity at every state.
    let baselines = json(&run.join("baselines.json"));
    let cv = |state: &str, model: &str| {
        let row = baselines
            .as_array()
            .unwrap()
            .iter()
            .find(|b| b["state"] == state && b["model"] == model)
            .unwrap_or_else(|| panic!("{state} {model} in baselines.json"));
        f(&row["cross_validated"]["rms_all"])
    };
    for r in fits {
        let state = r["state"].as_str().unwrap();
        let (rule, coaxial) = (cv(state, "non-coaxial"), cv(state, "coaxial"));
        assert!(
            rule < 0.9 * coaxial,
            "{state}: cross-validated rms {rule} of the rule against {coaxial} of coaxial plasticity"
        );
    }

    // On the rotation path.
    let table = |name: &str| -> Vec<HashMap<String, String>> {
        run_folder::read_csv(&run.join("tables").join(name)).unwrap()
    };
    let (rows, dem) = (table("rotation.csv"), table("rotation-dem.csv"));
    for r in fits {
        let state = r["state"].as_str().unwrap();
        let err = |model: &str, angle: u32| -> f64 {
            let row = rows
                .iter()
                .find(|x| x["state"] == state && x["model"] == model)
                .unwrap_or_else(|| panic!("{state} {model} in rotation.csv"));
            row[&format!("plastic_error_{angle}deg")].parse().unwrap()
        };
        for angle in [5, 15, 45] {
            let (rule, coaxial) = (err("non-coaxial (state)", angle), err("coaxial", angle));
            assert!(
                rule < 0.9 * coaxial,
                "{state} at {angle}°: plastic error {rule} of the rule against {coaxial} of coaxial plasticity"
            );
            let psi: f64 = dem
                .iter()
                .find(|x| x["state"] == state && x["theta_deg"] == angle.to_string())
                .unwrap_or_else(|| panic!("{state} at {angle}° in rotation-dem.csv"))["psi_plastic_deg"]
                .parse()
                .unwrap();
            assert!(
                (5.0..40.0).contains(&psi),
                "{state} at {angle}°: the DEM's plastic strain rate {psi}° from the stress axes"
            );
        }
    }
}
