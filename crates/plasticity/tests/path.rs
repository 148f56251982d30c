//! Property tests of the integration of a material model along a stress
//! path: the rotation of the principal axes at constant `p` and `q` (exactly
//! out-of-plane steps, no plastic strain from a coaxial rule, the closed
//! form of the volumetric plastic strain, a rotation and its reversal), the
//! table of parameters interpolated in `η`, and the errors.

use crate::strategies;

use std::f64::consts::PI;

use plasticity::path::{EtaTable, MaterialAt, PathError, integrate, midpoint, rotation_path};
use plasticity::{
    Components, ElastoPlastic, FlowError, MaterialError, NonCoaxialRule, StressBasis, Sym2,
};
use proptest::prelude::*;
use strategies::{elastic_compliance, elasto_plastic, magnitude, noncoaxial_rule, tol};

/// `(p, q)` of a compressed state with `η` in `[0.05, 0.9]`.
fn p_and_q() -> impl Strategy<Value = (f64, f64)> {
    (magnitude(), 0.05..=0.9_f64).prop_map(|(p, eta)| (p, eta * p))
}

/// A rotation `θ0 → θ1` of up to 180° either way, in 1 to 200 steps of at
/// most 45° (a step of 90° or more is no rotation: the chord's midpoint
/// lies on the far side of the isotropic axis, or on it).
fn rotation() -> impl Strategy<Value = (f64, f64, usize)> {
    (-PI..PI, -PI..=PI, 1usize..=200).prop_map(|(t0, dt, n)| {
        let n = n.max((dt.abs() / (PI / 4.0)).ceil() as usize);
        (t0, t0 + dt, n)
    })
}

proptest! {
    #[test]
    fn rotation_steps_are_out_of_plane_in_the_frame_of_their_midpoint(
        (p, q) in p_and_q(), (t0, t1, n) in rotation()
    ) {
        let path = rotation_path(p, q, t0, t1, n);
        prop_assert_eq!(path.len(), n + 1);
        for w in path.windows(2) {
            let b = StressBasis::of(&midpoint(&w[0], &w[1])).unwrap();
            let c = b.components(&(w[1] - w[0]));
            let t = tol(w[0].norm());
            prop_assert!(c.d.abs() <= t && c.s.abs() <= t, "{c:?}");
            // Counter-clockwise rotation is dσ_q > 0.
            prop_assert!(c.q * (t1 - t0) >= 0.0);
        }
    }

    #[test]
    fn a_coaxial_rule_predicts_no_plastic_strain_on_a_rotation(
        e in elastic_compliance(), rule in noncoaxial_rule(), (p, q) in p_and_q(),
        (t0, t1, n) in rotation()
    ) {
        let coaxial = NonCoaxialRule::new(rule.k1(), 0.0, rule.n1(), rule.m1().in_plane()).unwrap();
        let model = ElastoPlastic::new(e, coaxial).unwrap();
        let points = integrate(&model, &rotation_path(p, q, t0, t1, n)).unwrap();
        let last = points.last().unwrap();
        // Zero up to the rounding of each step's in-plane components.
        let bound = tol(rule.k1() * p) * n as f64;
        prop_assert!(last.eps_plastic.norm() <= bound, "{:?}", last.eps_plastic);
    }

    #[test]
    fn the_volumetric_plastic_strain_of_a_rotation_has_its_closed_form(
        model in elasto_plastic(), (p, q) in p_and_q(), (t0, t1, n) in rotation()
    ) {
        // Each step is dσ = |dσ|·q̂ with |dσ| = 2√2·q·sin(Δθ/n); mechanism 1
        // answers K1·N̂1·<m1_q>·|dσ|, of trace √2·n1_d times that.
        let points = integrate(&model, &rotation_path(p, q, t0, t1, n)).unwrap();
        let r = model.rule();
        let chord = 2.0 * 2f64.sqrt() * q * ((t1 - t0).abs() / n as f64).sin();
        let want = 2f64.sqrt() * r.n1().d * r.k1() * r.m1().q.max(0.0) * chord * n as f64;
        let got = points.last().unwrap().eps_plastic.trace();
        prop_assert!((got - want).abs() <= tol(r.k1() * p) * n as f64, "{got} against {want}");
    }

    #[test]
    fn a_rotation_and_its_reversal_return_the_odd_strains_and_double_the_even_one(
        model in elasto_plastic(), (p, q) in p_and_q(), (t0, t1, n) in rotation()
    ) {
        let mut path = rotation_path(p, q, t0, t1, n);
        let forward = integrate(&model, &path).unwrap();
        let mut back = rotation_path(p, q, t1, t0, n);
        back.remove(0);
        path.extend(back);
        let cycle = integrate(&model, &path).unwrap();
        let (f, c) = (forward.last().unwrap(), cycle.last().unwrap());
        let scale = (model.rule().k1() + model.rule().k2() + 10.0) * p * n as f64;
        // The elastic strain and the out-of-plane plastic strain (odd in
        // dσ_q) come back; the in-plane plastic strain (even) accumulates
        // again, so its trace doubles.
        prop_assert!(c.eps_elastic.norm() <= tol(scale));
        prop_assert!((c.eps_plastic.trace() - 2.0 * f.eps_plastic.trace()).abs() <= tol(scale));
    }

    #[test]
    fn an_eta_table_returns_its_entries_and_interpolates_between_them(
        a in elasto_plastic(), b in elasto_plastic(), x0 in 0.0..0.5_f64, dx in 0.01..0.5_f64,
        t in 0.0..=1.0_f64
    ) {
        // One elastic form for both entries.
        let b = ElastoPlastic::new(*a.elastic(), *b.rule()).unwrap();
        let table = EtaTable::new(vec![(x0 + dx, b), (x0, a)]).unwrap();
        prop_assert_eq!(table.at_eta(x0).unwrap(), a);
        prop_assert_eq!(table.at_eta(x0 + dx).unwrap(), b);
        prop_assert_eq!(table.at_eta(x0 - 1.0).unwrap(), a);
        prop_assert_eq!(table.at_eta(x0 + dx + 1.0).unwrap(), b);
        // Moduli are linear in η.
        match table.at_eta(x0 + t * dx) {
            Ok(m) => {
                let k1 = a.rule().k1() + t * (b.rule().k1() - a.rule().k1());
                prop_assert!((m.rule().k1() - k1).abs() <= tol(a.rule().k1() + b.rule().k1()));
            }
            // Directions that cancel on the way have no direction.
            Err(MaterialError::Flow(FlowError::ZeroDirection { .. })) => {}
            Err(e) => prop_assert!(false, "{e}"),
        }
    }

    #[test]
    fn a_table_on_a_path_at_an_entrys_eta_is_that_entry(
        a in elasto_plastic(), b in elasto_plastic(), (t0, t1, n) in rotation(), p in magnitude()
    ) {
        let b = ElastoPlastic::new(*a.elastic(), *b.rule()).unwrap();
        let table = EtaTable::new(vec![(0.15, a), (0.4, b)]).unwrap();
        // The midpoints of a rotation at η have η·cos(Δθ/n): with steps of
        // at most 0.3 rad, a rotation at η = 0.9 stays above the last entry.
        prop_assume!((t1 - t0).abs() / n as f64 <= 0.3);
        let path = rotation_path(p, 0.9 * p, t0, t1, n);
        let with_table = integrate(&table, &path).unwrap();
        let alone = integrate(&b, &path).unwrap();
        prop_assert_eq!(with_table, alone);
    }
}

