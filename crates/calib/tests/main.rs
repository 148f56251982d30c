//! The calibration's integration tests, one module per subject.
//! (One test binary: `cargo test -p calib --test calib MODULE::`.)

mod degenerate;
mod fits;
mod footprint;
mod hinge;
mod recovery;
mod rows;
mod space;
