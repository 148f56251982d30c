//! The periodic cell's integration tests: the cell, its measures, the
//! mobilisation and the servo, one module per subject.
//! (One test binary: `cargo test -p dem-cell --test dem_cell MODULE::`.)

mod cell;
mod common;
mod measure;
mod mobilisation;
mod servo;
mod spheres;
