//! Property tests of the flow rules: homogeneity, unloading, the
//! out-of-plane mechanism, the compliance (against the rule and against
//! finite differences), mirror symmetry for `dσ_q < 0`, objectivity, and
//! the numerical extremes (zero, nearly out-of-plane and huge or tiny
//! increments, isotropic states).

use crate::strategies;

use plasticity::{
    BasisError, Compliance, Components, FlowError, FlowRule, MultiMechanism, NonCoaxialRule,
    QBranch, StressBasis, Sym2,
};
use proptest::prelude::*;
use strategies::{
    basis_of, coaxial_stress, conditioning, increment, magnitude, mixed_rule_and_increment,
    modulus_scale, multi_mechanism, multi_modulus_scale, noncoaxial_rule, rotation, stress, tol,
    unit_components, unit_tensor, unloading_rule_and_increment,
};

/// A stress for the general rule, which does not depend on it.
fn sigma_any() -> Sym2 {
    Sym2::new(-0.8, -1.2, 0.1)
}

/// Central finite-difference Jacobian (Mandel components) of `f` at `u`.
fn fd_jacobian(f: impl Fn(&Sym2) -> Sym2, u: &Sym2, h: f64) -> Compliance {
    let mut rows = [[0.0; 3]; 3];
    for j in 0..3 {
        let mut e = [0.0; 3];
        e[j] = h;
        let du = plasticity::Mandel(e).tensor();
        let col = ((f(&(*u + du)) - f(&(*u - du))) * (0.5 / h)).mandel();
        for (i, row) in rows.iter_mut().enumerate() {
            row[j] = col.0[i];
        }
    }
    Compliance::new(rows)
}

