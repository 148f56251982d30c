//! Many-disc properties: energy conservation, determinism across thread
//! counts, checkpoint round trips, non-finite chokepoint.

use crate::common;

use common::{bytes, compressed, shake};
use dem_core::{
    Execution, Friction, Lattice, Mat2, Request, State, StepError, Stepper, Vec2, checkpoint,
};
use std::collections::HashMap;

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

/// The energy sinks of the contacts in one step, from the state `before` it
/// (on the lattice `h`, deforming at the velocity gradient `l`) and `after`
/// it:
/// - sliding, `Σ μ·f_n·|slip|` over the pairs whose trial tangential force
///   `f_t − k_t·v_t·dt` (the spring carried on by the relative tangential
///   velocity `v_t` of the contact points at the start of the step, the
///   background flow `l·branch` included) was cut back to `±μ·f_n`; the
///   slip is the cut over `k_t`;
/// - contacts that opened, whose tangential springs are dropped with the
///   energy `f_t²/(2k_t)` they held;
/// - and how much the split of a sliding step's work between the spring and
///   the slip is undefined at this order: `|μf_n − f_t,old|·slip/2` (the
///   spring's work over the step taken at its old or its new force).
fn step_losses(before: &State, after: &State, h: &Mat2, l: &Mat2) -> Losses {
    let (d, law, dt) = (&before.discs, before.params.law, before.params.dt);
    let kt =
        |a: usize, b: usize| law.normal_stiffness(d.radius[a], d.radius[b]) * law.stiffness_ratio;
    let key = |c: &dem_core::Contacts, k: usize| (c.a()[k], c.b()[k], c.image()[k]);
    let old: HashMap<_, f64> = {
        let c = &before.contacts;
        c.active().map(|k| (key(c, k), c.ft[k])).collect()
    };
    let c = &after.contacts;
    let mut still = std::collections::HashSet::new();
    let (mut slid, mut split) = (0.0, 0.0);
    for k in c.active() {
        let (a, b) = (c.a()[k] as usize, c.b()[k] as usize);
        still.insert(key(c, k));
        let branch = c.branch(k, &d.pos, h);
        let dist = branch.norm();
        let t = (branch * (1.0 / dist)).perp();
        let half = 0.5 * (d.radius[a] + d.radius[b] - dist);
        let vt = (d.vel[b] - d.vel[a] + l.apply(branch)).dot(t)
            - (d.spin[a] * (d.radius[a] - half) + d.spin[b] * (d.radius[b] - half));
        let ft_old = old.get(&key(c, k)).copied().unwrap_or(0.0);
        let trial = ft_old - kt(a, b) * vt * dt;
        let cap = law.friction.mu() * c.normal_force[k];
        if trial.abs() > cap {
            slid += cap * (trial.abs() - cap) / kt(a, b);
            split += (cap - ft_old * trial.signum()).abs() * (trial.abs() - cap) / (2.0 * kt(a, b));
        }
    }
    let c = &before.contacts;
    let dropped = c
        .active()
        .filter(|&k| !still.contains(&key(c, k)))
        .map(|k| c.ft[k] * c.ft[k] / (2.0 * kt(c.a()[k] as usize, c.b()[k] as usize)))
        .sum();
    Losses {
        slid,
        dropped,
        split,
    }
}

/// What [`step_losses`] finds in a step.
struct Losses {
    slid: f64,
    dropped: f64,
    split: f64,
}

/// Energy budget of an undamped shaken packing run for `steps` steps.
struct Budget {
    /// Kinetic plus elastic energy at the first step.
    e0: f64,
    /// Energy lost by the last step.
    lost: f64,
    /// Dissipated by sliding.
    slid: f64,
    /// Dropped with the tangential springs of contacts that opened.
    dropped: f64,
}

fn energy_budget(friction: Friction, seed: u64, steps: usize) -> Budget {
    let (mut state, mut space) = compressed(400, seed, 0.84, friction);
    state.params.damping = 0.0;
    shake(&mut state, 0.02, seed + 1);
    let mut stepper = Stepper::new(Execution::Serial);
    let m0 = stepper.step(&mut state, &mut space, Request::ALL).unwrap();
    let e0 = m0.kinetic.unwrap() + m0.elastic.unwrap();
    let (mut e, mut slid, mut dropped) = (e0, 0.0, 0.0);
    for _ in 0..steps {
        let before = state.clone();
        let m = stepper.step(&mut state, &mut space, Request::ALL).unwrap();
        e = m.kinetic.unwrap() + m.elastic.unwrap();
        let losses = step_losses(&before, &state, &space.h, &Mat2::ZERO);
        slid += losses.slid;
        dropped += losses.dropped;
    }
    Budget {
        e0,
        lost: e0 - e,
        slid,
        dropped,
    }
}

