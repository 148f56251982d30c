//! The contact law (`docs/physics.md`) against analytic two-disc cases.

use crate::common;

use common::{make_kinematic, pair, unequal_pair};
use dem_core::{ContactLaw, Execution, Friction, OpenSpace, PairMotion, Request, Stepper, Vec2};
use std::cell::Cell;
use std::f64::consts::PI;

/// Head-on collision of discs of radii `ra` and `rb` (density 1, E = 1),
/// approaching along x at relative speed `1e-3` with zero total momentum,
/// with time step `dt_fraction·sqrt(m_eff/k_n)`. Returns the contact
/// duration, the restitution (separation speed over approach speed) and the
/// time step.
fn head_on(ra: f64, rb: f64, damping: f64, dt_fraction: f64) -> (f64, f64, f64) {
    let (ma, mb) = (PI * ra * ra, PI * rb * rb);
    let m_eff = ma * mb / (ma + mb);
    let kn = 2.0 * ra * rb / (ra + rb);
    let dt = dt_fraction * (m_eff / kn).sqrt();
    let mut s = unequal_pair(
        (Vec2::new(0.0, 0.0), ra),
        (Vec2::new(ra + rb + 1e-3, 0.0), rb),
        Friction::Coulomb(0.5),
        1.0,
        dt,
        damping,
    );
    let v = 1e-3;
    s.discs.vel[0] = Vec2::new(v * mb / (ma + mb), 0.0);
    s.discs.vel[1] = Vec2::new(-v * ma / (ma + mb), 0.0);
    let mut stepper = Stepper::new(Execution::Serial);
    let (mut first, mut last) = (None, None);
    for n in 0..200_000 {
        stepper.step(&mut s, &mut OpenSpace, Request::NONE).unwrap();
        if s.contacts.n_active() > 0 {
            first.get_or_insert(n);
            last = Some(n);
        } else if last.is_some() {
            break;
        }
    }
    let (first, last) = (first.unwrap(), last.unwrap());
    let duration = (last - first + 1) as f64 * dt;
    let v_out = s.discs.vel[1].x - s.discs.vel[0].x;
    (duration, v_out / v, dt)
}

/// Contact duration and restitution of a linear contact under Cundall's
/// local damping of factor `λ`, as this engine applies it: every disc's
/// acceleration is scaled by `1 + λ` while its speed falls (compression) and
/// by `1 − λ` while it rises (restitution). In the frame of zero momentum
/// both discs brake and speed up together, so the relative motion is a
/// half-oscillation of stiffness `(1 + λ)·k` in, then one of `(1 − λ)·k` out:
/// the overlap peaks at `δ_max = v·sqrt(m_eff/((1 + λ)k))` and the discs
/// leave at `v' = δ_max·sqrt((1 − λ)k/m_eff)`, so
/// `e = sqrt((1 − λ)/(1 + λ))`, over a time
/// `(π/2)·sqrt(m_eff/k)·(1/sqrt(1 + λ) + 1/sqrt(1 − λ))`.
fn analytic(ra: f64, rb: f64, damping: f64) -> (f64, f64) {
    let (ma, mb) = (PI * ra * ra, PI * rb * rb);
    let m_eff = ma * mb / (ma + mb);
    let kn = 2.0 * ra * rb / (ra + rb);
    let t = 0.5 * PI * (m_eff / kn).sqrt();
    (
        t * (1.0 / (1.0 + damping).sqrt() + 1.0 / (1.0 - damping).sqrt()),
        ((1.0 - damping) / (1.0 + damping)).sqrt(),
    )
}

#[test]
fn head_on_undamped_duration_and_restitution() {
    let (duration, e, dt) = head_on(1.0, 1.0, 0.0, 0.01);
    // m_eff = m/2 = π/2, k_n = E·2r1r2/(r1+r2) = 1.
    let expect = PI * (PI / 2.0_f64).sqrt();
    assert!(
        (duration - expect).abs() < 2.0 * dt,
        "duration {duration}, expected {expect} (dt {dt})"
    );
    // Separation speed equals approach speed: restitution 1.
    assert!((e - 1.0).abs() < 1e-3, "restitution {e}");
}

