//! The servo's judgement of its targets: the stress error is measured
//! relative to the pressure, and a stage that reports equilibrium has its
//! stress targets met within that tolerance.

mod common;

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
