//! The integration tests of the binary and of the crates together: every
//! run folder, command, document and figure, one module per subject.
//! (One test binary: `cargo test -p noncoax --test noncoax MODULE::`.)

mod architecture;
mod browser;
mod coaxial_state;
mod common;
mod compare;
mod docs;
mod ensemble;
mod export;
mod external_probes;
mod extremes;
mod import;
mod main_result;
mod probe_ramp;
mod probe_table;
mod python;
mod python_package;
mod report;
mod rotation;
mod scene;
mod slurm;
mod spheres;
mod static_elastic;
mod static_probes;
mod study;
mod tradeoff;
mod tutorial;