proptest! {
    #[test]
    fn rule_is_positively_homogeneous_of_degree_one(
        rule in noncoaxial_rule(), sigma in stress(), ds in increment(), k in magnitude()
    ) {
        let e = rule.plastic_strain(&sigma, &ds).unwrap();
        let ek = rule.plastic_strain(&sigma, &(ds * k)).unwrap();
        prop_assert!((ek - e * k).norm() <= tol(modulus_scale(&rule) * ds.norm() * k));
        prop_assert_eq!(rule.plastic_strain(&sigma, &(ds * 0.0)).unwrap().norm(), 0.0);
    }

    #[test]
    fn multi_mechanism_is_positively_homogeneous_of_degree_one(
        rule in multi_mechanism(), sigma in stress(), ds in increment(), k in magnitude()
    ) {
        let e = rule.plastic_strain(&sigma, &ds).unwrap();
        let ek = rule.plastic_strain(&sigma, &(ds * k)).unwrap();
        prop_assert!((ek - e * k).norm() <= tol(multi_modulus_scale(&rule) * ds.norm() * k));
    }

    #[test]
    fn in_plane_unloading_gives_no_plastic_strain(
        rule in noncoaxial_rule(), sigma in stress(), angle in -3.2..3.2_f64, k in magnitude()
    ) {
        let b = basis_of(&sigma);
        let mut c = Components::new(angle.cos() * k, angle.sin() * k, 0.0);
        if rule.loading(&c) > 0.0 {
            c = Components::new(-c.d, -c.s, 0.0);
        }
        let ds = b.tensor(&c);
        let e = rule.plastic_strain(&sigma, &ds).unwrap();
        prop_assert!(e.is_finite());
        // Zero, up to the rounding of the increment's q̂ component.
        prop_assert!(e.norm() <= tol(modulus_scale(&rule) * k));
    }

    #[test]
    fn multi_mechanism_unloading_gives_no_plastic_strain(
        (rule, ds) in unloading_rule_and_increment()
    ) {
        // One to four bracketed mechanisms, all unloading under dσ.
        prop_assert_eq!(rule.plastic_strain(&sigma_any(), &ds).unwrap().norm(), 0.0);
        prop_assert_eq!(rule.compliance(&sigma_any(), &ds).unwrap(), Compliance::ZERO);
    }

    #[test]
    fn multi_mechanism_strain_is_the_sum_over_its_active_mechanisms(
        (rule, ds) in mixed_rule_and_increment()
    ) {
        // Two to four mechanisms, bracketed or linear, each loading or
        // unloading: the strain and the compliance count a bracketed
        // mechanism only while it loads, a linear one always.
        let active: Vec<&plasticity::Mechanism> = rule
            .mechanisms
            .iter()
            .filter(|m| m.kind() == plasticity::MechanismKind::Linear || m.loading(&ds) > 0.0)
            .collect();
        let want = active
            .iter()
            .fold(Sym2::ZERO, |acc, m| acc + m.n() * (m.k() * m.loading(&ds)));
        let e = rule.plastic_strain(&sigma_any(), &ds).unwrap();
        let t = tol(multi_modulus_scale(&rule) * ds.norm());
        prop_assert!((e - want).norm() <= t, "{e:?} vs {want:?}");
        let c = active
            .iter()
            .fold(Compliance::ZERO, |acc, m| acc + Compliance::outer(&m.n(), &m.m()) * m.k());
        let got = rule.compliance(&sigma_any(), &ds).unwrap();
        prop_assert!((got - c).norm() <= tol(multi_modulus_scale(&rule)));
    }

    #[test]
    fn out_of_plane_term_is_linear_and_odd_in_dsigma_q(
        rule in noncoaxial_rule(), sigma in stress(), c in unit_components(),
        a in -1.0..1.0_f64, k in magnitude()
    ) {
        let b = basis_of(&sigma);
        let eq = |q: f64| {
            let ds = b.tensor(&Components::new(c.d * k, c.s * k, q * k));
            b.components(&rule.plastic_strain(&sigma, &ds).unwrap()).q
        };
        let t = tol(modulus_scale(&rule) * k);
        // K2·dσ_q: odd …
        prop_assert!((eq(a) + eq(-a)).abs() <= t);
        // … linear, whatever the in-plane part …
        prop_assert!((eq(a) - rule.k2() * a * k).abs() <= t);
        prop_assert!((eq(a) + eq(c.q) - eq(a + c.q)).abs() <= 2.0 * t);
    }

    #[test]
    fn mirrored_increment_keeps_in_plane_and_flips_out_of_plane_strain(
        rule in noncoaxial_rule(), sigma in stress(), c in unit_components(), k in magnitude()
    ) {
        // The frame-level mirror: (dσ_d, dσ_s, dσ_q) → (dσ_d, dσ_s, −dσ_q).
        let (dd, ds, dq) = (c.d * k, c.s * k, c.q * k);
        let e = rule.plastic_strain_components(&Components::new(dd, ds, dq));
        let m = rule.plastic_strain_components(&Components::new(dd, ds, -dq));
        prop_assert_eq!((e.d, e.s), (m.d, m.s));
        prop_assert_eq!(e.q, -m.q);
        prop_assert_eq!(e.q, rule.k2() * dq);
        // And through tensors, at any state.
        let b = basis_of(&sigma);
        let ds = b.tensor(&Components::new(c.d, c.s, c.q)) * k;
        let dm = b.tensor(&Components::new(c.d, c.s, -c.q)) * k;
        let (ce, cm) = (
            b.components(&rule.plastic_strain(&sigma, &ds).unwrap()),
            b.components(&rule.plastic_strain(&sigma, &dm).unwrap()),
        );
        let t = tol(modulus_scale(&rule) * k);
        prop_assert!((ce.d - cm.d).abs() <= t && (ce.s - cm.s).abs() <= t);
        prop_assert!((ce.q + cm.q).abs() <= t);
    }

    #[test]
    fn reflection_x_to_minus_x_at_a_coaxial_state(
        rule in noncoaxial_rule(), sigma in coaxial_stress(), ds in increment()
    ) {
        // The state is its own mirror image; the response to the mirrored
        // increment is the mirrored response.
        let e = rule.plastic_strain(&sigma, &ds).unwrap();
        let em = rule.plastic_strain(&sigma, &ds.mirrored()).unwrap();
        prop_assert!((em - e.mirrored()).norm() <= tol(modulus_scale(&rule) * ds.norm()));
    }

    #[test]
    fn rule_is_objective_under_reflection(
        rule in noncoaxial_rule(), sigma in stress(), ds in increment()
    ) {
        let e = rule.plastic_strain(&sigma, &ds).unwrap();
        let em = rule.plastic_strain(&sigma.mirrored(), &ds.mirrored()).unwrap();
        prop_assert!((em - e.mirrored()).norm() <= tol(modulus_scale(&rule) * ds.norm()));
    }

    #[test]
    fn rule_is_objective_under_rotation(
        rule in noncoaxial_rule(), sigma in stress(), ds in increment(), theta in rotation()
    ) {
        let e = rule.plastic_strain(&sigma, &ds).unwrap();
        let er = rule.plastic_strain(&sigma.rotated(theta), &ds.rotated(theta)).unwrap();
        // The rounded rotation of σ moves ŝ by up to ε·|σ|/|s|.
        let t = tol(modulus_scale(&rule) * ds.norm() * conditioning(&sigma));
        prop_assert!((er - e.rotated(theta)).norm() <= t);
    }

    #[test]
    fn rule_depends_on_the_direction_of_the_stress_only(
        rule in noncoaxial_rule(), sigma in stress(), ds in increment(), k in magnitude()
    ) {
        let e = rule.plastic_strain(&sigma, &ds).unwrap();
        let ek = rule.plastic_strain(&(sigma * k), &ds).unwrap();
        let t = tol(modulus_scale(&rule) * ds.norm() * conditioning(&sigma));
        prop_assert!((ek - e).norm() <= t);
    }

    #[test]
    fn compliance_applied_to_the_increment_is_the_strain(
        rule in noncoaxial_rule(), sigma in stress(), ds in increment(), k in magnitude()
    ) {
        let c = rule.compliance(&sigma, &ds).unwrap();
        let e = rule.plastic_strain(&sigma, &ds).unwrap();
        prop_assert!((c.apply(&ds) - e).norm() <= tol(modulus_scale(&rule) * ds.norm()));
        // One compliance for the whole ray.
        let ck = rule.compliance(&sigma, &(ds * k)).unwrap();
        prop_assert!((ck - c).norm() <= tol(modulus_scale(&rule)));
    }

    #[test]
    fn multi_mechanism_compliance_applied_to_the_increment_is_the_strain(
        rule in multi_mechanism(), sigma in stress(), ds in increment()
    ) {
        let c = rule.compliance(&sigma, &ds).unwrap();
        let e = rule.plastic_strain(&sigma, &ds).unwrap();
        prop_assert!((c.apply(&ds) - e).norm() <= tol(multi_modulus_scale(&rule) * ds.norm()));
    }

    #[test]
    fn compliance_matches_finite_differences(
        rule in noncoaxial_rule(), sigma in stress(), u in unit_tensor()
    ) {
        let c = basis_of(&sigma).components(&u);
        // Away from the kinks (M̂1:dσ = 0 and dσ_q = 0) the rule is linear
        // within a ball of radius 1e-3 around u.
        let h = 1e-6;
        // Every accepted case reaches the check (rejected ones are redrawn).
        prop_assume!(rule.loading(&c).abs() > 1e-3 && c.q.abs() > 1e-3);
        let fd = fd_jacobian(|d| rule.plastic_strain(&sigma, d).unwrap(), &u, h);
        let an = rule.compliance(&sigma, &u).unwrap();
        prop_assert!((fd - an).norm() <= 1e-8 * modulus_scale(&rule),
            "fd {fd:?} analytic {an:?}");
    }

    #[test]
    fn multi_mechanism_compliance_matches_finite_differences(
        rule in multi_mechanism(), sigma in stress(), u in unit_tensor()
    ) {
        let h = 1e-6;
        // Every accepted case reaches the check; the empty set of mechanisms
        // is one of them (a zero compliance, and zero differences).
        prop_assume!(rule.mechanisms.iter().all(|m| m.loading(&u).abs() > 1e-3));
        let fd = fd_jacobian(|d| rule.plastic_strain(&sigma, d).unwrap(), &u, h);
        let an = rule.compliance(&sigma, &u).unwrap();
        prop_assert!((fd - an).norm() <= 1e-8 * multi_modulus_scale(&rule).max(1e-300));
    }

    #[test]
    fn calibrated_rule_is_a_multi_mechanism_on_each_half(
        rule in noncoaxial_rule(), sigma in stress(), ds in increment()
    ) {
        let b = basis_of(&sigma);
        let branch = QBranch::of(b.components(&ds).q);
        let multi: MultiMechanism = rule.multi_mechanism(&b, branch).unwrap();
        let e = rule.plastic_strain(&sigma, &ds).unwrap();
        let em = multi.plastic_strain(&sigma, &ds).unwrap();
        let t = tol(modulus_scale(&rule) * ds.norm());
        prop_assert!((em - e).norm() <= t);
        let (c, cm) = (rule.compliance(&sigma, &ds).unwrap(), multi.compliance(&sigma, &ds).unwrap());
        prop_assert!((cm - c).norm() <= tol(modulus_scale(&rule)));
        // Mechanism 2 is K2·q̂⊗q̂, linear.
        let m2 = multi.mechanisms[1];
        prop_assert_eq!(m2.kind(), plasticity::MechanismKind::Linear);
        prop_assert!((m2.n().mandel() - b.q).norm() <= tol(1.0));
    }

    #[test]
    fn nearly_out_of_plane_increments_approach_the_pole(
        rule in noncoaxial_rule(), sigma in stress(), c in unit_components(),
        tiny in -16.0..-4.0_f64, k in magnitude(), negative in any::<bool>()
    ) {
        let b = basis_of(&sigma);
        let eps = 10f64.powf(tiny);
        let sign = if negative { -1.0 } else { 1.0 };
        let pole = b.tensor(&Components::new(0.0, 0.0, sign)) * k;
        let near = b.tensor(&Components::new(c.d * eps, c.s * eps, sign)) * k;
        let (ep, en) = (
            rule.plastic_strain(&sigma, &pole).unwrap(),
            rule.plastic_strain(&sigma, &near).unwrap(),
        );
        prop_assert!(en.is_finite());
        // The rule is Lipschitz with constant K1 + K2.
        let bound = modulus_scale(&rule) * k * (eps + 64.0 * f64::EPSILON);
        prop_assert!((en - ep).norm() <= bound);
        // The pole: K1·N̂1·<m1_q>·|dσ_q| + K2·dσ_q, the same in-plane part for both signs.
        let cp = b.components(&ep);
        let e1 = rule.k1() * rule.m1().q.max(0.0) * k;
        let t = tol(modulus_scale(&rule) * k);
        prop_assert!((cp.d - e1 * rule.n1().d).abs() <= t && (cp.s - e1 * rule.n1().s).abs() <= t);
        prop_assert!((cp.q - rule.k2() * sign * k).abs() <= t);
    }

    #[test]
    fn zero_increment_gives_zero_strain_not_nan(
        rule in noncoaxial_rule(), multi in multi_mechanism(), sigma in stress()
    ) {
        for ds in [Sym2::ZERO, Sym2::new(-0.0, -0.0, -0.0)] {
            let e = rule.plastic_strain(&sigma, &ds).unwrap();
            prop_assert_eq!(e.norm(), 0.0);
            prop_assert_eq!(multi.plastic_strain(&sigma, &ds).unwrap().norm(), 0.0);
            prop_assert_eq!(rule.compliance(&sigma, &ds), Err(FlowError::ZeroLoadingDirection));
        }
    }

    #[test]
    fn isotropic_state_is_an_error_and_a_reference_frame_is_the_limit(
        rule in noncoaxial_rule(), p in magnitude(), r in unit_tensor(), ds in increment()
    ) {
        let iso = Sym2::isotropic(-p);
        let refused = matches!(
            rule.plastic_strain(&iso, &ds),
            Err(FlowError::Basis(BasisError::Isotropic { .. }))
        );
        prop_assert!(refused);
        // Near-isotropic stresses along r converge to the rule in r's frame.
        prop_assume!(r.deviator().norm() > 1e-3);
        let frame = StressBasis::of_or_reference(&iso, &r).unwrap();
        let at_reference = rule.plastic_strain_in(&frame, &ds).unwrap();
        let dev = r.deviator().direction().unwrap();
        let near = iso + dev * (1e-6 * p);
        let e = rule.plastic_strain(&near, &ds).unwrap();
        prop_assert!((e - at_reference).norm() <= 1e-8 * modulus_scale(&rule) * ds.norm());
    }
}

