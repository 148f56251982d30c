//! Spheres in a triply periodic cell (`SphereAssembly`): the servo of six
//! components reaches mixed targets; a frictionless isotropic compaction
//! reaches its pressure with the porosity, coordination and isotropic
//! fabric of a random close packing; the affine stiffness of a cubic
//! lattice is the hand formula; a checkpoint resumes bit for bit and is
//! refused as a disc assembly.

use crate::common::config;
use dem_cell::{
    Assembly, Cell, Control, Servo, SphereAssembly, Stage, Target, Tensor, affine_stiffness,
};
use dem_core::pack::loose;
use dem_core::{
    ContactLaw, Execution, Friction, Mat3, Params, Request, Spheres, State, Stepper, Three, Vec3,
};
use nalgebra::{SMatrix, SVector};
use plasticity::Sym3;

/// `p0/E = 2.5e-3`: the stiffness number κ = k̄/(p0·d̄) = 200 of the study.
const P0: f64 = 2.5e-3;

fn isotropic(p: f64) -> [Control; 6] {
    let s = |v| Control::Stress(Target::Fixed(v));
    [s(-p), s(-p), s(-p), s(0.0), s(0.0), s(0.0)]
}

#[test]
fn the_servo_reaches_mixed_targets_in_six_components_on_a_linear_material() {
    // A linear "material" σ = K·ε on Mandel vectors, K symmetric positive.
    let k = SMatrix::<f64, 6, 6>::from_fn(|i, j| {
        if i == j {
            3.0 + i as f64
        } else {
            0.3 / (1.0 + (i + j) as f64)
        }
    });
    let mut controls = isotropic(0.5);
    controls[1] = Control::StrainRate(-1e-3);
    controls[4] = Control::Stress(Target::Fixed(0.05));
    let mut servo = Servo::new(controls, config(1.0));
    servo.set_stiffness(&(k * 0.5), 0);
    let mut eps = SVector::<f64, 6>::zeros();
    let dt = 0.01;
    for step in 0..20_000 {
        let sigma: Sym3 = Tensor::from_mandel(&(k * eps));
        let d = servo.update(step, Some((sigma, 0.0)), dt);
        assert!((d.yy + 1e-3).abs() < 1e-15, "the prescribed rate is kept");
        eps += d.to_mandel() * dt;
    }
    let sigma: Sym3 = Tensor::from_mandel(&(k * eps));
    for (got, want) in [
        (sigma.xx, -0.5),
        (sigma.zz, -0.5),
        (sigma.yz, 0.0),
        (sigma.xz, 0.05),
        (sigma.xy, 0.0),
    ] {
        assert!((got - want).abs() < 1e-3 * 0.5, "{sigma:?}");
    }
}

