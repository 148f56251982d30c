//! The servo's judgement of its targets: the stress error is measured
//! relative to the pressure, and a stage that reports equilibrium has its
//! stress targets met within that tolerance.

use crate::common;

use common::{P0, compacted, config};
use dem_cell::{Control, Servo, ServoStatus, Stage, StopReason, Target};
use dem_core::{Execution, Friction, Stepper};
use plasticity::Sym2;

fn fixed(v: f64) -> Control {
    Control::Stress(Target::Fixed(v))
}

#[test]
fn the_stress_error_is_relative_to_the_pressure() {
    let dt = 0.01;
    // p = 1.1·p0; errors 0, 0.2·p0 and 0.01·p0: relative error 0.2/1.1.
    let sigma = Sym2::new(-P0, -1.2 * P0, 0.01 * P0);
    let want = 0.2 / 1.1;
    for (tol, status) in [
        (0.18, ServoStatus::Converging),
        (0.19, ServoStatus::Reached),
    ] {
        let mut cfg = config(1e-3);
        cfg.stress_tol = tol;
        let mut servo = Servo::new([fixed(-P0), fixed(-P0), fixed(0.0)], cfg);
        servo.update(0, Some((sigma, 0.0)), dt);
        assert!(
            (servo.error() - want).abs() < 1e-12,
            "error {} vs |τ − σ|/p = {want}",
            servo.error()
        );
        assert_eq!(servo.status(), status, "tolerance {tol}");
    }
    // A prescribed component does not count, however far its stress is.
    let mut servo = Servo::new(
        [fixed(-P0), Control::StrainRate(-1e-4), fixed(0.0)],
        config(1e-3),
    );
    servo.update(0, Some((sigma, 0.0)), dt);
    assert!(
        (servo.error() - 0.01 / 1.1).abs() < 1e-12,
        "{}",
        servo.error()
    );
    // With no stress yet (a packing without contacts), the scale is half the
    // normal targets: an error of p0 against a scale of p0/2.
    let mut servo = Servo::new([fixed(-P0), fixed(-P0), fixed(0.0)], config(1e-3));
    servo.update(0, Some((Sym2::ZERO, 0.0)), dt);
    assert!((servo.error() - 2.0).abs() < 1e-12, "{}", servo.error());
    // A moving target: the error is from where the target is now, the scale
    // from where it settles (p0 from −p0 to −2·p0: half of 2·p0).
    let ramp = Control::Stress(Target::Ramp {
        from: -P0,
        to: -2.0 * P0,
        start: 0,
        steps: 100,
    });
    let mut servo = Servo::new([ramp, ramp, fixed(0.0)], config(1e-3));
    servo.update(50, Some((Sym2::isotropic(-P0), 0.0)), dt);
    assert!((servo.error() - 0.5).abs() < 1e-12, "{}", servo.error());
}

#[test]
fn a_stage_that_reports_equilibrium_has_met_its_stress_targets() {
    // The unbalanced-force tolerance is set so loose that the stress
    // criterion alone decides when the stage ends.
    let mut a = compacted(300, 6);
    // A low rate cap, so that the target is some checks away.
    a.servo.config.max_rate = 1e-4;
    let target = Sym2::new(-1.1 * P0, -0.9 * P0, 0.05 * P0);
    let tol = a.servo.config.stress_tol;
    let stage = Stage {
        friction: Friction::Coulomb(0.5),
        controls: [fixed(target.xx), fixed(target.yy), fixed(target.xy)],
        max_steps: 200_000,
        check_interval: 10,
        unbalanced_tol: 1.0,
        min_steps: 0,
    };
    let out = a
        .run_stage(&mut Stepper::new(Execution::Serial), &stage, |_, _| true)
        .unwrap();
    assert_eq!(out.reason, StopReason::Equilibrium, "{out:?}");
    // It had a long way to go (an error of 0.1·p, a hundred tolerances),
    // and was not declared on target at the first checks.
    assert!(out.steps > 5 * stage.check_interval, "{out:?}");
    let sigma = a.servo.stress().unwrap();
    let p = sigma.pressure();
    let errors = [
        target.xx - sigma.xx,
        target.yy - sigma.yy,
        target.xy - sigma.xy,
    ];
    for e in errors {
        assert!(
            e.abs() <= tol * p,
            "{sigma:?} vs {target:?}: error {e:e} > {tol}·p"
        );
    }
    let rel = errors.iter().map(|e| e.abs() / p).fold(0.0, f64::max);
    assert!(
        (out.stress_error - rel).abs() < 1e-12,
        "reported {} vs {rel}",
        out.stress_error
    );
}

