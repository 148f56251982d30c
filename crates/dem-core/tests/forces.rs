//! The block-parallel force stage against a plain loop over the pairs, on a
//! packing of several blocks of discs (the stage splits discs into blocks
//! of 2,048 and defers the forces of pairs that reach into a later block).

mod common;

use common::compressed;
use dem_core::{Execution, Friction, Mat2, Request, State, Stepper, Vec2};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Discs per block of the force stage.
const BLOCK: u32 = 2048;

/// The resultant force and moment on every disc from the pair forces the
/// engine stored, by a plain loop over the pairs: the force `f_n·n + f_t·t`
/// of `a` on `b` with the normal of the positions `pos` the forces were
/// computed from, applied at the middle of the overlap.
fn resultants(state: &State, pos: &[Vec2], h: &Mat2) -> (Vec<Vec2>, Vec<f64>) {
    let n = state.discs.len();
    let (mut force, mut torque) = (vec![Vec2::ZERO; n], vec![0.0; n]);
    let c = &state.contacts;
    for k in c.active() {
        let (a, b) = (c.a[k] as usize, c.b[k] as usize);
        let l = c.branch(k, pos, h);
        let dist = l.norm();
        let nrm = l * (1.0 / dist);
        let f = nrm * c.normal_force[k] + nrm.perp() * c.ft[k];
        let overlap = state.discs.radius[a] + state.discs.radius[b] - dist;
        force[a] -= f;
        force[b] += f;
        torque[a] -= (state.discs.radius[a] - 0.5 * overlap) * c.ft[k];
        torque[b] -= (state.discs.radius[b] - 0.5 * overlap) * c.ft[k];
    }
    (force, torque)
}

#[test]
fn resultants_of_a_three_block_packing_match_a_plain_pair_loop() {
    let (mut state, mut space) = compressed(5000, 21, 0.84, Friction::Coulomb(0.3));
    assert!(state.discs.len() > 2 * BLOCK as usize, "three blocks");
    // Shake it so that tangential springs load and some slide.
    let mut rng = ChaCha8Rng::seed_from_u64(22);
    for i in 0..state.discs.len() {
        state.discs.vel[i] =
            Vec2::new(rng.random_range(-0.01..0.01), rng.random_range(-0.01..0.01));
        state.discs.spin[i] = rng.random_range(-0.01..0.01);
    }
    let mut stepper = Stepper::new(Execution::Parallel);
    for _ in 0..50 {
        stepper.step(&mut state, &mut space, Request::NONE).unwrap();
    }
    let pos = state.discs.pos.clone();
    stepper.step(&mut state, &mut space, Request::NONE).unwrap();

    // The packing exercises what the block layout has to get right: pairs
    // reaching into a later block, also across the periodic boundary, with
    // tangential forces.
    let c = &state.contacts;
    let cross: Vec<usize> = c
        .active()
        .filter(|&k| c.a[k] / BLOCK != c.b[k] / BLOCK)
        .collect();
    assert!(cross.len() > 100, "{} cross-block contacts", cross.len());
    assert!(
        cross.iter().any(|&k| c.image[k] != [0, 0]),
        "a cross-block contact through the boundary"
    );
    assert!(
        cross.iter().filter(|&&k| c.ft[k] != 0.0).count() > cross.len() / 2,
        "cross-block contacts carry tangential force"
    );
    for &k in &cross {
        // The engine's normal force is the linear law's.
        let (a, b) = (c.a[k] as usize, c.b[k] as usize);
        let (ra, rb) = (state.discs.radius[a], state.discs.radius[b]);
        let overlap = ra + rb - c.branch(k, &pos, &space.h).norm();
        let want = 2.0 * ra * rb / (ra + rb) * overlap;
        assert!((c.normal_force[k] - want).abs() <= 1e-12 * want);
    }

    let (force, torque) = resultants(&state, &pos, &space.h);
    let f_scale = c.active().map(|k| c.normal_force[k]).fold(0.0, f64::max);
    let mut worst = (0.0f64, 0.0f64);
    for i in 0..state.discs.len() {
        // The engine sums in another (fixed) order: equal to rounding.
        let df = (state.discs.force[i] - force[i]).norm();
        let dt = (state.discs.torque[i] - torque[i]).abs();
        worst = (worst.0.max(df), worst.1.max(dt));
        assert!(
            df < 1e-12 * f_scale && dt < 1e-12 * f_scale,
            "disc {i} (block {}): engine {:?}, {} vs pair loop {:?}, {}",
            i / BLOCK as usize,
            state.discs.force[i],
            state.discs.torque[i],
            force[i],
            torque[i]
        );
    }
    // The comparison is sharp enough to see a single cross-block moment
    // taken with the lever arm r + δ/2 instead of r − δ/2 (a change δ·f_t).
    let sharpest = cross
        .iter()
        .map(|&k| {
            let (a, b) = (c.a[k] as usize, c.b[k] as usize);
            let (ra, rb) = (state.discs.radius[a], state.discs.radius[b]);
            (ra + rb - c.branch(k, &pos, &space.h).norm()) * c.ft[k].abs()
        })
        .fold(0.0, f64::max);
    assert!(
        sharpest > 1e6 * 1e-12 * f_scale,
        "{sharpest:e} vs {f_scale:e}"
    );
}
