//! Shared fixtures of the cell tests: the servo settings and a compacted packing.
#![allow(dead_code)]

use dem_cell::{Assembly, Cell, Control, Servo, ServoConfig, Stage, Target};
use dem_core::pack::random_loose;
use dem_core::{ContactLaw, Discs, Execution, Friction, Params, State, Stepper};

/// The confining pressure: `p0/k̄ = 5e-3` with `E = 1`, `r̄ = 0.75`.
pub const P0: f64 = 5e-3 * 0.75;

/// Servo settings of the tests with the rate cap `max_rate`.
pub fn config(max_rate: f64) -> ServoConfig {
    ServoConfig {
        gain: 0.3,
        max_rate,
        stiffness_interval: 20,
        stiffness_floor: 1e-4,
        stress_tol: 1e-3,
        stall_steps: 50_000,
    }
}

/// Isotropic stress control at pressure `p`.
pub fn isotropic(p: f64) -> [Control; 3] {
    [
        Control::Stress(Target::Fixed(-p)),
        Control::Stress(Target::Fixed(-p)),
        Control::Stress(Target::Fixed(0.0)),
    ]
}

/// A frictionless isotropic compaction of `n` discs to `P0`.
pub fn compacted(n: usize, seed: u64) -> Assembly {
    let p = random_loose(n, 0.5, 1.0, 0.4, seed).unwrap();
    let discs = Discs::at_rest(&p.centres, &p.radii, 1.0);
    let law = ContactLaw {
        young: 1.0,
        stiffness_ratio: 1.0,
        friction: Friction::Frictionless,
    };
    let dt = 0.15 * dem_core::critical_time_step(&law, discs.min_mass(), discs.max_radius());
    let state = State::new(
        discs,
        Params {
            law,
            dt,
            damping: 0.2,
            skin: 0.1,
        },
    );
    let mut a = Assembly::new(
        state,
        Cell::rectangle(p.side, p.side),
        Servo::new(isotropic(P0), config(2e-3)),
    );
    let stage = Stage {
        friction: Friction::Frictionless,
        controls: isotropic(P0),
        max_steps: 200_000,
        check_interval: 100,
        unbalanced_tol: 1e-3,
        min_steps: 0,
    };
    let out = a
        .run_stage(&mut Stepper::new(Execution::Serial), &stage, |_, _| true)
        .unwrap();
    assert!(out.converged, "compaction did not converge: {out:?}");
    a
}