#[test]
fn a_ramp_holds_its_start_until_it_starts_and_a_zero_ramp_is_a_step() {
    let ramp = |steps| Target::Ramp {
        from: 1.0,
        to: 3.0,
        start: 10,
        steps,
    };
    let s = Sym2::ZERO;
    for step in [0, 5, 9, 10] {
        assert_eq!(ramp(4).value(step, 0, &s), 1.0, "step {step}");
    }
    assert_eq!(ramp(4).value(11, 0, &s), 1.5);
    assert_eq!(ramp(4).value(14, 0, &s), 3.0);
    // No ramp: the old value before the start, the new one from it.
    assert_eq!(ramp(0).value(9, 0, &s), 1.0);
    assert_eq!(ramp(0).value(10, 0, &s), 3.0);
    assert_eq!(ramp(4).final_value(0, &s), 3.0);
}

#[test]
fn the_stress_is_measured_only_for_stress_control() {
    let rates = Servo::new([Control::StrainRate(1e-4); 3], config(1e-3));
    assert!(!rates.needs_stress());
    let mixed = Servo::new(
        [
            Control::StrainRate(1e-4),
            fixed(-P0),
            Control::StrainRate(0.0),
        ],
        config(1e-3),
    );
    assert!(mixed.needs_stress());
}

#[test]
fn the_stiffness_estimate_is_refreshed_every_interval() {
    let mut servo = Servo::new([fixed(-P0); 3], config(1e-3));
    let interval = servo.config.stiffness_interval;
    assert!(servo.stiffness_due(0), "due before the first estimate");
    servo.set_stiffness(&nalgebra::Matrix3::identity(), 100);
    for step in [100, 101, 100 + interval - 1] {
        assert!(!servo.stiffness_due(step), "step {step}");
    }
    assert!(servo.stiffness_due(100 + interval));
    assert!(servo.stiffness_due(100 + 3 * interval));
}

#[test]
fn the_measured_asymmetry_is_kept() {
    let mut servo = Servo::new([fixed(-P0); 3], config(1e-3));
    servo.update(0, Some((Sym2::isotropic(-P0), 0.25)), 0.01);
    assert_eq!(servo.asymmetry(), 0.25);
}

#[test]
fn a_shear_target_does_not_set_the_scale_of_the_error() {
    // The error is relative to the pressure (or half the normal targets);
    // a shear target four times the pressure leaves an error of 4.
    let mut servo = Servo::new([fixed(-P0), fixed(-P0), fixed(4.0 * P0)], config(1e-3));
    servo.update(0, Some((Sym2::isotropic(-P0), 0.0)), 0.01);
    assert!((servo.error() - 4.0).abs() < 1e-12, "{}", servo.error());
}

/// A linear elastic "material" `σ = K·ε` (Mandel form) under the servo.
fn linear_material(servo: &mut Servo, steps: u64, mut each: impl FnMut(u64, &Servo)) {
    let k = nalgebra::Matrix3::new(3.0, 1.0, 0.2, 1.0, 2.0, -0.1, 0.2, -0.1, 1.5) * 0.1;
    servo.set_stiffness(&(k * 0.5), 0);
    let mut eps = nalgebra::Vector3::zeros();
    let dt = 0.01;
    for step in 0..steps {
        let sigma = Sym2::from(plasticity::Mandel::from(k * eps));
        let d = servo.update(step, Some((sigma, 0.0)), dt);
        eps += nalgebra::Vector3::from(d.mandel()) * dt;
        each(step, servo);
    }
}

#[test]
fn a_servo_that_keeps_closing_its_error_never_stalls() {
    // The stall window is short (50 steps); on a linear material with a
    // small gain the error falls by about 2 % every step, well over the
    // 0.1 % that counts as progress, for hundreds of steps: the servo
    // reports progress, then the target, never a stall.
    let mut cfg = config(1.0);
    cfg.gain = 0.01;
    cfg.stall_steps = 50;
    cfg.stress_tol = 1e-9;
    let mut servo = Servo::new([fixed(-P0), fixed(-1.2 * P0), fixed(0.1 * P0)], cfg);
    let mut reached = None;
    linear_material(&mut servo, 3000, |step, s| {
        assert_ne!(
            s.status(),
            ServoStatus::Stalled,
            "step {step}: error {}",
            s.error()
        );
        if s.status() == ServoStatus::Reached {
            reached.get_or_insert(step);
        }
    });
    let reached = reached.expect("on target");
    assert!(
        reached > 2 * 50,
        "reached at step {reached}, after the stall window"
    );
}

#[test]
fn a_stall_is_reported_the_step_after_the_window() {
    // A "material" that never responds: the error stays at its first
    // value, set at step 0, and the servo stalls once more than
    // `stall_steps` steps have passed without progress.
    let mut cfg = config(1e-4);
    cfg.stall_steps = 50;
    let mut servo = Servo::new([fixed(-P0), fixed(-P0), Control::StrainRate(0.0)], cfg);
    for step in 0..=51 {
        servo.update(step, Some((Sym2::ZERO, 0.0)), 0.01);
        let want = if step > 50 {
            ServoStatus::Stalled
        } else {
            ServoStatus::Converging
        };
        assert_eq!(servo.status(), want, "step {step}");
    }
}