#[test]
fn energy_lost_by_a_frictional_packing_is_the_work_of_sliding() {
    // Undamped, so sliding is the only real sink (with the little energy
    // of springs dropped as their contacts open, at most (μ·f_n)²/(2k_t)):
    // the energy lost over the run equals Σ μ·f_n·|slip| over steps and
    // sliding contacts.
    let b = energy_budget(Friction::Coulomb(0.3), 3, 5_000);
    assert!(
        b.slid > 0.2 * b.e0,
        "the run slides: {:e} dissipated of {:e}",
        b.slid,
        b.e0
    );
    // The leapfrog energy of the frictionless run stays within 2e-3·E0 of
    // its start (the test above); the balance holds to that and to the
    // first-order split of each sliding step into stick and slip (8e-4 of
    // the dissipated energy in this run).
    assert!(
        (b.lost - b.slid - b.dropped).abs() < 2e-3 * b.e0 + 1e-2 * b.slid,
        "energy lost {:e}, dissipated by sliding {:e}, dropped {:e} (E0 {:e})",
        b.lost,
        b.slid,
        b.dropped,
        b.e0
    );
}

#[test]
fn without_sliding_energy_leaves_only_with_the_springs_of_opening_contacts() {
    // Tangential springs that never slide store and return energy; the
    // only sink left is the spring a contact drops when it opens (uncapped,
    // it can hold much: here 60 % of the energy goes that way). A dropped
    // spring is counted as it was at the last step in contact, missing the
    // work of its last fraction of a step: 0.9 % of the dropped energy in
    // this run, hence the 2 %.
    let b = energy_budget(Friction::NoSliding, 3, 5_000);
    assert_eq!(b.slid, 0.0);
    assert!(b.dropped > 0.2 * b.e0, "contacts open: {:e}", b.dropped);
    assert!(
        (b.lost - b.dropped).abs() < 2e-3 * b.e0 + 2e-2 * b.dropped,
        "energy lost {:e}, dropped with opening contacts {:e} (E0 {:e})",
        b.lost,
        b.dropped,
        b.e0
    );
}

/// Cundall's local damping of one acceleration component as the engine
/// states it (`a ← a·(1 − λ·sgn(a·(v + a·dt/2)))`), written out here from
/// its definition, not taken from the engine.
fn cundall(a: f64, v: f64, lambda: f64, dt: f64) -> f64 {
    let s = a * (v + 0.5 * dt * a);
    let sgn = if s > 0.0 {
        1.0
    } else if s < 0.0 {
        -1.0
    } else {
        0.0
    };
    a * (1.0 - lambda * sgn)
}

/// The energy the damping took in one step, `Σ −F_damp·v̄·dt` over discs
/// and components, from the resultants the step left in `after` and the
/// velocities `before` it: the damped accelerations are recomputed from the
/// law above, and `v̄` is the mean of the velocities before and after the
/// kick, at which the step measures its kinetic energy.
fn damping_loss(before: &State, after: &State) -> f64 {
    let (d, lambda, dt) = (&before.discs, before.params.damping, before.params.dt);
    let mut lost = 0.0;
    for i in 0..d.len() {
        let (f, tq) = (after.discs.force[i], after.discs.torque[i]);
        let (m, inertia) = (d.mass[i], d.inertia[i]);
        let comps = [
            (f.x, m, d.vel[i].x),
            (f.y, m, d.vel[i].y),
            (tq, inertia, d.spin[i]),
        ];
        for (force, mass, v0) in comps {
            let a = force / mass;
            let damped = cundall(a, v0, lambda, dt);
            let v_mean = v0 + 0.5 * damped * dt;
            lost -= mass * (damped - a) * v_mean * dt;
        }
    }
    lost
}

