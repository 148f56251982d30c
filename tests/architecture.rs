//! The dependency rules of docs/ARCHITECTURE.md, read from the Cargo.toml
//! files so that the document cannot drift from the code.

use std::collections::BTreeSet;
use std::path::Path;

/// The manifest of a workspace crate: `crates/<name>/`, and the Python
/// package's native half in `python/`.
fn manifest(krate: &str) -> std::path::PathBuf {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    match krate {
        "noncoax-python" => root.join("python").join("Cargo.toml"),
        _ => root.join("crates").join(krate).join("Cargo.toml"),
    }
}

fn deps(krate: &str) -> BTreeSet<String> {
    let path = manifest(krate);
    let text = std::fs::read_to_string(&path).unwrap();
    let doc: toml::Table = text.parse().unwrap();
    doc.get("dependencies")
        .and_then(|d| d.as_table())
        .map(|t| t.keys().cloned().collect())
        .unwrap_or_default()
}

/// Every crate of the workspace with its layer: a crate depends only on
/// crates of lower layers (docs/ARCHITECTURE.md, "The layers").
const LAYERS: &[(&str, u32)] = &[
    ("plasticity", 0),
    ("dem-core", 0),
    ("run-folder", 0),
    ("dem-cell", 1),
    ("calib", 1),
    ("statics", 2),
    ("scene", 2),
    ("baselines", 2),
    ("loading", 3),
    ("probe", 4),
    ("results", 5),
    ("interchange", 6),
    ("report", 7),
    ("study", 8),
    ("noncoax-python", 9),
    ("plasticity-c", 9),
];

/// The crates of [`LAYERS`], in its order.
const WORKSPACE: &[&str] = &{
    let mut out = [""; LAYERS.len()];
    let mut k = 0;
    while k < LAYERS.len() {
        out[k] = LAYERS[k].0;
        k += 1;
    }
    out
};

fn layer(krate: &str) -> u32 {
    LAYERS.iter().find(|(k, _)| *k == krate).unwrap().1
}

/// Every member of the workspace is one of [`WORKSPACE`] (or the root), so
/// that no crate escapes the rules below.
#[test]
fn every_member_is_under_the_rules() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let doc: toml::Table = std::fs::read_to_string(root.join("Cargo.toml"))
        .unwrap()
        .parse()
        .unwrap();
    let members = doc["workspace"]["members"].as_array().unwrap();
    assert_eq!(members.len(), WORKSPACE.len());
    for m in members {
        let dir = root.join(m.as_str().unwrap());
        let manifest: toml::Table = std::fs::read_to_string(dir.join("Cargo.toml"))
            .unwrap()
            .parse()
            .unwrap();
        let name = manifest["package"]["name"].as_str().unwrap();
        assert!(WORKSPACE.contains(&name), "{name} is not under the rules");
    }
}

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
    for k in WORKSPACE {
        for d in internal(k) {
            assert!(
                layer(&d) < layer(k),
                "{k} (layer {}) depends on {d} (layer {})",
                layer(k),
                layer(&d)
            );
        }
    }
    // Rendering only: the report reads results, not the orchestrator nor
    // the engine.
    for d in ["study", "dem-core", "dem-cell", "statics"] {
        assert!(!internal("report").contains(d), "report depends on {d}");
    }
    // The constitutive side and the fit know nothing of the DEM.
    for k in ["plasticity", "calib", "baselines"] {
        for d in ["dem-core", "dem-cell", "statics", "loading", "probe"] {
            assert!(!internal(k).contains(d), "{k} depends on {d}");
        }
    }
    // The Python package's native half: the constitutive side, the fit and
    // the comparison models, nothing of the DEM.
    assert_eq!(
        internal("noncoax-python"),
        set(&["plasticity", "calib", "baselines"])
    );
    // The C library: the constitutive side alone.
    assert_eq!(internal("plasticity-c"), set(&["plasticity"]));
    for k in WORKSPACE {
        for top in ["study", "plasticity-c", "noncoax-python"] {
            if *k != "study" || top != "study" {
                assert!(!internal(k).contains(top), "{k} depends on {top}");
            }
        }
    }
}

