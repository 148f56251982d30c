//! Shared fixtures of the engine tests: seeded packings and a kinematic driver.
#![allow(dead_code)]

use dem_core::pack::random_loose;
use dem_core::{
    ContactLaw, Discs, Execution, Friction, Lattice, Mat2, Params, Request, State, Stepper, Vec2,
};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// The contact law of the study with the given friction (E = 1).
pub fn law(friction: Friction) -> ContactLaw {
    ContactLaw {
        young: 1.0,
        stiffness_ratio: 1.0,
        friction,
    }
}

/// A dense periodic packing of `n` discs (radii in [0.5, 1]): random loose
/// placement, then an affine compression of the lattice with damping until
/// the solid fraction reaches `fraction`; the lattice is then held fixed.
pub fn compressed(n: usize, seed: u64, fraction: f64, friction: Friction) -> (State, Lattice) {
    let p = random_loose(n, 0.5, 1.0, 0.4, seed).unwrap();
    let discs = Discs::at_rest(&p.centres, &p.radii, 1.0);
    let params = Params {
        law: law(friction),
        dt: 0.1 * (discs.min_mass() / 1.0).sqrt(),
        damping: 0.4,
        skin: 0.2,
    };
    let mut state = State::new(discs, params);
    let solid = state.discs.solid_area();
    let side_end = (solid / fraction).sqrt();
    let steps = 4000;
    let rate = (side_end / p.side).ln() / (steps as f64 * params.dt);
    let mut space = Lattice {
        h: Mat2::diag(p.side, p.side),
        l: Mat2::diag(rate, rate),
    };
    let mut stepper = Stepper::new(Execution::Serial);
    for _ in 0..steps {
        stepper.step(&mut state, &mut space, Request::NONE).unwrap();
    }
    space.l = Mat2::ZERO;
    for _ in 0..1000 {
        stepper.step(&mut state, &mut space, Request::NONE).unwrap();
    }
    (state, space)
}

/// The state encoded to bytes: bitwise comparison of two runs.
pub fn bytes(state: &State) -> Vec<u8> {
    bincode::encode_to_vec(state, bincode::config::standard()).unwrap()
}

/// Two discs of radius 1 and 1 with the given centres, everything else at rest.
pub fn pair(xa: Vec2, xb: Vec2, friction: Friction, dt: f64, damping: f64) -> State {
    let discs = Discs::at_rest(&[xa, xb], &[1.0, 1.0], 1.0);
    State::new(
        discs,
        Params {
            law: law(friction),
            dt,
            damping,
            skin: 0.2,
        },
    )
}

/// Two discs of radii `ra` and `rb` (density 1) with the given centres, at
/// rest, under the law `E = 1`, `k_t/k_n = stiffness_ratio`.
pub fn unequal_pair(
    (xa, ra): (Vec2, f64),
    (xb, rb): (Vec2, f64),
    friction: Friction,
    stiffness_ratio: f64,
    dt: f64,
    damping: f64,
) -> State {
    let discs = Discs::at_rest(&[xa, xb], &[ra, rb], 1.0);
    State::new(
        discs,
        Params {
            law: ContactLaw {
                stiffness_ratio,
                ..law(friction)
            },
            dt,
            damping,
            skin: 0.2,
        },
    )
}

/// Make every disc kinematic: so heavy that contact forces do not move it;
/// its motion is then whatever a test prescribes.
pub fn make_kinematic(state: &mut State) {
    for i in 0..state.discs.len() {
        state.discs.mass[i] = 1e30;
        state.discs.inertia[i] = 1e30;
    }
}

/// Shake a packing: random velocities and spins of up to `v`, so that
/// contacts open and close and tangential springs load.
pub fn shake(state: &mut State, v: f64, seed: u64) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    for i in 0..state.discs.len() {
        state.discs.vel[i] = Vec2::new(rng.random_range(-v..v), rng.random_range(-v..v));
        state.discs.spin[i] = rng.random_range(-v..v);
    }
}
