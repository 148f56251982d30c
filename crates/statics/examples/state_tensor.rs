//! The static elastic tensor of a stored state's checkpoint, with and
//! without the terms of the carried forces:
//! `cargo run --release -p statics --example state_tensor -- RUN/states/eta030.bin`.

use statics::{NetworkOptions, elastic_tensor_with};

fn main() {
    let path = std::env::args()
        .nth(1)
        .expect("usage: state_tensor CHECKPOINT");
    let a = dem_cell::Assembly::load(std::path::Path::new(&path)).expect("a checkpoint");
    for geometric in [true, false] {
        let opts = NetworkOptions {
            geometric,
            pinned: None,
        };
        match elastic_tensor_with(&a.state, &a.cell.h, a.kbar(), opts) {
            Ok(t) => println!(
                "carried-force terms {geometric}: K/k̄ {:.4}, G_dev/k̄ {:.4}, G_xy/k̄ {:.4}, symmetry defect {:.2e}, condition {:.1e}, {} unknowns, {} rattlers",
                t.moduli.bulk,
                t.moduli.shear_dev,
                t.moduli.shear_xy,
                t.symmetry_defect,
                t.condition,
                t.unknowns,
                t.rattlers
            ),
            Err(e) => println!("carried-force terms {geometric}: {e}"),
        }
    }
}
