//! Many-disc properties: energy conservation, determinism across thread
//! counts, checkpoint round trips, non-finite chokepoint.

mod common;

use common::{bytes, compressed};
use dem_core::{Execution, Friction, Request, State, StepError, Stepper, Vec2, checkpoint};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Shake a packing: random velocities of about `v` so that contacts open and close.
fn shake(state: &mut State, v: f64, seed: u64) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    for i in 0..state.discs.len() {
        state.discs.vel[i] = Vec2::new(rng.random_range(-v..v), rng.random_range(-v..v));
        state.discs.spin[i] = rng.random_range(-v..v);
    }
}

#[test]
fn undamped_frictionless_packing_conserves_energy() {
    let (mut state, mut space) = compressed(400, 1, 0.84, Friction::Frictionless);
    state.params.damping = 0.0;
    shake(&mut state, 0.02, 2);
    let mut stepper = Stepper::new(Execution::Serial);
    let mut energies = Vec::new();
    let mut opened_or_closed = 0;
    let mut last_active = state.contacts.n_active();
    for _ in 0..10_000 {
        let m = stepper.step(&mut state, &mut space, Request::ALL).unwrap();
        energies.push(m.kinetic.unwrap() + m.elastic.unwrap());
        let active = state.contacts.n_active();
        opened_or_closed += active.abs_diff(last_active);
        last_active = active;
    }
    let e0 = energies[1];
    let drift = energies
        .iter()
        .skip(1)
        .map(|e| (e - e0).abs())
        .fold(0.0, f64::max);
    // Leapfrog with dt = 0.1·sqrt(m_min/k_max): bounded error, no secular drift.
    assert!(drift < 2e-3 * e0, "energy drift {drift:e} of {e0:e}");
    assert!(
        opened_or_closed > 100,
        "contacts changed {opened_or_closed} times"
    );
}

#[test]
fn frictional_undamped_packing_never_gains_energy() {
    let (mut state, mut space) = compressed(400, 3, 0.84, Friction::Coulomb(0.3));
    state.params.damping = 0.0;
    shake(&mut state, 0.02, 4);
    let mut stepper = Stepper::new(Execution::Serial);
    let m0 = stepper.step(&mut state, &mut space, Request::ALL).unwrap();
    let e0 = m0.kinetic.unwrap() + m0.elastic.unwrap();
    for _ in 0..5_000 {
        let m = stepper.step(&mut state, &mut space, Request::ALL).unwrap();
        let e = m.kinetic.unwrap() + m.elastic.unwrap();
        assert!(e < e0 * (1.0 + 2e-3), "energy rose: {e} > {e0}");
    }
}

fn run_on_pool(threads: usize, exec: Execution) -> Vec<u8> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| {
        let (mut state, mut space) = compressed(3000, 5, 0.83, Friction::Coulomb(0.5));
        shake(&mut state, 0.01, 6);
        let mut stepper = Stepper::new(exec);
        let rebuilds = state.contacts.rebuilds;
        for _ in 0..1500 {
            stepper.step(&mut state, &mut space, Request::ALL).unwrap();
        }
        assert!(
            state.contacts.rebuilds > rebuilds,
            "the run rebuilds its pair list"
        );
        bytes(&state)
    })
}

#[test]
fn bitwise_identical_for_any_thread_count() {
    let one = run_on_pool(1, Execution::Parallel);
    let two = run_on_pool(2, Execution::Parallel);
    let serial = run_on_pool(2, Execution::Serial);
    assert!(one == two, "1 and 2 threads differ");
    assert!(one == serial, "serial and parallel execution differ");
}

#[test]
fn checkpoint_round_trip_is_bitwise() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("state.bin");
    let (mut a, mut space_a) = compressed(500, 7, 0.84, Friction::Coulomb(0.5));
    shake(&mut a, 0.01, 8);
    let mut stepper = Stepper::new(Execution::Serial);
    for _ in 0..300 {
        stepper.step(&mut a, &mut space_a, Request::NONE).unwrap();
    }
    checkpoint::save(&path, "dem-core/state", 1, &a).unwrap();
    let (mut b, version): (State, u32) = checkpoint::load(&path, "dem-core/state", 1).unwrap();
    assert_eq!(version, 1);
    let mut space_b = space_a;
    let mut fresh = Stepper::new(Execution::Serial);
    for _ in 0..700 {
        stepper.step(&mut a, &mut space_a, Request::NONE).unwrap();
        fresh.step(&mut b, &mut space_b, Request::NONE).unwrap();
    }
    assert!(bytes(&a) == bytes(&b), "continuing after a reload differs");
}

#[test]
fn broken_checkpoints_give_clear_errors() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("state.bin");
    let (state, _) = compressed(50, 9, 0.8, Friction::Frictionless);
    checkpoint::save(&path, "dem-core/state", 3, &state).unwrap();
    let newer = checkpoint::load::<State>(&path, "dem-core/state", 2).unwrap_err();
    assert!(newer.to_string().contains("newer"), "{newer}");
    let older = checkpoint::load::<State>(&path, "dem-core/state", 4).unwrap_err();
    assert!(older.to_string().contains("older"), "{older}");
    let kind = checkpoint::load::<State>(&path, "other", 3).unwrap_err();
    assert!(kind.to_string().contains("other"), "{kind}");
    // Flip a byte in the payload.
    let mut raw = std::fs::read(&path).unwrap();
    let n = raw.len();
    raw[n - 10] ^= 0xff;
    std::fs::write(&path, &raw).unwrap();
    let corrupt = checkpoint::load::<State>(&path, "dem-core/state", 3).unwrap_err();
    assert!(corrupt.to_string().contains("checksum"), "{corrupt}");
    std::fs::write(&path, &raw[..n / 2]).unwrap();
    let cut = checkpoint::load::<State>(&path, "dem-core/state", 3).unwrap_err();
    assert!(cut.to_string().contains("truncated"), "{cut}");
    std::fs::write(&path, b"hello").unwrap();
    let alien = checkpoint::load::<State>(&path, "dem-core/state", 3).unwrap_err();
    assert!(
        alien.to_string().contains("not a noncoax checkpoint"),
        "{alien}"
    );
    let missing =
        checkpoint::load::<State>(&dir.path().join("nope.bin"), "dem-core/state", 3).unwrap_err();
    assert!(missing.to_string().contains("nope.bin"), "{missing}");
}

#[test]
fn non_finite_values_are_caught_with_the_disc_index() {
    let (mut state, mut space) = compressed(200, 10, 0.84, Friction::Coulomb(0.5));
    state.discs.vel[17] = Vec2::new(f64::NAN, 0.0);
    let mut stepper = Stepper::new(Execution::Serial);
    let err = stepper
        .step(&mut state, &mut space, Request::NONE)
        .unwrap_err();
    match err {
        StepError::NonFinite { disc, .. } => assert_eq!(disc, 17),
        other => panic!("expected NonFinite, got {other}"),
    }
}