#[test]
fn unequal_discs_collide_with_the_harmonic_mean_stiffness() {
    // r = 0.5 and 1: k_n = E·2·0.5·1/1.5 = 2/3 (the arithmetic mean would
    // give 0.75, a contact 6 % shorter), m_eff = (π/4·π)/(5π/4) = π/5.
    let (duration, e, dt) = head_on(0.5, 1.0, 0.0, 0.01);
    let expect = PI * ((PI / 5.0) / (2.0 / 3.0_f64)).sqrt();
    assert!(
        (duration - expect).abs() < 2.0 * dt,
        "duration {duration}, expected {expect} (dt {dt})"
    );
    assert!((e - 1.0).abs() < 1e-3, "restitution {e}");
    // The same pair numbered the other way round.
    let (swapped, ..) = head_on(1.0, 0.5, 0.0, 0.01);
    assert!(
        (swapped - duration).abs() < 0.5 * dt,
        "{swapped} vs {duration}"
    );
}

#[test]
fn damped_restitution_and_duration_match_local_damping_of_a_linear_contact() {
    for (ra, rb) in [(1.0, 1.0), (0.5, 1.0)] {
        for damping in [0.1, 0.2, 0.5] {
            let (duration, e, dt) = head_on(ra, rb, damping, 0.01);
            let (t_expect, e_expect) = analytic(ra, rb, damping);
            // At dt = 1e-2·sqrt(m_eff/k) the leapfrog contact misses the
            // analytic restitution by at most 1.4e-5 (measured); the
            // neighbouring damping forms are far off (e.g. `(1 − λ)/(1 + λ)`
            // without the root gives 0.67 instead of 0.82 at λ = 0.2). The
            // duration is counted in whole steps, and the factor switches at
            // the step where the speed changes sign: within two steps.
            assert!(
                (e - e_expect).abs() < 1e-4,
                "r = {ra}, {rb}, λ = {damping}: restitution {e}, analytic {e_expect}"
            );
            assert!(
                (duration - t_expect).abs() < 2.0 * dt,
                "r = {ra}, {rb}, λ = {damping}: duration {duration}, analytic {t_expect}"
            );
        }
    }
}

/// Press two discs together, then shear b past a slowly along the tangent;
/// returns the history of (tangential displacement, f_t, f_n).
fn shear_pair(friction: Friction) -> Vec<(f64, f64, f64)> {
    shear_unequal_pair(friction, 1.0, 1.0, 1.0)
}

/// As [`shear_pair`] for discs of radii `ra` (disc 0) and `rb` (disc 1) and
/// `k_t/k_n = ratio`.
fn shear_unequal_pair(friction: Friction, ra: f64, rb: f64, ratio: f64) -> Vec<(f64, f64, f64)> {
    let overlap = 0.01;
    let dt = 0.01;
    let x = ra + rb - overlap;
    let mut s = unequal_pair(
        (Vec2::new(0.0, 0.0), ra),
        (Vec2::new(x, 0.0), rb),
        friction,
        ratio,
        dt,
        0.0,
    );
    make_kinematic(&mut s);
    let v = 1e-3; // slow tangential (y) velocity of b
    s.discs.vel[1] = Vec2::new(0.0, v);
    let mut stepper = Stepper::new(Execution::Serial);
    let mut out = Vec::new();
    for n in 0..4000 {
        // Keep the normal overlap fixed: move b along y only.
        s.discs.pos[1].x = x;
        stepper.step(&mut s, &mut OpenSpace, Request::NONE).unwrap();
        let (f_n, ft) = (s.contacts.normal_force[0], s.contacts.ft[0]);
        // The leapfrog velocity of step n is that of the displacement ending
        // at the force evaluation: n + 1 increments of v·dt so far.
        out.push(((n + 1) as f64 * v * dt, ft, f_n));
    }
    out
}

