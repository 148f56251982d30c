//! Measurements of a state against hand-made and analytic cases: the affine
//! stiffness of the contact network, the affine stress response of a
//! packing, fabric, coordination and rattlers.

use crate::common;

use dem_cell::{Assembly, Cell, Control, Servo, affine_stiffness, love_weber};
use dem_core::{
    ContactLaw, Discs, Execution, Friction, Mat2, Params, Request, State, Stepper, Vec2,
};
use nalgebra::{Matrix3, Vector3};
use plasticity::Sym2;
use std::f64::consts::PI;

/// Discs at `centres` (radii `radii`, E = 1) in a fixed cell, so heavy that
/// forces do not move them, after one step at rest so that every
/// overlapping pair carries its force.
fn at_rest(
    centres: &[Vec2],
    radii: &[f64],
    cell: Cell,
    friction: Friction,
    ratio: f64,
) -> Assembly {
    let discs = Discs::at_rest(centres, radii, 1e30);
    let law = ContactLaw {
        young: 1.0,
        stiffness_ratio: ratio,
        friction,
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
        cell,
        Servo::new([Control::StrainRate(0.0); 3], common::config(1e-3)),
    );
    a.step(&mut Stepper::new(Execution::Serial), Request::NONE)
        .unwrap();
    a
}

/// 4×4 discs of radius 1 on a rectangular lattice of spacings `2 − dx` and
/// `2 − dy`: every disc touches its four neighbours.
fn lattice(dx: f64, dy: f64, friction: Friction, ratio: f64) -> Assembly {
    let (ax, ay) = (2.0 - dx, 2.0 - dy);
    let mut centres = Vec::new();
    for j in 0..4 {
        for i in 0..4 {
            centres.push(Vec2::new(i as f64 * ax + 1.0, j as f64 * ay + 1.0));
        }
    }
    at_rest(
        &centres,
        &[1.0; 16],
        Cell::rectangle(4.0 * ax, 4.0 * ay),
        friction,
        ratio,
    )
}

#[test]
fn affine_stiffness_of_a_rectangular_lattice_matches_the_hand_formula() {
    // 16 contacts along x (branch ax, n = x̂, t = ŷ) and 16 along y (branch
    // ay, n = ŷ, t = −x̂), k_n = E·2r²/(2r) = 1, k_t = ratio·k_n, A = 16·ax·ay.
    // In Mandel form N = n⊗n is e1 or e2, and T = sym(t⊗n) is ±e3/√2, so
    // K = (1/A)·Σ|l|²(k_n N⊗N + k_t T⊗T) is diagonal:
    // K11 = ax/ay, K22 = ay/ax, K33 = k_t·(ax² + ay²)/(2·ax·ay).
    let (dx, dy, ratio) = (0.01, 0.004, 0.6);
    let (ax, ay) = (2.0 - dx, 2.0 - dy);
    let a = lattice(dx, dy, Friction::Coulomb(0.5), ratio);
    assert_eq!(a.state.contacts.n_active(), 32);
    let k = affine_stiffness(&a.state, &a.cell.h);
    let want = Matrix3::from_diagonal(&Vector3::new(
        ax / ay,
        ay / ax,
        ratio * (ax * ax + ay * ay) / (2.0 * ax * ay),
    ));
    assert!((k - want).norm() < 1e-14, "{k} vs {want}");
    // A frictionless network resists no tangential motion: no shear stiffness.
    let a = lattice(dx, dy, Friction::Frictionless, ratio);
    let k = affine_stiffness(&a.state, &a.cell.h);
    assert!(
        (k - Matrix3::from_diagonal(&Vector3::new(ax / ay, ay / ax, 0.0))).norm() < 1e-14,
        "{k}"
    );
}

