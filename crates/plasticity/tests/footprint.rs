//! The crate's footprint, read from its own `Cargo.toml` so that the
//! promise in the crate docs cannot drift: `plasticity` depends on no other
//! crate of the workspace, and not on rayon or faer.

const ALLOWED: &[&str] = &["nalgebra", "serde", "thiserror"];

/// The dependency names of the `[dependencies]` table (not dev-dependencies).
fn dependencies(manifest: &str) -> Vec<String> {
    let mut names = Vec::new();
    let mut inside = false;
    for line in manifest.lines().map(str::trim) {
        if let Some(table) = line.strip_prefix('[') {
            let table = table.trim_end_matches(']').trim();
            inside = table == "dependencies";
            if let Some(name) = table.strip_prefix("dependencies.") {
                names.push(name.to_string());
            }
            continue;
        }
        if inside && !line.is_empty() && !line.starts_with('#') {
            // `name = …` or `name.workspace = true`
            if let Some((key, _)) = line.split_once('=') {
                let name = key.split('.').next().unwrap_or(key);
                names.push(name.trim().to_string());
            }
        }
    }
    names
}

#[test]
fn depends_only_on_small_external_crates() {
    let manifest = include_str!("../Cargo.toml");
    let deps = dependencies(manifest);
    assert!(!deps.is_empty(), "no [dependencies] found");
    for dep in &deps {
        assert!(
            ALLOWED.contains(&dep.as_str()),
            "plasticity must stay usable alone; unexpected dependency `{dep}`"
        );
    }
    assert!(
        !manifest.contains("[target."),
        "no target-specific dependencies"
    );
}
