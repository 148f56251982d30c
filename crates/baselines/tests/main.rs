//! The baseline models' integration tests, one module per subject.
//! (One test binary: `cargo test -p baselines --test baselines MODULE::`.)

mod cross_validation;
mod footprint;
mod models;
