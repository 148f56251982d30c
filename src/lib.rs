//! # noncoax
//!
//! The study's stages glued on a run folder, as used by the `noncoax`
//! command line and by the cross-crate tests: [`pipeline`] runs
//! prepare → probe → fit on `RUN/`, [`report`] builds the figures, tables
//! and VTK files of a run, [`export`] writes a stored state for other codes,
//! [`ensemble`] runs a scene on several packings and combines them.

pub mod ensemble;
pub mod export;
pub mod pipeline;
pub mod report;
pub mod slurm;
pub mod tradeoff;
