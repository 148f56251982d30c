//! The Python package (`python/`, `pip install ./python`): its pytest suite
//! (`python/tests/`), run against the installed package, with reference
//! values that the Rust crates compute here on the same inputs (the rule,
//! the material model's stress- and strain-driven updates and its tangent,
//! a stress path, a state fit and the comparison models). pytest compares
//! them to the bit, so a package built from other sources fails.
//!
//! Skipped with a message where `noncoax` or pytest cannot be imported by
//! `python3`, except where `NONCOAX_REQUIRE_PYTHON` is set, as CI sets it:
//! there a missing package fails the test.

use std::path::Path;
use std::process::Command;

use calib::synthetic::{SyntheticProbes, isotropic_compliance};
use calib::{FitOptions, FitRow};
use plasticity::path::{integrate, rotation_path};
use plasticity::{
    Compliance, Components, ElasticCompliance, ElastoPlastic, NonCoaxialRule, QBranch, Sym2,
};
use serde_json::{Value, json};

use crate::common;

fn t(s: &Sym2) -> Value {
    json!([s.xx, s.yy, s.xy])
}

fn zone(z: plasticity::Zone) -> Value {
    json!([z.loading, z.branch == QBranch::NonNegative])
}

/// One material case: the rule, the compliance (measured at `at`, turning
/// with the stress), a stress, a stress increment and a strain increment,
/// with what `plasticity` makes of them.
fn material_case(
    rule: NonCoaxialRule,
    compliance: Compliance,
    at: Sym2,
    sigma: Sym2,
    dsigma: Sym2,
    deps: Sym2,
) -> Value {
    let model = ElastoPlastic::new(
        ElasticCompliance::in_stress_frame_of(&compliance, &at).unwrap(),
        rule,
    )
    .unwrap();
    let strain = model.strain(&sigma, &dsigma).unwrap();
    let update = model.stress_increment(&sigma, &deps).unwrap();
    let path = rotation_path(sigma.pressure(), sigma.q(), 0.1, 1.3, 24);
    let points = integrate(&model, &path).unwrap();
    json!({
        "rule": [rule.k1(), rule.k2(), rule.n1().to_array(), rule.m1().to_array()],
        "compliance": compliance.rows(),
        "measured_at": t(&at),
        "sigma": t(&sigma),
        "dsigma": t(&dsigma),
        "deps": t(&deps),
        "plastic": t(&rule.plastic_strain_in(&plasticity::StressBasis::of(&sigma).unwrap(), &dsigma).unwrap()),
        "strain_elastic": t(&strain.elastic),
        "strain_plastic": t(&strain.plastic),
        "update_dsigma": t(&update.dsigma),
        "update_zone": zone(update.zone),
        "update_zones": update.zones.iter().map(|z| zone(*z)).collect::<Vec<_>>(),
        "update_tangent": update.tangent.rows(),
        "path": {
            "p": sigma.pressure(), "q": sigma.q(), "theta0": 0.1, "theta1": 1.3, "steps": 24,
            "sigma": path.iter().map(t).collect::<Vec<_>>(),
            "eps_elastic": points.iter().map(|p| t(&p.eps_elastic)).collect::<Vec<_>>(),
            "eps_plastic": points.iter().map(|p| t(&p.eps_plastic)).collect::<Vec<_>>(),
        },
    })
}

fn reference() -> Value {
    let compliance = Compliance::new([[1.3, -0.2, 0.05], [-0.2, 1.1, 0.02], [0.04, 0.03, 1.6]]);
    let rule = NonCoaxialRule::new(
        3.0,
        0.7,
        Components::new(0.2, 0.98, 0.0),
        Components::new(0.35, 0.9, 0.25),
    )
    .unwrap();
    let sigma = Sym2::new(-0.8, -1.25, 0.12);
    let at = Sym2::new(-0.9, -1.1, 0.05);
    // One stress increment per zone, and strain increments that land in
    // loading and in unloading.
    let cases: Vec<Value> = [
        (Sym2::new(0.01, -0.03, 0.004), Sym2::new(0.02, -0.05, 0.01)),
        (
            Sym2::new(-0.02, 0.01, -0.006),
            Sym2::new(-0.01, 0.005, -0.002),
        ),
        (Sym2::new(0.0, 0.0, 0.02), Sym2::new(0.001, -0.002, 0.03)),
    ]
    .into_iter()
    .map(|(ds, de)| material_case(rule, compliance, at, sigma, ds, de))
    .collect();

    // A state fit: probes of a known rule, with noise, over the study's
    // direction set, and the comparison models on them.
    let state = Sym2::new(-1.0e-2, -1.4e-2, 1.5e-3);
    let mut probes = SyntheticProbes::new(state, isotropic_compliance(0.9, 1.4));
    probes.noise = 0.05;
    probes.elastic_noise = 0.01;
    probes.stress_noise = 0.01;
    probes.seed = 7;
    probes.full_sphere = true;
    let truth = NonCoaxialRule::new(
        40.0,
        9.0,
        Components::new(-0.3, 0.95, 0.0),
        Components::new(0.3, 0.93, 0.2),
    )
    .unwrap();
    let set = probes.generate("synthetic", &truth).unwrap();
    let opts = FitOptions {
        bootstrap: 40,
        ..FitOptions::default()
    };
    let kbar = 0.75;
    let fit = calib::fit_state(&set, &opts).unwrap();
    let row = FitRow::new(&fit, kbar).unwrap();
    let baselines = baselines::compare(&set, kbar, &opts).unwrap();
    json!({
        "materials": cases,
        "fit": {
            "sigma": t(&set.sigma),
            "dsigma": set.samples.iter().map(|s| t(&s.dsigma)).collect::<Vec<_>>(),
            "deps": set.samples.iter().map(|s| t(&s.deps)).collect::<Vec<_>>(),
            "deps_e": set.samples.iter().map(|s| t(&s.deps_e)).collect::<Vec<_>>(),
            "converged": set.samples.iter().map(|s| s.converged).collect::<Vec<_>>(),
            "kbar": kbar,
            "options": opts,
            "row": row,
            "baselines": baselines,
        },
    })
}