/// The exact dependency list of docs/ARCHITECTURE.md (the block of
/// `name ──▶ a, b, …` lines) is the one of the Cargo.toml files.
#[test]
fn the_documented_dependency_list_is_the_manifests() {
    let doc = architecture();
    let mut documented = std::collections::BTreeMap::new();
    for line in doc.lines() {
        if let Some((name, deps)) = line.split_once("──▶") {
            let name = name.trim();
            if name.contains(' ') || name.is_empty() {
                continue;
            }
            documented.insert(
                name.to_owned(),
                deps.split(',')
                    .map(|d| d.trim().to_owned())
                    .collect::<BTreeSet<String>>(),
            );
        }
    }
    for k in WORKSPACE {
        if internal(k).is_empty() {
            assert!(
                !documented.contains_key(*k),
                "{k} is documented with dependencies"
            );
            continue;
        }
        assert_eq!(
            documented.get(*k),
            Some(&internal(k)),
            "{k} in docs/ARCHITECTURE.md"
        );
    }
    let root: BTreeSet<String> = root_deps()
        .into_iter()
        .filter(|d| WORKSPACE.contains(&d.as_str()))
        .collect();
    assert_eq!(
        documented.get("noncoax"),
        Some(&root),
        "noncoax in docs/ARCHITECTURE.md"
    );
    assert!(
        doc.contains("dem-core, plasticity, run-folder: no crate of the workspace"),
        "the crates without workspace dependencies"
    );
}

fn architecture() -> String {
    std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/ARCHITECTURE.md"))
        .unwrap()
}

/// The page gives the stages in the order the study runs them, names where
/// that order is written, and no other module of the study matches on the
/// stages.
#[test]
fn the_stage_order_is_written_once() {
    let doc = architecture();
    let order: Vec<&str> = run_folder::Stage::STUDY
        .iter()
        .map(|s| s.command())
        .collect();
    let arrow = order.join(" → ");
    assert!(doc.contains(&arrow), "docs/ARCHITECTURE.md lacks `{arrow}`");
    assert!(doc.contains("`run_folder::Stage::STUDY`"));
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("crates/study/src");
    for rel in rust_sources(&dir) {
        if rel == Path::new("set.rs") {
            continue;
        }
        let text = std::fs::read_to_string(dir.join(&rel)).unwrap();
        let dispatch = text
            .lines()
            .find(|l| l.contains("Stage::") && l.contains("=>"));
        assert!(
            dispatch.is_none(),
            "crates/study/src/{}: the stages are dispatched in set.rs alone: {dispatch:?}",
            rel.display()
        );
    }
}

/// Every run-folder path the page names (`RUN/…`) is one of the run folder's
/// table, `run_folder::FILES`, or inside one of its folders.
#[test]
fn the_documented_run_paths_are_the_table() {
    let doc = architecture();
    let mut found = 0;
    for (i, _) in doc.match_indices("RUN/") {
        let rest = &doc[i + 4..];
        let end = rest
            .find(|c: char| c.is_whitespace() || matches!(c, '`' | ')' | ',' | ';'))
            .unwrap_or(rest.len());
        let path = &rest[..end];
        found += 1;
        assert!(
            run_folder::FILES
                .iter()
                .any(|f| f.path == path || (f.path.ends_with('/') && path.starts_with(f.path))),
            "docs/ARCHITECTURE.md names RUN/{path}, which is not in run_folder::FILES"
        );
    }
    assert!(found > 5, "{found} run paths");
}

/// The binary's own dependencies: the command line over the crates.
fn root_deps() -> BTreeSet<String> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("Cargo.toml");
    let doc: toml::Table = std::fs::read_to_string(path).unwrap().parse().unwrap();
    doc["dependencies"]
        .as_table()
        .unwrap()
        .keys()
        .cloned()
        .collect()
}

