//! The C boundary's integration tests, one module per subject.
//! (One test binary: `cargo test -p plasticity-c --test plasticity_c MODULE::`.)

mod c_program;
mod header;
