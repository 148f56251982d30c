//! The mobilised friction of a state's contacts.

use dem_cell::mobilisation;
use dem_core::{ContactLaw, Discs, Friction, Params, State, TrackedPair, Vec2};

fn state(friction: Friction, forces: &[(f64, f64)]) -> State {
    let discs = Discs::at_rest(
        &[Vec2::new(0.0, 0.0), Vec2::new(5.0, 0.0)],
        &[1.0, 1.0],
        1.0,
    );
    let mut s = State::new(
        discs,
        Params {
            law: ContactLaw {
                young: 1.0,
                stiffness_ratio: 1.0,
                friction,
            },
            dt: 1e-3,
            damping: 0.2,
            skin: 0.1,
        },
    );
    let pairs = forces
        .iter()
        .map(|&(ft, normal_force)| TrackedPair {
            a: 0,
            b: 1,
            image: [0, 0],
            ft,
            normal_force,
        })
        .collect();
    s.contacts.set_pairs(pairs);
    s
}

#[test]
fn contacts_at_the_limit_near_it_and_open_ones() {
    let mu = 0.5;
    // At the limit (either sign), at 0.95, at 0.2, and an open pair.
    let s = state(
        Friction::Coulomb(mu),
        &[
            (0.5, 1.0),
            (-1.0, 2.0),
            (0.475, 1.0),
            (0.1, 1.0),
            (0.0, 0.0),
        ],
    );
    let m = mobilisation(&s).unwrap();
    assert_eq!(m.contacts, 4);
    assert_eq!(m.sliding_fraction, 0.5);
    assert_eq!(m.near_limit_fraction, 0.75);
    assert!((m.mean - (1.0 + 1.0 + 0.95 + 0.2) / 4.0).abs() < 1e-12);
    assert!((m.histogram.iter().sum::<f64>() - 1.0).abs() < 1e-12);
    assert_eq!(m.histogram[9], 0.75);
    assert_eq!(m.histogram[2], 0.25);
}

#[test]
fn no_finite_friction_no_mobilisation() {
    assert_eq!(
        mobilisation(&state(Friction::Frictionless, &[(0.0, 1.0)])),
        None
    );
    assert_eq!(
        mobilisation(&state(Friction::NoSliding, &[(0.3, 1.0)])),
        None
    );
    assert_eq!(
        mobilisation(&state(Friction::Coulomb(0.5), &[(0.0, 0.0)])),
        None
    );
}

#[test]
fn mobilisation_divides_by_the_cone_of_each_contact() {
    // At the limit at f_n = 1; inside the cone at f_n = 2 (0.3 of μ·f_n =
    // 1) and at f_n = 4 (0.1 of 2): one of three at the limit, an odd
    // split.
    let s = state(
        Friction::Coulomb(0.5),
        &[(0.5, 1.0), (-0.3, 2.0), (0.2, 4.0)],
    );
    let m = mobilisation(&s).unwrap();
    assert_eq!(m.contacts, 3);
    assert_eq!(m.sliding_fraction, 1.0 / 3.0);
    assert_eq!(m.near_limit_fraction, 1.0 / 3.0);
    assert!(
        (m.mean - (1.0 + 0.3 + 0.1) / 3.0).abs() < 1e-15,
        "{}",
        m.mean
    );
    assert_eq!(m.histogram[9], 1.0 / 3.0);
    assert_eq!(m.histogram[3], 1.0 / 3.0);
    assert_eq!(m.histogram[1], 1.0 / 3.0);
}
