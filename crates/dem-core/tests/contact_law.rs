//! The contact law (`docs/physics.md`) against analytic two-disc cases.

mod common;

use common::{make_kinematic, pair};
use dem_core::{Execution, Friction, OpenSpace, Request, Stepper, Vec2};
use std::f64::consts::PI;

/// Head-on collision of two equal discs (radius 1, density 1, E = 1 so
/// `k_n = 1`), approaching at relative speed `2·v`.
fn head_on(damping: f64, dt_fraction: f64) -> (f64, f64, f64) {
    let m = PI; // ρπr²
    let dt = dt_fraction * (m / 1.0).sqrt();
    let mut s = pair(
        Vec2::new(0.0, 0.0),
        Vec2::new(2.0 + 1e-3, 0.0),
        Friction::Coulomb(0.5),
        dt,
        damping,
    );
    let v = 1e-3;
    s.discs.vel[0] = Vec2::new(v, 0.0);
    s.discs.vel[1] = Vec2::new(-v, 0.0);
    let mut stepper = Stepper::new(Execution::Serial);
    let (mut first, mut last) = (None, None);
    for n in 0..20_000 {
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
    // Separation speed over approach speed.
    let v_out = s.discs.vel[1].x - s.discs.vel[0].x;
    (duration, v_out / (2.0 * v), dt)
}

#[test]
fn head_on_undamped_duration_and_restitution() {
    let (duration, e, dt) = head_on(0.0, 0.01);
    // m_eff = m/2, k_n = E·2r1r2/(r1+r2) = 1.
    let expect = PI * (PI / 2.0_f64).sqrt();
    assert!(
        (duration - expect).abs() < 2.0 * dt,
        "duration {duration}, expected {expect} (dt {dt})"
    );
    // Separation speed equals approach speed: restitution 1.
    assert!((e - 1.0).abs() < 1e-3, "restitution {e}");
}

#[test]
fn head_on_damped_loses_energy() {
    let (_, restitution, _) = head_on(0.2, 0.01);
    assert!(
        restitution < 0.95 && restitution > 0.0,
        "damped restitution {restitution}"
    );
}

/// Press two discs together, then shear b past a slowly along the tangent;
/// returns the history of (tangential displacement, f_t, f_n).
fn shear_pair(friction: Friction) -> Vec<(f64, f64, f64)> {
    let overlap = 0.01;
    let dt = 0.01;
    let mut s = pair(
        Vec2::new(0.0, 0.0),
        Vec2::new(2.0 - overlap, 0.0),
        friction,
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
        s.discs.pos[1].x = 2.0 - overlap;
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
