//! # scene
//!
//! A study's scene: every parameter of it, read from TOML and validated
//! (the schema, [`Scene`]), the table of its keys with their meaning, unit
//! and accepted values ([`keys`]), the probe directions it asks for
//! ([`directions`]) and the memory it needs, estimated before anything is
//! allocated ([`memory`]). It runs nothing: the loading, the probes and the
//! fit read their settings from it.

pub mod directions;
pub mod keys;
pub mod memory;
mod schema;

pub use schema::*;
