//! # probe
//!
//! The stress probes of stored states (`docs/physics.md`): the probe runs
//! of a scene as independent resumable tasks, each a stress-controlled run
//! with its elastic twin or a static solve of the state's contact network
//! ([`probes`], one runner for the runs of any set of run folders), their
//! tables and the engine's self-checks, and the elastic tensors of the
//! stored states that give the probes their elastic strains ([`elastic`]).
//! In space the same runner probes six directions and [`space`] gathers
//! them. It reads the states that `loading` stored; it knows nothing of fitting
//! or reports.

pub mod elastic;
pub mod probes;
pub mod space;
