//! The committed header `include/noncoax_plasticity.h` is the one cbindgen
//! generates from `src/lib.rs` (`NONCOAX_BLESS=1` rewrites it).

use std::path::Path;

/// The header as cbindgen makes it from the crate's source.
pub fn generate() -> String {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"));
    let config = cbindgen::Config {
        language: cbindgen::Language::C,
        include_guard: Some("NONCOAX_PLASTICITY_H".into()),
        cpp_compat: true,
        documentation: true,
        autogen_warning: Some(
            "/* Generated from crates/plasticity-c/src/lib.rs by cbindgen: do not edit (NONCOAX_BLESS=1 cargo test -p plasticity-c rewrites it). */"
                .into(),
        ),
        enumeration: cbindgen::EnumConfig {
            rename_variants: cbindgen::RenameRule::ScreamingSnakeCase,
            ..Default::default()
        },
        ..Default::default()
    };
    let mut out = Vec::new();
    cbindgen::Builder::new()
        .with_crate(dir)
        .with_config(config)
        .generate()
        .expect("cbindgen reads the crate")
        .write(&mut out);
    String::from_utf8(out).unwrap()
}

#[test]
fn the_committed_header_is_the_generated_one() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("include/noncoax_plasticity.h");
    let fresh = generate();
    if std::env::var_os("NONCOAX_BLESS").is_some() {
        std::fs::write(&path, &fresh).unwrap();
    }
    let committed = std::fs::read_to_string(&path).unwrap_or_default();
    assert!(
        committed == fresh,
        "{} is not the header cbindgen generates from src/lib.rs: rerun with NONCOAX_BLESS=1",
        path.display()
    );
    for f in [
        "ncx_model_new",
        "ncx_model_free",
        "ncx_stress_increment",
        "ncx_strain",
        "ncx_last_error",
        "NCX_OK",
    ] {
        assert!(fresh.contains(f), "the header declares {f}");
    }
}
