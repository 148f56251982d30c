//! The scene crate's integration tests, one module per subject.
//! (One test binary: `cargo test -p scene --test scene MODULE::`.)

mod quasi_static;