#[test]
fn bad_tables_and_paths_are_refused_with_the_entry_or_step() {
    let rule = NonCoaxialRule::new(
        1.0,
        0.5,
        Components::new(0.0, 1.0, 0.0),
        Components::new(0.0, 0.8, 0.6),
    )
    .unwrap();
    let e = plasticity::Compliance::new([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]);
    let fixed = ElastoPlastic::new(plasticity::ElasticCompliance::Fixed(e), rule).unwrap();
    let framed =
        ElastoPlastic::new(plasticity::ElasticCompliance::InStressFrame(e.rows()), rule).unwrap();
    assert_eq!(EtaTable::new(vec![]), Err(PathError::EmptyTable));
    let err = EtaTable::new(vec![(0.1, fixed), (0.2, framed)]).unwrap_err();
    assert!(matches!(err, PathError::Table { index: 1, .. }), "{err}");
    let err = EtaTable::new(vec![(0.1, fixed), (f64::NAN, fixed)]).unwrap_err();
    assert!(err.to_string().starts_with("η table entry 1"), "{err}");
    let err = EtaTable::new(vec![(0.1, fixed), (0.1, fixed)]).unwrap_err();
    assert!(err.to_string().contains("repeats"), "{err}");

    // A step whose midpoint is isotropic has no frame.
    let path = [
        Sym2::new(-1.0, -1.0, 0.1),
        Sym2::new(-0.8, -1.2, 0.0),
        Sym2::new(-1.2, -0.8, 0.0),
    ];
    match integrate(&fixed, &path) {
        Err(e @ PathError::Step { step: 1, .. }) => {
            assert!(
                e.to_string()
                    .starts_with("step 1 of the stress path (points 1 → 2)"),
                "{e}"
            );
            assert!(e.to_string().contains("isotropic"), "{e}");
        }
        other => panic!("{other:?}"),
    }
    let bad = [Sym2::new(-1.0, -1.2, 0.0), Sym2::new(f64::NAN, -1.0, 0.0)];
    assert_eq!(
        integrate(&fixed, &bad),
        Err(PathError::NonFinitePoint { index: 1 })
    );
    // A table needs a stress ratio: no compression, no η.
    let table = EtaTable::new(vec![(0.1, fixed)]).unwrap();
    assert_eq!(
        table.at(&Sym2::new(1.0, 0.5, 0.0)),
        Err(MaterialError::UndefinedStressRatio)
    );
    assert_eq!(integrate(&fixed, &[]), Ok(vec![]));
}
