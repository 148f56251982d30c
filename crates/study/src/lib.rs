//! # study
//!
//! The study of a scene on run folders: the stages on one run folder
//! ([`stages`]), the run sets every stage takes and their one order
//! ([`set`]: a single run or an ensemble with its members; [`set::study`]
//! runs prepare → probe → fit → rotate → report, the order of
//! `run_folder::Stage::STUDY`), seed ensembles ([`ensemble`]: the members,
//! combined by `results::ensemble`), sweeps of the accuracy knobs
//! ([`sweep`]: a plan of run sets) and Slurm job arrays over the probes of
//! a set ([`slurm`]). It orchestrates; the scene, the programmes, the
//! probes, the fits, the derived numbers and the report are the other
//! crates'.

pub mod ensemble;
pub mod set;
pub mod slurm;
pub mod stages;
pub mod sweep;

pub use set::{Done, RunSet, StudyOptions, StudyOutcome, study};
