//! The static solves' integration tests, one module per subject.
//! (One test binary: `cargo test -p statics --test statics MODULE::`.)

mod builders;
mod increment;
mod networks;
