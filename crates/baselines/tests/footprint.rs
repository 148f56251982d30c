//! The architecture's promise that only `calib` depends on faer, read from
//! this crate's manifest so that it cannot drift.

#[test]
fn baselines_do_not_depend_on_faer_or_dem_crates() {
    let manifest = include_str!("../Cargo.toml");
    let deps = manifest
        .split("[dependencies]")
        .nth(1)
        .expect("a [dependencies] table")
        .split("\n[")
        .next()
        .unwrap();
    for line in deps.lines().map(str::trim) {
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let name = line.split(['=', '.']).next().unwrap().trim();
        assert!(
            ["plasticity", "calib", "serde", "thiserror"].contains(&name),
            "unexpected dependency `{name}` (least squares belong in calib)"
        );
    }
    assert!(!manifest.contains("faer"));
}