/// A frictionless isotropic compaction of `n` spheres (radii in
/// [0.4, 0.6]) to `P0`.
fn compacted(n: usize, seed: u64) -> SphereAssembly {
    let p = loose::<Three>(n, 0.4, 0.6, 0.3, seed).unwrap();
    let spheres = Spheres::at_rest(&p.centres, &p.radii, 1.0);
    let law = ContactLaw {
        young: 1.0,
        stiffness_ratio: 1.0,
        friction: Friction::Frictionless,
    };
    let dt = 0.15 * dem_core::critical_time_step(&law, spheres.min_mass(), spheres.max_radius());
    let state = State::new(
        spheres,
        Params {
            law,
            dt,
            damping: 0.2,
            skin: 0.05,
        },
    );
    let mut a = Assembly::new(
        state,
        Cell::at_rest(Mat3::diag(p.side, p.side, p.side)),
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
    assert!(out.converged, "compaction did not converge: {out}");
    a
}

#[test]
fn a_frictionless_sphere_compaction_is_a_random_close_packing_at_its_pressure() {
    let a = compacted(600, 1);
    let (sigma, asym) = a.stress();
    assert!((sigma.pressure() / P0 - 1.0).abs() < 2e-3, "{sigma:?}");
    assert!(sigma.q() < 1e-2 * P0, "deviator {}", sigma.q());
    assert!(asym < 1e-6, "asymmetry {asym}");
    let s = a.summary();
    // Frictionless spheres jam at about 0.64 solid fraction with six
    // contacts per sphere of the network (isostatic), isotropically; at
    // this pressure (overlaps about 0.4 % of the diameter) the network is
    // squeezed somewhat above isostatic.
    assert!(
        (0.34..0.38).contains(&s.porosity),
        "porosity {}",
        s.porosity
    );
    assert!(
        (5.9..7.2).contains(&s.coordination_no_rattlers),
        "coordination {}",
        s.coordination_no_rattlers
    );
    assert!(s.anisotropy < 0.15, "anisotropy {}", s.anisotropy);
    let trace: f64 = s.fabric[..3].iter().sum();
    assert!((trace - 1.0).abs() < 1e-12, "tr Φ = {trace}");
    let principal = s.fabric_principal.expect("principal values in space");
    assert!(principal[0] >= principal[1] && principal[1] >= principal[2]);
    assert!((principal.iter().sum::<f64>() - 1.0).abs() < 1e-12);
    assert_eq!(s.fabric_angle, None);
}

#[test]
fn a_sphere_assembly_resumes_from_its_checkpoint_and_is_not_a_disc_assembly() {
    let mut a = compacted(300, 2);
    a.set_friction(Friction::Coulomb(0.5));
    // Shear at constant volume for a while, then save.
    let shear = [
        Control::StrainRate(0.0),
        Control::StrainRate(0.0),
        Control::StrainRate(0.0),
        Control::StrainRate(2e-6),
        Control::StrainRate(0.0),
        Control::StrainRate(-1e-6),
    ];
    a.servo.set_controls(shear);
    a.reset_reference();
    let mut stepper = Stepper::new(Execution::Serial);
    for _ in 0..300 {
        a.step(&mut stepper, Request::NONE).unwrap();
    }
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("spheres.bin");
    a.save(&path).unwrap();
    let mut b = SphereAssembly::open(&path).unwrap();
    assert_eq!(a, b);
    let mut fresh = Stepper::new(Execution::Parallel);
    for _ in 0..300 {
        a.step(&mut stepper, Request::NONE).unwrap();
        b.step(&mut fresh, Request::NONE).unwrap();
    }
    assert_eq!(a, b, "continuing after a reload differs");
    let err = Assembly::load(&path).unwrap_err().to_string();
    assert!(err.contains("noncoax/assembly3d"), "{err}");
    let strain = a.strain();
    assert!(
        (strain.yz - 600.0 * a.state.params.dt * 2e-6).abs() < 1e-9,
        "{strain:?}"
    );
}

#[test]
fn the_affine_stiffness_of_a_cubic_lattice_is_the_hand_formula() {
    // Equal spheres (radius 1) on a simple cubic lattice of spacing 1.98:
    // three contacts per sphere along x, y and z. For a contact along x,
    // |l|²·k_n·N⊗N puts k_n·|l|² on (xx, xx), and each tangent t = y, z
    // puts k_t·|l|²/2 on the shear of the xy or xz plane (Mandel
    // √2·sym(t⊗n) has the entry 1/√2).
    let (m, a) = (3, 1.98);
    let mut centres = Vec::new();
    for i in 0..m {
        for j in 0..m {
            for k in 0..m {
                centres.push(Vec3::new(i as f64 * a, j as f64 * a, k as f64 * a));
            }
        }
    }
    let radii = vec![1.0; centres.len()];
    let ratio = 0.7;
    let mut state = State::<Three>::new(
        Spheres::at_rest(&centres, &radii, 1.0),
        Params {
            law: ContactLaw {
                young: 2.0,
                stiffness_ratio: ratio,
                friction: Friction::Coulomb(0.5),
            },
            dt: 1e-3,
            damping: 0.0,
            skin: 0.01,
        },
    );
    let side = m as f64 * a;
    let mut space = dem_core::Lattice {
        h: Mat3::diag(side, side, side),
        l: Mat3::ZERO,
    };
    Stepper::new(Execution::Serial)
        .step(&mut state, &mut space, Request::NONE)
        .unwrap();
    assert_eq!(state.contacts.n_active(), 3 * centres.len());
    let k = affine_stiffness(&state, &space.h);
    let (kn, volume) = (2.0, side * side * side);
    let per = centres.len() as f64 * kn * a * a / volume;
    for i in 0..3 {
        assert!((k[(i, i)] / per - 1.0).abs() < 1e-12, "{k}");
        // Each shear plane has two contact directions, each with one
        // tangent in it: 2 × k_t·|l|²/2.
        assert!(
            (k[(i + 3, i + 3)] / (per * ratio) - 1.0).abs() < 1e-12,
            "{k}"
        );
    }
    for i in 0..6 {
        for j in 0..6 {
            if i != j {
                assert!(k[(i, j)].abs() < 1e-12 * per, "{k}");
            }
        }
    }
}