/// The largest leapfrog "shadow" term of a step, `dt²/8·Σ(|F|²/m + τ²/I)`:
/// the kinetic energy measured at the mean of the half-step velocities
/// differs from that of the integrator's conserved (shadow) energy by a term
/// of this size, which does not accumulate.
fn shadow_term(state: &State) -> f64 {
    let (d, dt) = (&state.discs, state.params.dt);
    let sum: f64 = (0..d.len())
        .map(|i| d.force[i].norm2() / d.mass[i] + d.torque[i].powi(2) / d.inertia[i])
        .sum();
    dt * dt / 8.0 * sum
}

/// Energy budget of a damped, frictional periodic cell over a run of steps
/// at a fixed velocity gradient.
#[derive(Debug)]
struct DampedBudget {
    /// Kinetic plus elastic energy measured by the first and the last step.
    e0: f64,
    e1: f64,
    /// Work of the boundary, `Σ −M:L·dt` (`M` the contact moment, so that
    /// `−M/A` is the stress): the affine motion of every branch.
    boundary: f64,
    slid: f64,
    dropped: f64,
    damped: f64,
    /// `Σ` of [`Losses::split`].
    split: f64,
    /// The largest shadow term of any step.
    shadow: f64,
}

impl DampedBudget {
    /// What the balance leaves: `ΔE − (W − sliding − dropped − damping)`.
    fn imbalance(&self) -> f64 {
        (self.e1 - self.e0) - (self.boundary - self.slid - self.dropped - self.damped)
    }

    /// The balance's tolerance at the integrator's order: the split of each
    /// sliding step, the shadow term at both ends, and the little work of a
    /// dropped spring's last fraction of a step (2 % of it, as measured in
    /// the undamped test above).
    fn tolerance(&self) -> f64 {
        self.split + 2.0 * self.shadow + 2e-2 * self.dropped
    }
}

/// Runs the cell of `state` on `space` for `steps` steps at the velocity
/// gradient `l`, booking every term of its energy.
///
/// A step measures the energy of its start: the elastic energy of the
/// positions it starts from (with the tangential springs carried to them)
/// and the kinetic energy at the mean of the half-step velocities about
/// that time. Step `k` moves the discs from `x_k` to `x_{k+1}`, affinely by
/// `L·x_k·dt` under the moment `M_k` of its start; the sliding and the
/// springs dropped that this motion causes are found by step `k + 1`, which
/// carries the springs on. Each term is booked against the energy
/// difference it shows in; the ends differ by one step's damping at most.
fn damped_budget(state: &mut State, space: &mut Lattice, l: Mat2, steps: usize) -> DampedBudget {
    space.l = l;
    let dt = state.params.dt;
    let mut stepper = Stepper::new(Execution::Serial);
    let energy = |m: &dem_core::Measures| m.kinetic.unwrap() + m.elastic.unwrap();
    let ddot = |a: &Mat2, b: &Mat2| a.xx * b.xx + a.xy * b.xy + a.yx * b.yx + a.yy * b.yy;
    let mut m = stepper.step(state, space, Request::ALL).unwrap();
    let mut b = DampedBudget {
        e0: energy(&m),
        e1: 0.0,
        boundary: 0.0,
        slid: 0.0,
        dropped: 0.0,
        damped: 0.0,
        split: 0.0,
        shadow: shadow_term(state),
    };
    for _ in 0..steps {
        b.boundary -= ddot(&m.moment.unwrap(), &space.l) * dt;
        let before = state.clone();
        let h = space.h;
        m = stepper.step(state, space, Request::ALL).unwrap();
        let losses = step_losses(&before, state, &h, &space.l);
        b.slid += losses.slid;
        b.dropped += losses.dropped;
        b.split += losses.split;
        b.damped += damping_loss(&before, state);
        b.shadow = b.shadow.max(shadow_term(state));
    }
    b.e1 = energy(&m);
    b
}