#[test]
fn tangential_stick_then_slide() {
    let mu = 0.3;
    let hist = shear_pair(Friction::Coulomb(mu));
    let kt = 1.0;
    let (_, _, f_n) = hist[0];
    assert!((f_n - 0.01).abs() < 1e-6, "f_n = k_n·δ = 0.01, got {f_n}");
    let slide_at = mu * f_n / kt; // displacement at which sliding starts
    for &(delta, ft, f_n) in &hist {
        if delta < 0.9 * slide_at {
            // Stick: force on b opposes its motion, magnitude k_t·δ_t.
            assert!(
                (ft + kt * delta).abs() < 1e-3 * kt * delta + 1e-12,
                "stick at δ = {delta}: f_t = {ft}"
            );
        } else if delta > 1.1 * slide_at {
            assert!(
                (ft.abs() - mu * f_n).abs() < 1e-9,
                "slide at δ = {delta}: |f_t| = {}, μ f_n = {}",
                ft.abs(),
                mu * f_n
            );
        }
    }
    assert!(
        hist.last().unwrap().0 > 2.0 * slide_at,
        "test reaches sliding"
    );
}

#[test]
fn unequal_discs_stick_with_k_t_from_the_harmonic_mean_and_the_stiffness_ratio() {
    // r = 0.5 and 1, k_t/k_n = 0.4: k_n = 2/3, k_t = 4/15, f_n = k_n·δ.
    let mu = 0.3;
    for (ra, rb) in [(0.5, 1.0), (1.0, 0.5)] {
        let hist = shear_unequal_pair(Friction::Coulomb(mu), ra, rb, 0.4);
        let kn = 2.0 / 3.0;
        let kt = 0.4 * kn;
        let (_, _, f_n) = hist[0];
        assert!(
            (f_n - kn * 0.01).abs() < 1e-9,
            "f_n = k_n·δ = {}, got {f_n}",
            kn * 0.01
        );
        let slide_at = mu * f_n / kt;
        let (mut stuck, mut slid) = (0, 0);
        for &(delta, ft, f_n) in &hist {
            if delta < 0.9 * slide_at {
                stuck += 1;
                assert!(
                    (ft + kt * delta).abs() < 1e-3 * kt * delta + 1e-12,
                    "r = {ra}, {rb}: stick at δ = {delta}: f_t = {ft}, k_t·δ = {}",
                    kt * delta
                );
            } else if delta > 1.1 * slide_at {
                slid += 1;
                assert!((ft.abs() - mu * f_n).abs() < 1e-9, "r = {ra}, {rb}");
            }
        }
        assert!(stuck > 100 && slid > 100, "{stuck} stuck, {slid} sliding");
    }
}

/// Disc `spinning` (0 or 1) of a pressed pair of radii 0.5 (disc 0) and 1
/// (disc 1) turns in place at `ω` for `steps` steps against the other, both
/// kinematic, sliding suppressed, `k_t/k_n = 0.4`. Returns the state.
fn spin_in_place(spinning: usize, omega: f64, steps: usize) -> dem_core::State {
    let (ra, rb, overlap) = (0.5, 1.0, 0.01);
    let mut s = unequal_pair(
        (Vec2::new(0.0, 0.0), ra),
        (Vec2::new(ra + rb - overlap, 0.0), rb),
        Friction::NoSliding,
        0.4,
        0.01,
        0.0,
    );
    make_kinematic(&mut s);
    s.discs.spin[spinning] = omega;
    let mut stepper = Stepper::new(Execution::Serial);
    for _ in 0..steps {
        stepper.step(&mut s, &mut OpenSpace, Request::NONE).unwrap();
    }
    s
}

