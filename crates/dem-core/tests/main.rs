//! The engine's integration tests: the contact law, the force stage, the
//! neighbour lists and many-disc properties, one module per subject.
//! (One test binary: `cargo test -p dem-core --test dem_core MODULE::`.)

mod common;
mod contact_law;
mod forces;
mod neighbours;
mod packing;
mod sphere_law;
mod spheres;
