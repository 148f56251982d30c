//! The architecture's promise that `calib` knows nothing of DEM, read from
//! its manifest so it cannot drift. (That only `src/lstsq.rs` speaks to faer
//! is checked with the other crates' sources in `tests/architecture.rs`.)

#[test]
fn depends_on_no_dem_crate() {
    let manifest = include_str!("../Cargo.toml");
    for dem in ["dem-core", "dem-cell", "probe.workspace", "baselines"] {
        assert!(!manifest.contains(dem), "calib must not depend on {dem}");
    }
}
