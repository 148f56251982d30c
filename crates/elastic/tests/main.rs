//! The static solves' integration tests, one module per subject.
//! (One test binary: `cargo test -p elastic --test elastic MODULE::`.)

mod builders;
mod increment;
mod networks;