/// A damped (λ = 0.2), frictional (μ = 0.5) cell of 400 discs at
/// `dt_scale` times the fixture's time step: a loading, a shear of 1 % at
/// a velocity gradient with rotation and volume change, then a probe, 0.1 %
/// more in another direction, as a servo would drive it, at the same rate
/// of strain.
fn loading_and_probe(dt_scale: f64) -> (DampedBudget, DampedBudget) {
    let (mut state, mut space) = compressed(400, 3, 0.84, Friction::Coulomb(0.5));
    state.params.damping = 0.2;
    state.params.dt *= dt_scale;
    let steps = (4000.0 / dt_scale) as usize;
    let rate = 0.01 / (steps as f64 * state.params.dt);
    let loading = Mat2 {
        xx: 1.0,
        xy: 0.6,
        yx: 0.0,
        yy: -1.2,
    };
    let probe = Mat2 {
        xx: -0.5,
        xy: -0.3,
        yx: 0.4,
        yy: 0.9,
    };
    let a = damped_budget(&mut state, &mut space, loading * rate, steps);
    let b = damped_budget(&mut state, &mut space, probe * rate, steps / 10);
    (a, b)
}

#[test]
fn a_damped_sheared_cell_spends_the_boundary_work_on_its_energy_sliding_and_damping() {
    // Boundary work = Δ(kinetic + elastic) + sliding + dropped springs +
    // damping, over a loading and over a probe, within the tolerance of the
    // integrator's order (`DampedBudget::tolerance`).
    let (loading, probe) = loading_and_probe(1.0);
    for (what, b) in [("loading", &loading), ("probe", &probe)] {
        let scale = b.boundary.abs() + b.slid + b.damped;
        assert!(
            b.imbalance().abs() <= b.tolerance(),
            "{what}: imbalance {:e} beyond the tolerance {:e}: {b:?}",
            b.imbalance(),
            b.tolerance()
        );
        // Each term is real and the tolerance is far below every one of
        // them: leaving out the damping (or the boundary work, or the
        // sliding) breaks the balance many times over.
        assert!(
            b.tolerance() < 2e-3 * scale,
            "{what}: a tolerance of {:e} against terms of {scale:e}",
            b.tolerance()
        );
        for (term, v) in [
            ("boundary work", b.boundary.abs()),
            ("sliding", b.slid),
            ("damping", b.damped),
        ] {
            assert!(
                v > 20.0 * b.tolerance(),
                "{what}: {term} {v:e} is not resolved by the tolerance {:e}",
                b.tolerance()
            );
        }
    }
    // The balance closes at the integrator's order: half the time step,
    // half the imbalance (first order, from the split of the sliding steps),
    // where a missing physical sink would not shrink.
    let (fine_loading, _) = loading_and_probe(0.5);
    let ratio = fine_loading.imbalance() / loading.imbalance();
    assert!(
        (0.35..0.65).contains(&ratio),
        "halving the step scales the imbalance by {ratio} ({:e} to {:e})",
        loading.imbalance(),
        fine_loading.imbalance()
    );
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

/// The disc, quantity and step a step's error names.
fn named(err: StepError) -> (usize, &'static str, u64) {
    match err {
        StepError::NonFinite {
            disc,
            quantity,
            step,
        } => (disc, quantity, step),
        other => panic!("expected NonFinite, got {other}"),
    }
}

/// What a fresh stepper names when it steps a copy of `state` spoilt by
/// `spoil`.
fn named_after(
    state: &State,
    space: &Lattice,
    spoil: impl FnOnce(&mut State),
) -> (usize, &'static str, u64) {
    let mut bad = state.clone();
    spoil(&mut bad);
    let err = Stepper::new(Execution::Serial)
        .step(&mut bad, &mut space.clone(), Request::NONE)
        .unwrap_err();
    named(err)
}

/// The last pair in contact.
fn last_contact(s: &State) -> usize {
    let c = &s.contacts;
    (0..c.len())
        .rev()
        .find(|&k| c.normal_force[k] > 0.0)
        .expect("a pair in contact")
}

#[test]
fn each_non_finite_input_is_named_with_its_disc_and_quantity() {
    let (state, space) = compressed(200, 10, 0.84, Friction::Coulomb(0.5));
    // Coincident centres are named by the first disc of their pair.
    let coincident = state.contacts.a()[last_contact(&state)] as usize;
    assert!(coincident > 0, "not the first pair's disc");
    type Spoil = fn(&mut State);
    let cases: [(Spoil, usize, &str); 7] = [
        (
            |s| s.discs.pos[12] = Vec2::new(0.0, f64::NAN),
            12,
            "position",
        ),
        (
            |s| s.discs.vel[17] = Vec2::new(f64::NAN, 0.0),
            17,
            "velocity",
        ),
        (|s| s.discs.spin[30] = f64::INFINITY, 30, "spin"),
        // An infinite radius makes every tracked pair of the disc overlap
        // without end; a zero radius is named before a later NaN velocity.
        (|s| s.discs.radius[40] = f64::INFINITY, 40, "radius"),
        (
            |s| {
                s.discs.radius[2] = 0.0;
                s.discs.vel[9] = Vec2::new(f64::NAN, 0.0);
            },
            2,
            "radius",
        ),
        (|s| s.discs.radius[3] = f64::NAN, 3, "radius"),
        // Coincident centres: the normal is NaN, the normal force finite and
        // the tangential one NaN.
        (
            |s| {
                let k = last_contact(s);
                let (ia, ib) = (s.contacts.a()[k] as usize, s.contacts.b()[k] as usize);
                s.discs.pos[ib] = s.discs.pos[ia];
                s.discs.vel[ib] = Vec2::new(0.0, 1e-3);
            },
            coincident,
            "contact force (coincident centres?)",
        ),
    ];
    for (spoil, disc, quantity) in cases {
        assert_eq!(
            named_after(&state, &space, spoil),
            (disc, quantity, state.step)
        );
    }
}

#[test]
fn a_value_made_non_finite_by_the_step_is_named_with_its_disc() {
    let (state, space) = compressed(200, 10, 0.84, Friction::Coulomb(0.5));
    let c = &state.contacts;
    let in_contact = |i: usize| {
        c.active()
            .any(|k| c.a()[k] as usize == i || c.b()[k] as usize == i)
    };
    let found: Vec<usize> = (5..200).filter(|&i| in_contact(i)).take(2).collect();
    let (i, j) = (found[0], found[1]);
    // A massless disc in contact accelerates without bound: its position
    // (moved first) is the first value to go.
    assert_eq!(
        named_after(&state, &space, |s| s.discs.mass[i] = 0.0),
        (i, "position", state.step)
    );
    // Without moment of inertia it is the spin.
    assert_eq!(
        named_after(&state, &space, |s| s.discs.inertia[j] = 0.0),
        (j, "spin", state.step)
    );

    // The resultant of finite pair forces can overflow: a disc of radius 10
    // pressed from the same side by two discs of radius 1 at a centre
    // distance of 3.63, 20° above and below its axis (they do not touch each
    // other), with normal forces of 1.14e308 each: the x components on the
    // middle disc sum to 2.1e308. The pair forces and the force stage's
    // chokepoint sums stay finite.
    let (c, s, d) = (20f64.to_radians().cos(), 20f64.to_radians().sin(), 3.63);
    let discs = dem_core::Discs::at_rest(
        &[
            Vec2::new(-d * c, d * s),
            Vec2::new(0.0, 0.0),
            Vec2::new(-d * c, -d * s),
        ],
        &[1.0, 10.0, 1.0],
        1.0,
    );
    let mut three = State::new(
        discs,
        dem_core::Params {
            law: dem_core::ContactLaw {
                young: 8.5e306,
                stiffness_ratio: 1.0,
                friction: Friction::Coulomb(0.5),
            },
            dt: 1e-3,
            damping: 0.0,
            skin: 0.1,
        },
    );
    let err = Stepper::new(Execution::Serial)
        .step(&mut three, &mut dem_core::OpenSpace, Request::NONE)
        .unwrap_err();
    assert_eq!(named(err), (1, "force", 0));
}

#[test]
fn a_step_advances_the_clock_the_counter_and_the_stage_timers() {
    let (mut state, mut space) = compressed(200, 10, 0.84, Friction::Coulomb(0.5));
    let (t0, n0, dt) = (state.time, state.step, state.params.dt);
    let mut stepper = Stepper::new(Execution::Serial);
    let start = std::time::Instant::now();
    let mut clock = t0;
    for _ in 0..30 {
        stepper.step(&mut state, &mut space, Request::NONE).unwrap();
        clock += dt;
    }
    let elapsed = start.elapsed();
    assert_eq!((state.step, state.time), (n0 + 30, clock));
    assert!(state.time > t0);
    // The timers count this stepper's steps, and their stages are a part
    // of the time the steps took.
    let times = stepper.times();
    assert_eq!(times.steps, 30);
    let staged = times.neighbours + times.forces + times.control + times.integrate;
    assert!(times.forces > std::time::Duration::ZERO && staged <= elapsed);
}