#[test]
fn huge_and_tiny_states_and_increments_stay_finite() {
    let rule = NonCoaxialRule::new(
        3.0,
        1.0,
        Components::new(0.2, 1.0, 0.0),
        Components::new(-0.1, 0.9, 0.4),
    )
    .unwrap();
    for ks in [1e-12, 1.0, 1e12] {
        let sigma = Sym2::new(-0.8, -1.2, 0.1) * ks;
        let reference = rule
            .plastic_strain(&Sym2::new(-0.8, -1.2, 0.1), &Sym2::new(1.0, -2.0, 0.5))
            .unwrap();
        for kd in [1e-12, 1.0, 1e12] {
            let e = rule
                .plastic_strain(&sigma, &(Sym2::new(1.0, -2.0, 0.5) * kd))
                .unwrap();
            assert!(e.is_finite());
            assert!((e * (1.0 / kd) - reference).norm() <= 1e-14 * reference.norm());
        }
    }
}

#[test]
fn associated_in_plane_rule_has_a_symmetric_compliance() {
    // N̂1 = M̂1 in-plane: K1·N̂1⊗N̂1 + K2·q̂⊗q̂ is symmetric; coupling (m1_q ≠ 0) is not.
    let n = Components::new(0.3, 0.95, 0.0);
    let sigma = Sym2::new(-0.7, -1.3, 0.2);
    let u = StressBasis::of(&sigma).unwrap().tensor(&n);
    let sym = NonCoaxialRule::new(2.0, 0.5, n, n).unwrap();
    let a = sym.compliance(&sigma, &u).unwrap().asymmetry().unwrap();
    assert!(a < 1e-15, "asymmetry {a}");
    let coupled = NonCoaxialRule::new(2.0, 0.5, n, Components::new(0.3, 0.8, 0.5)).unwrap();
    assert!(coupled.compliance(&sigma, &u).unwrap().asymmetry().unwrap() > 0.1);
}

#[test]
fn compliance_in_frame_is_the_rule_in_components() {
    let rule = NonCoaxialRule::new(
        2.0,
        0.5,
        Components::new(0.6, 0.8, 0.0),
        Components::new(0.0, 0.8, 0.6),
    )
    .unwrap();
    let sigma = Sym2::new(-0.7, -1.3, 0.2);
    let b = StressBasis::of(&sigma).unwrap();
    for (dir, active) in [
        (Components::new(0.0, 0.0, 1.0), true),
        (Components::new(0.0, 0.0, -1.0), true),
        (Components::new(0.0, -1.0, 0.1), false),
    ] {
        let c = rule.compliance(&sigma, &b.tensor(&dir)).unwrap();
        let f = c.in_frame(&b);
        let want = rule.compliance_components(&dir);
        for i in 0..3 {
            for j in 0..3 {
                assert!((f[i][j] - want[i][j]).abs() < 1e-15, "{dir:?} ({i},{j})");
            }
        }
        assert_eq!(want[0][1] != 0.0, active);
        assert_eq!(want[2][2], 0.5);
    }
}
