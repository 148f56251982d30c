//! # study
//!
//! The study of a scene on run folders, between the stages (probe, calib,
//! baselines) and the report: the loaded run ([`loaded`]: a scene with its
//! fit options checked once), the stages on one run folder ([`stages`]),
//! the run sets every stage takes and their one order ([`set`]: a single
//! run or an ensemble with its members; [`set::study`] runs prepare →
//! probe → fit → rotate → report), seed ensembles ([`ensemble`]: the
//! members and their combined statistics, from [`stats`]), sweeps of the
//! accuracy knobs ([`sweep`]: a plan of run sets), Slurm job arrays over
//! the probes of a set ([`slurm`]) and another code's probe table as a run
//! folder that the fit and the report read as ours ([`external`]).
//!
//! The report stage is drawn by the `report` crate, which sits above this
//! one: [`set::study`] takes it as a [`set::Reporter`], so that the order
//! of the stages is written here once and no dependency runs back up.

pub mod ensemble;
pub mod set;
pub mod slurm;
pub mod stages;
pub mod sweep;

pub use set::{Done, RunSet, StudyOptions, StudyOutcome, study};
