//! Solve stored static probes of a state again and time each solve, for a
//! paired measurement of the solve's options on the same probes:
//!
//! ```sh
//! cargo run --release -p statics --example replay_static -- \
//!     RUN/states/eta030.bin RUN/probes/eta030/d0001-total.json … \
//!     [--mu 0.577] [--substeps 4] [--updates 256]
//! ```
//!
//! Each probe file gives the stress increment (`target`); the line printed
//! per probe has the outcome, the solves of the active set, the
//! factorisations among them, the wall time, and the strain's distance
//! from the stored one (relative). `--mu` and `--substeps` must be the
//! run's (`friction.shearing`, `probes.static_substeps`) for the stored
//! strain to be met.

use std::time::Instant;

fn main() {
    let mut files = Vec::new();
    let mut opts = statics::IncrementOptions::default();
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        let mut value = |name: &str| -> f64 {
            args.next()
                .and_then(|v| v.parse().ok())
                .unwrap_or_else(|| panic!("{name} takes a number"))
        };
        match a.as_str() {
            "--mu" => opts.mu = value("--mu"),
            "--substeps" => opts.substeps = value("--substeps") as usize,
            "--updates" => opts.updates = value("--updates") as usize,
            _ => files.push(a),
        }
    }
    let (checkpoint, probes) = files.split_first().expect(
        "usage: replay_static CHECKPOINT PROBE.json… [--mu M] [--substeps N] [--updates R]",
    );
    let a = dem_cell::Assembly::load(std::path::Path::new(checkpoint)).expect("a checkpoint");
    let (mut total, mut passes, mut factorisations) = (0.0, 0, 0);
    for file in probes {
        let text = std::fs::read_to_string(file).expect("a probe file");
        let v: serde_json::Value = serde_json::from_str(&text).expect("a probe result in JSON");
        let triple = |key: &str| -> [f64; 3] {
            let x: Vec<f64> = v[key]
                .as_array()
                .unwrap_or_else(|| panic!("{file}: no `{key}`"))
                .iter()
                .map(|x| x.as_f64().expect("a number"))
                .collect();
            [x[0], x[1], x[2]]
        };
        let (target, stored) = (triple("target"), triple("deps"));
        let start = Instant::now();
        let r = statics::stress_increment(&a.state, &a.cell.h, target, &opts).expect("a network");
        let s = start.elapsed().as_secs_f64();
        total += s;
        passes += r.passes;
        factorisations += r.factorisations;
        let norm = |x: &[f64; 3]| x.iter().map(|v| v * v).sum::<f64>().sqrt();
        let gap = [0, 1, 2].map(|k| r.deps[k] - stored[k]);
        println!(
            "{file}: {:?}, {} solves, {} factorisations, {s:.3} s, strain off the stored by {:.1e}",
            r.outcome,
            r.passes,
            r.factorisations,
            norm(&gap) / norm(&stored)
        );
    }
    println!("total: {passes} solves, {factorisations} factorisations, {total:.3} s");
}