#[test]
fn lever_arms_of_unequal_discs_are_r_minus_half_the_overlap() {
    // The contact point sits in the middle of the overlap, at r_a − δ/2
    // from a's centre and r_b − δ/2 from b's. A disc turning in place at ω
    // drags its surface past the contact at ω·(r − δ/2): the spring loads
    // at k_t·ω·(r − δ/2) per unit time, and its force turns both discs with
    // the moments −(r_a − δ/2)·f_t and −(r_b − δ/2)·f_t.
    let (ra, rb, overlap) = (0.5, 1.0, 0.01);
    let (kt, dt, omega, steps) = (0.4 * 2.0 / 3.0, 0.01, 1e-3, 50);
    let h = 0.5 * overlap;
    for (spinning, arm) in [(0, ra - h), (1, rb - h)] {
        let s = spin_in_place(spinning, omega, steps);
        let ft = s.contacts.ft[0];
        // A kinematic disc keeps its spin: it has turned by ω·t, the other
        // (moment of inertia 1e30) by nothing measurable.
        let turned = s.discs.angle[spinning];
        assert!(
            (turned - omega * dt * steps as f64).abs() < 1e-15,
            "{turned}"
        );
        assert!(s.discs.angle[1 - spinning].abs() < 1e-30);
        // Turning counter-clockwise, a's surface moves along +t = +y at the
        // contact, b's along −t: either way b's surface slips along −t
        // relative to a's, and the force on b opposes it (f_t > 0).
        let want = kt * omega * arm * dt * steps as f64;
        assert!(
            (ft - want).abs() < 1e-12 * want.abs(),
            "disc {spinning} turning: f_t = {ft}, k_t·ω·(r − δ/2)·t = {want}"
        );
        for (i, r) in [(0, ra), (1, rb)] {
            let torque = s.discs.torque[i];
            let want = -(r - h) * ft;
            assert!(
                (torque - want).abs() < 1e-12 * want.abs(),
                "moment on disc {i}: {torque}, −(r − δ/2)·f_t = {want}"
            );
        }
        // Forces are equal and opposite: f_n along the normal, f_t along
        // the tangent.
        let f_n = s.contacts.normal_force[0];
        assert!(
            (s.discs.force[1].x - f_n).abs() < 1e-15 && (s.discs.force[1].y - ft).abs() < 1e-15
        );
        assert!(
            s.discs.force[0].x == -s.discs.force[1].x && s.discs.force[0].y == -s.discs.force[1].y
        );
    }
}

#[test]
fn numbering_a_pair_the_other_way_round_changes_nothing() {
    // An oblique, damped, sliding collision of unequal discs with spin: the
    // same motion whichever disc is `a`.
    let run = |swap: bool| {
        let small = (Vec2::new(0.1, 0.2), 0.5);
        let dir = Vec2::new(30f64.to_radians().cos(), 30f64.to_radians().sin());
        let big = (small.0 + dir * (1.5 - 0.004), 1.0);
        let (d0, d1) = if swap { (big, small) } else { (small, big) };
        let mut s = unequal_pair(d0, d1, Friction::Coulomb(0.3), 0.7, 0.01, 0.2);
        let (i_small, i_big) = if swap { (1, 0) } else { (0, 1) };
        s.discs.vel[i_small] = Vec2::new(2e-3, -1e-3);
        s.discs.vel[i_big] = Vec2::new(-1e-3, 1.5e-3);
        s.discs.spin[i_small] = 3e-3;
        s.discs.spin[i_big] = -1e-3;
        let mut stepper = Stepper::new(Execution::Serial);
        let mut slid = false;
        for _ in 0..400 {
            stepper.step(&mut s, &mut OpenSpace, Request::NONE).unwrap();
            let c = &s.contacts;
            slid |= c.len() == 1 && c.ft[0].abs() == 0.3 * c.normal_force[0] && c.ft[0] != 0.0;
        }
        assert!(slid, "the contact slides at some point");
        let d = &s.discs;
        [i_small, i_big].map(|i| (d.pos[i], d.vel[i], d.spin[i], d.angle[i]))
    };
    let (a, b) = (run(false), run(true));
    for (x, y) in a.iter().zip(&b) {
        assert!(
            (x.0 - y.0).norm() < 1e-14,
            "position {:?} vs {:?}",
            x.0,
            y.0
        );
        assert!(
            (x.1 - y.1).norm() < 1e-16,
            "velocity {:?} vs {:?}",
            x.1,
            y.1
        );
        assert!((x.2 - y.2).abs() < 1e-16, "spin {} vs {}", x.2, y.2);
        assert!((x.3 - y.3).abs() < 1e-14, "angle {} vs {}", x.3, y.3);
    }
}