#[test]
fn a_packing_strained_affinely_without_sliding_gives_the_affine_stress() {
    // Discs held to the homogeneous flow (so heavy that forces do not move
    // them) follow a strain increment dε exactly: every contact's normal
    // spring shortens by |l|·n·dε·n and its tangential spring is carried by
    // the affine velocity difference L·l, by |l|·t·dε·n. The stress then
    // changes by K·dε with K the affine stiffness, up to the geometric
    // terms of the forces already there (area change, turning normals,
    // longer branches), each of order |σ|·|dε|.
    let mut a = common::compacted(300, 5);
    a.set_friction(Friction::NoSliding);
    for i in 0..a.state.discs.len() {
        a.state.discs.mass[i] = 1e30;
        a.state.discs.inertia[i] = 1e30;
        a.state.discs.vel[i] = Vec2::ZERO;
        a.state.discs.spin[i] = 0.0;
    }
    a.cell.l = Mat2::ZERO;
    let mut stepper = Stepper::new(Execution::Serial);
    let moment = |a: &mut Assembly, stepper: &mut Stepper| {
        let m = a
            .step(
                stepper,
                Request {
                    moment: true,
                    ..Request::NONE
                },
            )
            .unwrap();
        love_weber(&m.moment.unwrap(), a.cell.area()).0
    };
    // The stress of the state as it is, with the strain rates off.
    a.servo.set_controls([Control::StrainRate(0.0); 3]);
    let sigma0 = moment(&mut a, &mut stepper);
    let k = affine_stiffness(&a.state, &a.cell.h);
    a.reset_reference();
    let steps = 200;
    let total = Sym2::new(2e-5, -1e-5, 1.5e-5);
    let rate = total * (1.0 / (steps as f64 * a.state.params.dt));
    a.servo
        .set_controls([rate.xx, rate.yy, rate.xy].map(Control::StrainRate));
    for _ in 0..steps {
        a.step(&mut stepper, Request::NONE).unwrap();
    }
    let deps = a.strain();
    // The forces of the next step belong to the strained positions.
    a.servo.set_controls([Control::StrainRate(0.0); 3]);
    let dsigma = moment(&mut a, &mut stepper) - sigma0;
    let affine = Sym2::from(plasticity::Mandel::from(k * Vector3::from(deps.mandel())));
    // Measured: the miss is 1.05·|σ|·|dε| here.
    let geometric = 3.0 * sigma0.norm() * deps.norm();
    let miss = (dsigma - affine).norm();
    assert!(
        miss < geometric,
        "dσ {dsigma:?}, K·dε {affine:?}: miss {miss:e} > {geometric:e}"
    );
    // The geometric allowance is a small fraction of the response, and the
    // tangential springs carry a good part of it (without the affine
    // velocity term they would not load at all).
    let tangential_part = {
        let mut kt = k;
        let normal_only = {
            let mut b = a.clone();
            b.set_friction(Friction::Frictionless);
            affine_stiffness(&b.state, &b.cell.h)
        };
        kt -= normal_only;
        Sym2::from(plasticity::Mandel::from(kt * Vector3::from(deps.mandel()))).norm()
    };
    assert!(
        geometric < 0.05 * affine.norm(),
        "{geometric:e} vs {:e}",
        affine.norm()
    );
    assert!(
        tangential_part > 10.0 * geometric,
        "{tangential_part:e} vs {geometric:e}"
    );
}

#[test]
fn fabric_coordination_and_rattlers_of_a_hand_made_cluster() {
    // A triangle of touching discs (D0, D1, D2), a tail of two hanging
    // below D0 (D3 then D4), and a loose disc D5:
    //     D2
    //   D0  D1
    //   D3
    //   D4            D5
    // Contacts: D0–D1 along x, D0–D2 at 60°, D1–D2 at 120°, D0–D3 and
    // D3–D4 along −y. Rattler removal peels D4 (one contact), which leaves
    // D3 with one, so D3 goes too; D5 has none. The triangle stays.
    let d = 2.0 - 0.01;
    let o = Vec2::new(5.0, 8.0);
    let centres = [
        o,
        o + Vec2::new(d, 0.0),
        o + Vec2::new(0.5 * d, 0.5 * 3f64.sqrt() * d),
        o + Vec2::new(0.0, -d),
        o + Vec2::new(0.0, -2.0 * d),
        Vec2::new(15.0, 15.0),
    ];
    let a = at_rest(
        &centres,
        &[1.0; 6],
        Cell::rectangle(20.0, 20.0),
        Friction::Coulomb(0.5),
        1.0,
    );
    let s = a.summary();
    assert_eq!(s.n_contacts, 5);
    assert!(
        (s.coordination - 10.0 / 6.0).abs() < 1e-15,
        "{}",
        s.coordination
    );
    assert_eq!(s.rattlers, 3);
    assert!(
        (s.coordination_no_rattlers - 2.0).abs() < 1e-15,
        "{}",
        s.coordination_no_rattlers
    );
    // Φ = (1/5)·Σ n⊗n: xx = (1 + ¼ + ¼)/5, yy = (¾ + ¾ + 1 + 1)/5, and the
    // two oblique contacts cancel in xy.
    let [xx, yy, xy] = s.fabric[..] else {
        panic!("three fabric components in the plane")
    };
    assert!(
        (xx - 0.3).abs() < 1e-12 && (yy - 0.7).abs() < 1e-12 && xy.abs() < 1e-12,
        "{:?}",
        s.fabric
    );
    assert!(
        (s.anisotropy - 0.8).abs() < 1e-12,
        "a = 2(Φ1 − Φ2) = {}",
        s.anisotropy
    );
    assert!(
        (s.fabric_angle.unwrap() - PI / 2.0).abs() < 1e-12,
        "major axis along y: {:?}",
        s.fabric_angle
    );
    assert!((s.porosity - (1.0 - 6.0 * PI / 400.0)).abs() < 1e-15);
}

