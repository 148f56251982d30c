//! # results
//!
//! The numbers derived from run folders, without rerunning anything: a
//! run's files read back as one value ([`data::RunData`]: its scene,
//! states, probe tables, fits and baselines, with the rules rebuilt from
//! them), the comparison with the source's published values
//! ([`mod@reference`]), two runs on the same states side by side ([`compare`]),
//! the models along the rotation of the principal axes and their errors
//! ([`rotation`]), the statistics over seeds of an ensemble ([`stats`],
//! [`ensemble`]), the tables of a sweep as numbers ([`sweep`]) and the
//! plastic strain left on unloading ([`unloading`]). The report draws them;
//! it computes nothing of its own.

pub mod compare;
pub mod data;
pub mod ensemble;
pub mod reference;
pub mod rotation;
pub mod stats;
pub mod sweep;
pub mod unloading;

pub use data::{RunData, probe_set, space_samples};