#[test]
fn no_sliding_never_slides() {
    let hist = shear_pair(Friction::NoSliding);
    for &(delta, ft, _) in &hist {
        assert!(
            (ft + delta).abs() < 1e-3 * delta + 1e-12,
            "δ = {delta}: f_t = {ft}"
        );
    }
    let (delta, ft, f_n) = *hist.last().unwrap();
    assert!(
        ft.abs() > 2.0 * f_n,
        "far past any Coulomb cap: {ft} vs {f_n} at {delta}"
    );
}

#[test]
fn frictionless_carries_no_tangential_force() {
    let hist = shear_pair(Friction::Frictionless);
    assert!(hist.iter().all(|&(_, ft, _)| ft == 0.0));
}

#[test]
fn rigid_rotation_keeps_force_magnitudes() {
    // Load a pair normally and tangentially, then rotate it rigidly by 90°
    // about its midpoint; both force components must keep their magnitude.
    let overlap = 0.01;
    let dt = 0.01;
    let mut s = pair(
        Vec2::new(0.0, 0.0),
        Vec2::new(2.0 - overlap, 0.0),
        Friction::NoSliding,
        dt,
        0.0,
    );
    make_kinematic(&mut s);
    let mut stepper = Stepper::new(Execution::Serial);
    // Tangential preload: slide b along y by 1e-3.
    s.discs.vel[1] = Vec2::new(0.0, 1e-3 / (100.0 * dt));
    for _ in 0..100 {
        stepper.step(&mut s, &mut OpenSpace, Request::NONE).unwrap();
    }
    // One step at rest, so that the forces belong to the current positions.
    s.discs.vel[1] = Vec2::ZERO;
    stepper.step(&mut s, &mut OpenSpace, Request::NONE).unwrap();
    let centre = (s.discs.pos[0] + s.discs.pos[1]) * 0.5;
    let arm = [s.discs.pos[0] - centre, s.discs.pos[1] - centre];
    let (ft0, fn0) = (s.contacts.ft[0], s.contacts.normal_force[0]);
    assert!(ft0.abs() > 5e-4);
    let omega = 1e-3;
    let steps = ((PI / 2.0) / (omega * dt)).round() as usize;
    for n in 0..steps {
        // Exact rigid motion: positions on the circle, velocities and spins
        // of the rotation at the half step.
        let th = omega * dt * n as f64;
        let thm = th - 0.5 * omega * dt;
        for (i, &r) in arm.iter().enumerate() {
            s.discs.pos[i] = centre + rot(r, th);
            s.discs.vel[i] = rot(r, thm).perp() * omega;
            s.discs.spin[i] = omega;
        }
        stepper.step(&mut s, &mut OpenSpace, Request::NONE).unwrap();
    }
    let fn1 = s.contacts.normal_force[0];
    assert!(
        (s.contacts.ft[0] - ft0).abs() < 1e-9 * ft0.abs().max(1.0),
        "tangential force changed: {ft0} → {}",
        s.contacts.ft[0]
    );
    assert!(
        (fn1 - fn0).abs() < 1e-9,
        "normal force changed: {fn0} → {fn1}"
    );
    // And the force really turned with the pair.
    let n_now =
        (s.discs.pos[1] - s.discs.pos[0]) * (1.0 / (s.discs.pos[1] - s.discs.pos[0]).norm());
    assert!(n_now.y > 0.999, "pair turned a quarter: n = {n_now:?}");
}

