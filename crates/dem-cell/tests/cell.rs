//! The periodic cell with its servo on real packings.

use dem_cell::{Assembly, Cell, CellError, Control, Servo, Stage, StopReason, Target};
use dem_core::pack::random_loose;
use dem_core::{ContactLaw, Discs, Execution, Friction, Params, Request, State, Stepper, Vec2};
use plasticity::Sym2;

use crate::common;

use common::{P0, compacted, config, isotropic};

#[test]
fn servo_reaches_targets_in_all_three_components() {
    let mut a = compacted(300, 1);
    let (sig0, _) = a.stress();
    assert!(
        (sig0.pressure() / P0 - 1.0).abs() < 2e-3,
        "compacted to p0: {sig0:?}"
    );
    // Now frictional, with a shear target.
    let target = Sym2::new(-1.1 * P0, -0.9 * P0, 0.06 * P0);
    let stage = Stage {
        friction: Friction::Coulomb(0.5),
        controls: [
            Control::Stress(Target::Fixed(target.xx)),
            Control::Stress(Target::Fixed(target.yy)),
            Control::Stress(Target::Fixed(target.xy)),
        ],
        max_steps: 200_000,
        check_interval: 100,
        unbalanced_tol: 1e-3,
        min_steps: 0,
    };
    a.servo.config.stress_tol = 1e-4;
    let out = a
        .run_stage(&mut Stepper::new(Execution::Serial), &stage, |_, _| true)
        .unwrap();
    assert!(out.converged, "{out:?}");
    let (sig, asym) = a.stress();
    for (got, want) in [
        (sig.xx, target.xx),
        (sig.yy, target.yy),
        (sig.xy, target.xy),
    ] {
        assert!((got - want).abs() < 2e-4 * P0, "{sig:?} vs {target:?}");
    }
    assert!(asym < 1e-2, "stress asymmetry {asym}");
    // The cell really sheared.
    assert!(a.strain().xy.abs() > 1e-6, "strain {:?}", a.strain());
}

#[test]
fn stress_of_a_compressed_rectangular_lattice_matches_the_hand_formula() {
    // 4×4 equal discs (r = 1) on a rectangular lattice with spacings
    // ax = 2 − δx, ay = 2 − δy: every disc touches its four neighbours.
    // k_n = E·2r²/(2r) = E = 1; each x-contact carries f = δx along x, with
    // branch ax. σxx = −(1/A)·Σ f·l = −(16·δx·ax)/(16·ax·ay) = −δx/ay.
    let (dx, dy) = (0.01, 0.004);
    let (ax, ay) = (2.0 - dx, 2.0 - dy);
    let mut centres = Vec::new();
    for j in 0..4 {
        for i in 0..4 {
            centres.push(Vec2::new(i as f64 * ax + 1.0, j as f64 * ay + 1.0));
        }
    }
    let discs = Discs::at_rest(&centres, &[1.0; 16], 1.0);
    let law = ContactLaw {
        young: 1.0,
        stiffness_ratio: 1.0,
        friction: Friction::Coulomb(0.5),
    };
    let state = State::new(
        discs,
        Params {
            law,
            dt: 0.01,
            damping: 0.0,
            skin: 0.1,
        },
    );
    let mut a = Assembly::new(
        state,
        Cell::rectangle(4.0 * ax, 4.0 * ay),
        Servo::new([Control::StrainRate(0.0); 3], config(1e-3)),
    );
    // One step measures the forces; nothing moves (the lattice is balanced).
    let m = a
        .step(&mut Stepper::new(Execution::Serial), Request::ALL)
        .unwrap();
    assert_eq!(m.n_contacts, Some(32));
    let (sig, asym) = dem_cell::love_weber(&m.moment.unwrap(), a.cell.area());
    assert!((sig.xx - (-dx / ay)).abs() < 1e-15, "σxx = {}", sig.xx);
    assert!((sig.yy - (-dy / ax)).abs() < 1e-15, "σyy = {}", sig.yy);
    assert!(sig.xy.abs() < 1e-15);
    assert!(asym < 1e-12);
    assert!(sig.xx < 0.0 && sig.yy < 0.0, "compression is negative");
    // Same from the stored contact forces.
    let (again, _) = a.stress();
    assert!((again - sig).norm() < 1e-12);
    // Fabric: half the normals along x, half along y: isotropic, a = 0.
    let s = a.summary();
    assert!(s.anisotropy.abs() < 1e-12);
    assert!((s.coordination - 4.0).abs() < 1e-12);
    assert_eq!(s.rattlers, 0);
}

#[test]
fn checkpoint_reload_continue_is_bitwise() {
    let mut a = compacted(200, 2);
    a.set_friction(Friction::Coulomb(0.577));
    a.servo.set_controls([
        Control::Stress(Target::Pressure(P0)),
        Control::StrainRate(-1e-4),
        Control::Stress(Target::Fixed(0.0)),
    ]);
    let mut s1 = Stepper::new(Execution::Serial);
    for _ in 0..500 {
        a.step(&mut s1, Request::NONE).unwrap();
    }
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("a.bin");
    a.save(&path).unwrap();
    let mut b = Assembly::load(&path).unwrap();
    assert_eq!(a, b);
    let mut s2 = Stepper::new(Execution::Serial);
    for _ in 0..1500 {
        a.step(&mut s1, Request::NONE).unwrap();
        b.step(&mut s2, Request::NONE).unwrap();
    }
    let enc = |x: &Assembly| bincode::encode_to_vec(x, bincode::config::standard()).unwrap();
    assert!(enc(&a) == enc(&b), "reloaded run diverged");
}

#[test]
fn cell_refuses_to_shrink_below_twice_the_largest_disc() {
    let p = random_loose(6, 1.0, 1.0, 0.3, 3).unwrap();
    let discs = Discs::at_rest(&p.centres, &p.radii, 1.0);
    let law = ContactLaw {
        young: 1.0,
        stiffness_ratio: 1.0,
        friction: Friction::Frictionless,
    };
    let state = State::new(
        discs,
        Params {
            law,
            dt: 0.05,
            damping: 0.2,
            skin: 0.1,
        },
    );
    // A pressure far beyond what six discs can carry without collapsing.
    let mut a = Assembly::new(
        state,
        Cell::rectangle(p.side, p.side),
        Servo::new(isotropic(50.0), config(5e-2)),
    );
    let stage = Stage {
        friction: Friction::Frictionless,
        controls: isotropic(50.0),
        max_steps: 100_000,
        check_interval: 100,
        unbalanced_tol: 1e-6,
        min_steps: 0,
    };
    let err = a
        .run_stage(&mut Stepper::new(Execution::Serial), &stage, |_, _| true)
        .unwrap_err();
    assert!(matches!(err, CellError::CellTooSmall { .. }), "{err}");
    assert!(err.to_string().contains("twice the largest disc"), "{err}");
}

#[test]
fn a_stage_that_misses_equilibrium_says_so() {
    let mut a = compacted(100, 4);
    let stage = Stage {
        friction: Friction::Coulomb(0.5),
        controls: [
            Control::Stress(Target::Pressure(P0)),
            Control::StrainRate(-1e-3),
            Control::Stress(Target::Fixed(0.0)),
        ],
        max_steps: 300,
        check_interval: 100,
        unbalanced_tol: 1e-12,
        min_steps: 0,
    };
    let out = a
        .run_stage(&mut Stepper::new(Execution::Serial), &stage, |_, _| true)
        .unwrap();
    assert_eq!(out.reason, StopReason::StepCap);
    assert!(!out.converged);
}