#[test]
fn fabric_of_an_oblique_pair_and_of_states_without_contacts() {
    // Two touching discs along 30° and a loose third: one contact, whose
    // normal n = (cos 30°, sin 30°) makes Φ = n⊗n = (¾, ¼, √3/4), with
    // principal values 1 and 0 (a = 2) and its major axis at 30°. Both
    // discs of the pair have one contact: all three are rattlers.
    let d = 2.0 - 0.01;
    let (s30, c30) = (PI / 6.0).sin_cos();
    let o = Vec2::new(5.0, 5.0);
    let a = at_rest(
        &[o, o + Vec2::new(c30 * d, s30 * d), Vec2::new(15.0, 15.0)],
        &[1.0; 3],
        Cell::rectangle(20.0, 20.0),
        Friction::Coulomb(0.5),
        1.0,
    );
    let s = a.summary();
    assert_eq!(s.n_contacts, 1);
    let [xx, yy, xy] = s.fabric[..] else {
        panic!("three fabric components in the plane")
    };
    for (got, want) in [(xx, 0.75), (yy, 0.25), (xy, 3f64.sqrt() / 4.0)] {
        assert!((got - want).abs() < 1e-15, "{:?}", s.fabric);
    }
    assert!((s.anisotropy - 2.0).abs() < 1e-12, "{}", s.anisotropy);
    assert!(
        (s.fabric_angle.unwrap() - PI / 6.0).abs() < 1e-12,
        "{:?}",
        s.fabric_angle
    );
    assert!((s.coordination - 2.0 / 3.0).abs() < 1e-15);
    assert_eq!(s.rattlers, 3);
    assert_eq!(s.coordination_no_rattlers, 0.0);
    // No contact at all: a zero fabric, not 0/0.
    let apart = at_rest(
        &[Vec2::new(2.0, 2.0), Vec2::new(12.0, 12.0)],
        &[1.0; 2],
        Cell::rectangle(20.0, 20.0),
        Friction::Coulomb(0.5),
        1.0,
    );
    let s = apart.summary();
    assert_eq!((s.n_contacts, s.rattlers), (0, 2));
    assert_eq!(s.fabric, [0.0; 3]);
    assert_eq!(
        (s.anisotropy, s.coordination, s.coordination_no_rattlers),
        (0.0, 0.0, 0.0)
    );
    // No disc at all.
    let empty = dem_cell::summary(&State::new(Discs::new(), apart.state.params), &apart.cell.h);
    assert_eq!((empty.n_contacts, empty.rattlers), (0, 0));
    assert_eq!(
        (empty.coordination, empty.coordination_no_rattlers),
        (0.0, 0.0)
    );
}

#[test]
fn the_love_weber_stress_and_its_asymmetry_by_hand() {
    // M = Σ f⊗l = [[4, 1], [3, 2]] over an area of 2: σ = −M/2, its
    // symmetric part (−2, −1, −1) of norm √(4 + 1 + 2) = √7, and the
    // asymmetry |σxy − σyx|/(2|σ|) = |−½ + 3/2|/(2√7) = 1/(2√7).
    let (sym, asym) = love_weber(&Mat2::new(4.0, 1.0, 3.0, 2.0), 2.0);
    assert_eq!(sym, Sym2::new(-2.0, -1.0, -1.0));
    assert!((asym - 1.0 / (2.0 * 7f64.sqrt())).abs() < 1e-15, "{asym}");
    // The sign of the skew part does not matter; a zero moment has none.
    let (_, flipped) = love_weber(&Mat2::new(4.0, 3.0, 1.0, 2.0), 2.0);
    assert_eq!(flipped, asym);
    assert_eq!(
        love_weber(&Mat2::ZERO, 2.0),
        (Sym2::new(0.0, 0.0, 0.0), 0.0)
    );
}