fn rot(v: Vec2, th: f64) -> Vec2 {
    let (s, c) = th.sin_cos();
    Vec2::new(c * v.x - s * v.y, s * v.x + c * v.y)
}

// The disc–disc law alone (`ContactLaw::disc_disc`), without a step.

fn coulomb(mu: f64, ratio: f64) -> ContactLaw {
    ContactLaw {
        young: 1.0,
        stiffness_ratio: ratio,
        friction: Friction::Coulomb(mu),
    }
}

/// `b` sliding past `a` along the tangent at `vt`, no spin.
fn sliding_at(vt: f64, tangent: Vec2) -> impl Fn() -> PairMotion {
    move || PairMotion {
        vrel: tangent * vt,
        spin_a: 0.0,
        spin_b: 0.0,
    }
}

#[test]
fn the_law_loads_the_tangential_spring_by_the_sliding_velocity() {
    // r = 0.5 and 1 at 45°, overlap 0.01: k_n = 2/3, k_t = 0.4·k_n.
    let (ra, rb, overlap, dt) = (0.5, 1.0, 0.01, 0.1);
    let dir = Vec2::new(1.0, 1.0) * (1.0 / 2f64.sqrt());
    let branch = dir * (ra + rb - overlap);
    let law = coulomb(0.5, 0.4);
    let t = dir.perp();
    let c = law
        .disc_disc(ra, rb, branch, 0.0, dt, sliding_at(1e-3, t))
        .expect("in contact");
    let kn = 2.0 / 3.0;
    assert!((c.k_n - kn).abs() < 1e-15 && (c.k_t - 0.4 * kn).abs() < 1e-15);
    assert!((c.f_n - kn * overlap).abs() < 1e-14, "f_n = {}", c.f_n);
    assert!((c.normal - dir).norm() < 1e-15 && (c.tangent - t).norm() < 1e-15);
    assert!((c.arm_a - (ra - overlap / 2.0)).abs() < 1e-15);
    assert!((c.arm_b - (rb - overlap / 2.0)).abs() < 1e-15);
    // Stick: one increment −k_t·v_t·dt, added to the carried force.
    let inc = -c.k_t * 1e-3 * dt;
    assert!((c.f_t - inc).abs() < 1e-18, "f_t = {}", c.f_t);
    let c2 = law
        .disc_disc(ra, rb, branch, c.f_t, dt, sliding_at(1e-3, t))
        .unwrap();
    assert!((c2.f_t - 2.0 * inc).abs() < 1e-18);
    let f = c.force();
    assert!((f - (dir * c.f_n + t * c.f_t)).norm() < 1e-18);
}

