//! The probe crate's integration tests, one module per subject.
//! (One test binary: `cargo test -p probe --test probe MODULE::`.)

mod probes;
