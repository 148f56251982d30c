//! The flow rule's integration tests, one module per subject.
//! (One test binary: `cargo test -p plasticity --test plasticity MODULE::`.)

mod decomposition;
mod decomposition3;
mod edges;
mod flow_rule;
mod footprint;
mod material;
mod path;
mod serde;
mod strategies;