#[test]
fn the_law_caps_the_tangential_force_at_coulomb_and_unloads_elastically() {
    let (ra, rb, overlap, dt, mu) = (1.0, 1.0, 0.02, 0.05, 0.3);
    let branch = Vec2::new(ra + rb - overlap, 0.0);
    let law = coulomb(mu, 1.0);
    let t = Vec2::new(0.0, 1.0);
    let cap = mu * 1.0 * overlap; // k_n = 1
    // A trial beyond the cap either way is held at ±μ·f_n.
    for (v, sign) in [(1.0, -1.0), (-1.0, 1.0)] {
        let c = law
            .disc_disc(ra, rb, branch, 0.0, dt, sliding_at(v, t))
            .unwrap();
        assert!(
            (c.f_t - sign * cap).abs() < 1e-15,
            "v = {v}: f_t = {}",
            c.f_t
        );
    }
    // Sliding on: still at the cap.
    let c = law
        .disc_disc(ra, rb, branch, -cap, dt, sliding_at(1e-3, t))
        .unwrap();
    assert_eq!(c.f_t, -mu * c.f_n);
    assert!((c.f_t + cap).abs() < 1e-15);
    // Reversing the slip unloads the spring from the cap by k_t·|v_t|·dt,
    // it does not jump to the other side.
    let c = law
        .disc_disc(ra, rb, branch, -cap, dt, sliding_at(-1e-3, t))
        .unwrap();
    let expected = -cap + 1.0 * 1e-3 * dt;
    assert!((c.f_t - expected).abs() < 1e-15, "f_t = {}", c.f_t);
    assert!(c.f_t.abs() < cap);
    // A smaller overlap lowers the cap: a force carried above it is cut.
    let branch2 = Vec2::new(ra + rb - overlap / 2.0, 0.0);
    let c = law
        .disc_disc(ra, rb, branch2, -cap, dt, sliding_at(0.0, t))
        .unwrap();
    assert!((c.f_t + cap / 2.0).abs() < 1e-15, "f_t = {}", c.f_t);
    // Sliding suppressed: the same trial is never capped.
    let free = ContactLaw {
        friction: Friction::NoSliding,
        ..law
    };
    let c = free
        .disc_disc(ra, rb, branch, 0.0, dt, sliding_at(1.0, t))
        .unwrap();
    assert!((c.f_t + dt).abs() < 1e-15 && c.f_t.abs() > cap);
}

#[test]
fn the_law_makes_no_slip_for_a_rigid_rotation_of_the_pair() {
    // Both discs turn at ω and b is carried round a at ω·|l|: the lever
    // arms r − δ/2 sum to |l|, so the sliding velocity is zero.
    let (ra, rb, overlap, omega) = (0.5, 1.0, 0.03, 0.7);
    let d = ra + rb - overlap;
    let branch = Vec2::new(0.6, 0.8) * d;
    let law = coulomb(0.5, 1.0);
    let t = Vec2::new(0.6, 0.8).perp();
    let c = law
        .disc_disc(ra, rb, branch, 0.0, 1.0, || PairMotion {
            vrel: t * (omega * d),
            spin_a: omega,
            spin_b: omega,
        })
        .unwrap();
    assert!(c.f_t.abs() < 1e-15, "f_t = {}", c.f_t);
    // Spinning a alone slides the contact by ω·(r_a − δ/2).
    let dt = 0.01;
    let c = law
        .disc_disc(ra, rb, branch, 0.0, dt, || PairMotion {
            vrel: Vec2::ZERO,
            spin_a: omega,
            spin_b: 0.0,
        })
        .unwrap();
    let expected = c.k_t * omega * (ra - overlap / 2.0) * dt;
    assert!(expected < 0.5 * c.f_n, "below the cap");
    assert!((c.f_t - expected).abs() < 1e-14, "f_t = {}", c.f_t);
}

#[test]
fn the_law_opens_a_separated_pair_without_reading_velocities() {
    let law = coulomb(0.5, 1.0);
    let read = Cell::new(0);
    let motion = || {
        read.set(read.get() + 1);
        PairMotion {
            vrel: Vec2::new(0.0, 1.0),
            spin_a: 0.0,
            spin_b: 0.0,
        }
    };
    // Apart, and just touching (δ = 0): open, whatever force was carried.
    for x in [2.5, 2.0] {
        assert!(
            law.disc_disc(1.0, 1.0, Vec2::new(x, 0.0), 0.1, 0.1, motion)
                .is_none(),
            "x = {x}"
        );
    }
    assert_eq!(read.get(), 0);
    // Frictionless: in contact, no tangential force, no velocity read.
    let smooth = ContactLaw {
        friction: Friction::Frictionless,
        ..law
    };
    let c = smooth
        .disc_disc(1.0, 1.0, Vec2::new(1.9, 0.0), 0.1, 0.1, motion)
        .unwrap();
    assert_eq!((c.f_t, read.get()), (0.0, 0));
    assert!((c.f_n - 0.1).abs() < 1e-15);
    // With friction the motion is read once.
    law.disc_disc(1.0, 1.0, Vec2::new(1.9, 0.0), 0.0, 0.1, motion)
        .unwrap();
    assert_eq!(read.get(), 1);
}

