//! The architecture's promise that only `calib` depends on faer, and inside
//! `calib` only the `lstsq` module, read from the sources so it cannot drift.

const SOURCES: &[(&str, &str)] = &[
    ("error.rs", include_str!("../src/error.rs")),
    ("fits.rs", include_str!("../src/fits.rs")),
    ("hinge.rs", include_str!("../src/hinge.rs")),
    ("lib.rs", include_str!("../src/lib.rs")),
    ("probe.rs", include_str!("../src/probe.rs")),
    ("row.rs", include_str!("../src/row.rs")),
    ("state.rs", include_str!("../src/state.rs")),
    ("synthetic.rs", include_str!("../src/synthetic.rs")),
];

#[test]
fn faer_is_spoken_to_in_one_module() {
    assert!(include_str!("../src/lstsq.rs").contains("use faer::"));
    for (name, text) in SOURCES {
        assert!(
            !text.contains("faer::") && !text.contains("use faer"),
            "{name} uses faer directly; keep it in lstsq.rs"
        );
    }
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/src");
    let mut files: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    files.sort();
    let mut known: Vec<String> = SOURCES.iter().map(|(n, _)| n.to_string()).collect();
    known.push("lstsq.rs".into());
    known.sort();
    assert_eq!(
        files, known,
        "a new source file must be added to this check"
    );
}

#[test]
fn depends_on_no_dem_crate() {
    let manifest = include_str!("../Cargo.toml");
    for dem in ["dem-core", "dem-cell", "probe.workspace", "baselines"] {
        assert!(!manifest.contains(dem), "calib must not depend on {dem}");
    }
}
