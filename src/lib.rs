//! # noncoax
//!
//! The study's stages glued on a run folder, as used by the `noncoax`
//! command line and by the cross-crate tests: [`pipeline`] runs
//! prepare → probe → fit → rotate → report on `RUN/` (the report and the
//! export of a state are the `report` crate's), [`ensemble`] runs a scene on
//! several packings and combines them, [`slurm`] plans the probes as a job
//! array, [`tradeoff`] sweeps the accuracy knobs.

pub mod ensemble;
pub mod pipeline;
pub mod slurm;
pub mod tradeoff;