// The friction coefficient, the stiffest contact and the critical time step.

#[test]
fn a_friction_coefficient_maps_its_limits_and_refuses_negative_or_nan() {
    assert_eq!(Friction::from_mu(0.0), Some(Friction::Frictionless));
    assert_eq!(Friction::from_mu(-0.0), Some(Friction::Frictionless));
    assert_eq!(Friction::from_mu(0.5), Some(Friction::Coulomb(0.5)));
    assert_eq!(Friction::from_mu(1e-300), Some(Friction::Coulomb(1e-300)));
    assert_eq!(Friction::from_mu(f64::INFINITY), Some(Friction::NoSliding));
    for bad in [-1e-300, -0.5, f64::NEG_INFINITY, f64::NAN] {
        assert_eq!(Friction::from_mu(bad), None, "μ = {bad}");
    }
    // `mu` gives the coefficient back, the limits included.
    for mu in [0.0, 0.5, f64::INFINITY] {
        assert_eq!(Friction::from_mu(mu).unwrap().mu(), mu);
    }
}

#[test]
fn the_stiffest_contact_bounds_every_pair_and_sets_the_critical_step() {
    let (r_min, r_max) = (0.2, 0.7);
    for (young, ratio) in [(3.0, 1.0), (3.0, 0.4), (0.5, 2.5)] {
        let law = ContactLaw {
            young,
            stiffness_ratio: ratio,
            friction: Friction::Coulomb(0.5),
        };
        let k_max = law.max_stiffness(r_max);
        // Reached by two discs of the largest radius (k_n = E·r), in the
        // stiffer of the normal and tangential springs.
        let two_largest = law.normal_stiffness(r_max, r_max) * ratio.max(1.0);
        assert!(
            (k_max - two_largest).abs() < 1e-15 * k_max,
            "E = {young}, k_t/k_n = {ratio}: {k_max} vs {two_largest}"
        );
        // Above every other pair of radii in [r_min, r_max], either spring.
        for i in 0..=10 {
            for j in 0..=10 {
                let ra = r_min + (r_max - r_min) * i as f64 / 10.0;
                let rb = r_min + (r_max - r_min) * j as f64 / 10.0;
                let k_n = law.normal_stiffness(ra, rb);
                assert!(k_n <= k_max * (1.0 + 1e-15) && k_n * ratio <= k_max * (1.0 + 1e-15));
            }
        }
        // sqrt(m_min/k_max), the period of the lightest disc on the
        // stiffest spring over 2π.
        let m_min = PI * r_min * r_min;
        let dt = dem_core::critical_time_step(&law, m_min, r_max);
        assert!(
            (dt * dt * k_max / m_min - 1.0).abs() < 1e-14,
            "E = {young}, k_t/k_n = {ratio}: dt = {dt}"
        );
    }
}

#[test]
fn a_contact_without_tangential_stiffness_stores_only_normal_energy() {
    // k_t/k_n = 0: the tangential spring holds nothing, and the elastic
    // energy is f_n²/(2·k_n), not 0/0.
    let mut s = unequal_pair(
        (Vec2::new(0.0, 0.0), 0.5),
        (Vec2::new(1.45, 0.0), 1.0),
        Friction::Coulomb(0.5),
        0.0,
        1e-3,
        0.0,
    );
    s.discs.vel[1] = Vec2::new(0.0, 1e-3);
    let m = Stepper::new(Execution::Serial)
        .step(&mut s, &mut OpenSpace, Request::ALL)
        .unwrap();
    let (k_n, overlap) = (2.0 * 0.5 / 1.5, 0.05);
    let want = 0.5 * k_n * overlap * overlap;
    let got = m.elastic.unwrap();
    assert!((got - want).abs() < 1e-12 * want, "{got} vs {want}");
    assert_eq!(s.contacts.ft[0], 0.0);
}