#[test]
fn the_python_package_gives_the_rust_results() {
    if !common::python_can_import(
        "noncoax, pytest",
        "pip install ./python pytest",
        "python/tests",
    ) {
        return;
    }
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let tmp = tempfile::tempdir().unwrap();
    let path = tmp.path().join("reference.json");
    std::fs::write(&path, serde_json::to_string(&reference()).unwrap()).unwrap();
    let out = Command::new("python3")
        .args(["-m", "pytest", "-q", "-p", "no:cacheprovider"])
        .arg(root.join("python").join("tests"))
        .env("NONCOAX_RUST_REFERENCE", &path)
        .current_dir(tmp.path())
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "pytest failed:\n{stdout}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    // Nothing skipped: the reference was there for every test that reads it.
    assert!(
        !stdout.contains("skipped"),
        "pytest skipped tests:\n{stdout}"
    );
}

fn number_after(line: &str, key: &str) -> f64 {
    let rest = &line[line.find(key).unwrap_or_else(|| panic!("{key} in {line}")) + key.len()..];
    rest.split_whitespace().next().unwrap().parse().unwrap()
}

#[test]
fn the_session_of_the_python_page_reads_refits_and_drives_a_run() {
    if !common::python_can_import(
        "noncoax",
        "pip install ./python",
        "the session of docs/python.md",
    ) {
        return;
    }
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let run = root.join("data").join("results").join("paper");
    let tmp = tempfile::tempdir().unwrap();
    let script = tmp.path().join("session.py");
    std::fs::write(
        &script,
        common::python_page_block(|b| b.contains("import noncoax")),
    )
    .unwrap();
    let out = Command::new("python3")
        .arg(&script)
        .arg(&run)
        .arg("eta030")
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{stdout}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let fits: Vec<FitRow> =
        serde_json::from_str(&std::fs::read_to_string(run.join("fits.json")).unwrap()).unwrap();
    let fit = fits.iter().find(|f| f.state == "eta030").unwrap();
    let lines: Vec<&str> = stdout.lines().collect();
    // The fits table, and K1 from all probes, as fits.json has them.
    let row = lines.iter().find(|l| l.starts_with("eta030")).unwrap();
    let k1: f64 = row.split_whitespace().nth(2).unwrap().parse().unwrap();
    assert!((k1 - fit.k1_kbar).abs() < 5e-5, "{row}");
    let k1_line = lines.iter().find(|l| l.starts_with("K1·k̄ =")).unwrap();
    let all = number_after(k1_line, "K1·k̄ =");
    let ring = number_after(k1_line, "probes,");
    assert!((all - fit.k1_kbar).abs() < 5e-5, "{k1_line}");
    // The ring's coaxial K1 is another number, of the same order.
    assert!(
        (ring / all - 1.0).abs() > 1e-3 && (ring / all - 1.0).abs() < 0.5,
        "{k1_line}"
    );
    // Every model's in-sample error as baselines.json has it.
    let models: Vec<Value> =
        serde_json::from_str(&std::fs::read_to_string(run.join("baselines.json")).unwrap())
            .unwrap();
    for m in models.iter().filter(|m| m["state"] == "eta030") {
        let name = m["model"].as_str().unwrap();
        let line = lines
            .iter()
            .find(|l| l.split_whitespace().next() == Some(name))
            .unwrap_or_else(|| panic!("no line for {name}:\n{stdout}"));
        let rms: f64 = line.split_whitespace().nth(1).unwrap().parse().unwrap();
        assert!(
            (rms - m["rms_all"].as_f64().unwrap()).abs() < 5e-5,
            "{line}"
        );
    }
    // The rotation: plastic flow from the fitted rule, none (rounding) from
    // the coaxial one.
    let rot = lines.iter().find(|l| l.starts_with("after 90°")).unwrap();
    let fitted = number_after(rot, "|ε_p| =");
    let coaxial = number_after(rot, "(fitted rule),");
    assert!(fitted > 0.01 && coaxial < 1e-10, "{rot}");
}