#[test]
fn figures_are_drawn_in_the_report_alone() {
    for k in WORKSPACE {
        assert_eq!(deps(k).contains("plotters"), *k == "report", "{k}");
    }
    let root = root_deps();
    assert!(
        root.contains("report") && !root.contains("plotters"),
        "{root:?}"
    );
}

#[test]
fn only_calib_and_statics_depend_on_faer() {
    for k in WORKSPACE {
        assert_eq!(
            deps(k).contains("faer"),
            *k == "calib" || *k == "statics",
            "{k}"
        );
    }
    assert!(!root_deps().contains("faer"));
}

/// Every `.rs` file under `dir`, found recursively, as paths relative to it.
fn rust_sources(dir: &Path) -> Vec<std::path::PathBuf> {
    let mut out = Vec::new();
    let mut todo = vec![dir.to_path_buf()];
    while let Some(d) = todo.pop() {
        for entry in std::fs::read_dir(&d).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                todo.push(path);
            } else if path.extension().is_some_and(|e| e == "rs") {
                out.push(path.strip_prefix(dir).unwrap().to_path_buf());
            }
        }
    }
    out.sort();
    out
}

/// Within `calib` only the least squares and within `statics` only the
/// solve touch faer, and no other crate does: every source file of every
/// crate is found by walking its `src/`, so a new module cannot escape the
/// check.
#[test]
fn faer_is_spoken_to_in_one_file_per_crate() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let owners = [("calib", "lstsq.rs"), ("statics", "solve.rs")];
    let mut crates: Vec<(String, std::path::PathBuf)> = WORKSPACE
        .iter()
        .map(|k| (k.to_string(), manifest(k).parent().unwrap().join("src")))
        .collect();
    crates.push(("noncoax".into(), root.join("src")));
    for (k, dir) in crates {
        let files = rust_sources(&dir);
        assert!(!files.is_empty(), "{k}: no sources in {}", dir.display());
        let owner = owners.iter().find(|(o, _)| *o == k).map(|(_, f)| *f);
        for rel in files {
            let text = std::fs::read_to_string(dir.join(&rel)).unwrap();
            let uses = text.contains("faer::") || text.contains("use faer");
            let name = rel.to_string_lossy().replace('\\', "/");
            assert_eq!(
                uses,
                owner == Some(name.as_str()),
                "{k}/src/{name}: faer belongs in {} alone",
                owner.map_or("no file of this crate".to_string(), |f| format!(
                    "{k}/src/{f}"
                ))
            );
        }
    }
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

/// anyhow is for the crates that read files a user writes and the
/// application above them; the engine, the cell, the solves, the fit, the
/// loading and the probes have typed errors.
#[test]
fn anyhow_stays_above_the_stages() {
    let allowed = ["scene", "results", "interchange", "report", "study"];
    for k in WORKSPACE {
        assert_eq!(
            deps(k).contains("anyhow"),
            allowed.contains(k),
            "{k} and anyhow"
        );
    }
}

/// A thin binary: no function of `src/main.rs` is longer than 60 lines
/// (each command calls the libraries and prints).
#[test]
fn the_binary_has_no_long_function() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("src/main.rs");
    let text = std::fs::read_to_string(path).unwrap();
    let mut start: Option<(usize, &str)> = None;
    let mut functions = 0;
    for (i, line) in text.lines().enumerate() {
        if let Some(rest) = line.strip_prefix("fn ") {
            start = Some((i, rest.split('(').next().unwrap_or(rest)));
        } else if line == "}" {
            if let Some((s, name)) = start.take() {
                functions += 1;
                let lines = i - s + 1;
                assert!(lines <= 60, "src/main.rs: fn {name} has {lines} lines");
            }
        }
    }
    assert!(functions > 10, "{functions} functions found");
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
