//! # scene
//!
//! A study's scene: every parameter of it, read from TOML and validated
//! (the schema, [`Scene`]), the table of its keys with their meaning, unit
//! and accepted values ([`keys`]), the probe directions it asks for
//! ([`directions`]) and the memory it needs, estimated before anything is
//! allocated ([`memory`]), and the scene with its `[fit]` options checked
//! ([`Loaded`]). It runs nothing: the loading, the probes and the
//! fit read their settings from it.

pub mod directions;
pub mod keys;
pub mod loaded;
pub mod memory;
mod schema;
pub mod sweep;

pub use loaded::{Loaded, load_scene, load_scene_text, run_scene};
pub use schema::*;
