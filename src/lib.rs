//! # noncoax
//!
//! The study's stages glued on a run folder, as used by the `noncoax`
//! command line and by the cross-crate tests: [`pipeline`] runs
//! prepare → probe → fit on `RUN/`.

pub mod pipeline;
