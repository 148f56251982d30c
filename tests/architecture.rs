//! The dependency rules of docs/ARCHITECTURE.md, read from the Cargo.toml
//! files so that the document cannot drift from the code.

use std::collections::BTreeSet;
use std::path::Path;

fn deps(krate: &str) -> BTreeSet<String> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("crates")
        .join(krate)
        .join("Cargo.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    let doc: toml::Table = text.parse().unwrap();
    doc.get("dependencies")
        .and_then(|d| d.as_table())
        .map(|t| t.keys().cloned().collect())
        .unwrap_or_default()
}

const WORKSPACE: &[&str] = &[
    "dem-core",
    "dem-cell",
    "probe",
    "plasticity",
    "calib",
    "baselines",
    "elastic",
];

fn internal(krate: &str) -> BTreeSet<String> {
    deps(krate)
        .into_iter()
        .filter(|d| WORKSPACE.contains(&d.as_str()))
        .collect()
}

fn set(names: &[&str]) -> BTreeSet<String> {
    names.iter().map(|s| s.to_string()).collect()
}

#[test]
fn each_crate_depends_only_on_the_layers_below_it() {
    assert_eq!(internal("plasticity"), set(&[]));
    assert_eq!(internal("dem-core"), set(&[]));
    assert_eq!(internal("dem-cell"), set(&["dem-core", "plasticity"]));
    assert_eq!(
        internal("elastic"),
        set(&["dem-core", "dem-cell", "plasticity"])
    );
    assert_eq!(
        internal("probe"),
        set(&["dem-core", "dem-cell", "elastic", "plasticity"])
    );
    assert_eq!(internal("calib"), set(&["plasticity"]));
    assert_eq!(internal("baselines"), set(&["plasticity", "calib"]));
}

#[test]
fn only_calib_and_elastic_depend_on_faer() {
    for k in WORKSPACE {
        assert_eq!(
            deps(k).contains("faer"),
            *k == "calib" || *k == "elastic",
            "{k}"
        );
    }
}

/// Within `elastic`, only the solve touches faer: every source file is read,
/// so a new module cannot escape the check.
#[test]
fn only_the_static_solve_uses_faer() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("crates/elastic/src");
    let mut seen = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        let text = std::fs::read_to_string(&path).unwrap();
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        seen += 1;
        assert_eq!(
            text.contains("faer::"),
            name == "solve.rs",
            "{name}: faer belongs in solve.rs alone"
        );
    }
    assert!(seen >= 3);
}

#[test]
fn plasticity_pulls_in_almost_nothing() {
    let d = deps("plasticity");
    assert!(
        d.is_subset(&set(&["nalgebra", "serde", "thiserror"])),
        "{d:?}"
    );
    assert!(!d.contains("rayon"));
}

#[test]
fn anyhow_stays_in_the_binary() {
    for k in WORKSPACE {
        assert!(!deps(k).contains("anyhow"), "{k} uses anyhow");
    }
}

#[test]
fn bincode_is_pinned_to_2() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("Cargo.toml");
    let doc: toml::Table = std::fs::read_to_string(root).unwrap().parse().unwrap();
    let b = &doc["workspace"]["dependencies"]["bincode"];
    let v = b.get("version").and_then(|v| v.as_str()).unwrap();
    assert!(
        v.starts_with("2."),
        "bincode {v}: 3.0.0 is an empty release"
    );
}
