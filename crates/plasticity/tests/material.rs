//! Property tests of the material model (elastic compliance plus the rule)
//! driven by strain increments: stress → strain → stress round trips, the
//! zone compliances against the rule, the consistent tangent against finite
//! differences, uniqueness where the loading factors are positive, and the
//! errors where no zone, or more than one, is consistent.

use crate::strategies;

use plasticity::{Compliance, ElastoPlastic, FlowRule, MaterialError, StressBasis, Sym2, Zone};
use proptest::prelude::*;
use strategies::{
    anti_associated_elasto_plastic, associated_elasto_plastic, basis_of, elasto_plastic, increment,
    magnitude, stress, tol, unit_components,
};

/// The zone a stress increment lies in, by the rule's convention.
fn zone_of(model: &ElastoPlastic, basis: &StressBasis, dsigma: &Sym2) -> Zone {
    Zone::of(model.rule(), &basis.components(dsigma))
}

/// True where `dsigma` lies farther than `margin·|dσ|` from every boundary
/// between zones (`M̂1:dσ = 0` and `dσ_q = 0`).
fn inside_a_zone(model: &ElastoPlastic, basis: &StressBasis, dsigma: &Sym2, margin: f64) -> bool {
    let c = basis.components(dsigma);
    let n = c.norm();
    model.rule().loading(&c).abs() > margin * n && c.q.abs() > margin * n
}

/// The largest condition number of the four zone compliances.
fn max_condition(model: &ElastoPlastic, basis: &StressBasis) -> f64 {
    Zone::ALL
        .iter()
        .map(|z| model.zone_compliance(basis, *z).condition())
        .fold(1.0, f64::max)
}

/// The rounding scale of an update at `dsigma`: `ε_mach·cond·|dσ|` with the
/// largest condition number of the zones (the update's own tolerance).
fn update_tolerance(model: &ElastoPlastic, basis: &StressBasis, dsigma: &Sym2) -> f64 {
    tol(max_condition(model, basis) * dsigma.norm())
}

/// The rounding scale of `C_z·dσ` for a stress increment solved for `deps`:
/// the solve's error `ε·cond·|dσ|` mapped back through `C_z`, and the
/// rounding of `dε` itself.
fn strain_tolerance(
    model: &ElastoPlastic,
    basis: &StressBasis,
    zone: Zone,
    dsigma: &Sym2,
    deps: &Sym2,
) -> f64 {
    let c = model.zone_compliance(basis, zone).norm();
    tol(max_condition(model, basis) * (c * dsigma.norm() + deps.norm()))
}

proptest! {
    // Some tests keep only rules with positive loading factors (about half).
    #![proptest_config(ProptestConfig {
        max_global_rejects: 1 << 20,
        ..ProptestConfig::default()
    })]

    #[test]
    fn stress_to_strain_to_stress_round_trips(
        model in elasto_plastic(), sigma in stress(), ds in increment()
    ) {
        let b = basis_of(&sigma);
        let de = model.strain_in(&b, &ds).unwrap().total();
        let t = update_tolerance(&model, &b, &ds);
        match model.stress_increment_in(&b, &de) {
            Ok(u) => {
                prop_assert!((u.dsigma - ds).norm() <= t, "{:?} against {ds:?}", u.dsigma);
                prop_assert!(u.zones.contains(&zone_of(&model, &b, &ds)));
            }
            // A non-associated rule can reach this strain from two stress
            // increments: the one we started from must be among them, and
            // every candidate must give the strain.
            Err(MaterialError::SeveralConsistentZones { candidates, .. }) => {
                prop_assert!(candidates.iter().any(|c| (c.dsigma - ds).norm() <= t));
                for c in &candidates {
                    let back = model.strain_in(&b, &c.dsigma).unwrap().total();
                    prop_assert!((back - de).norm() <= strain_tolerance(&model, &b, c.zone, &c.dsigma, &de));
                }
            }
            Err(e) => prop_assert!(false, "{e}"),
        }
    }

    #[test]
    fn increments_on_a_boundary_round_trip_to_one_solution_on_it(
        model in elasto_plastic(), sigma in stress(), c in unit_components(), k in magnitude(),
        on_q_plane in any::<bool>()
    ) {
        let b = basis_of(&sigma);
        prop_assume!(model.loading_factors(&b).iter().all(|f| *f > 1e-6));
        // On dσ_q = 0, or on the plane M̂1:dσ = 0 of the half dσ_q > 0.
        let m = model.rule().m1();
        let c = if on_q_plane {
            c.in_plane()
        } else {
            // On the plane, and on its half dσ_q ≥ 0 (−c is on the plane too).
            let c = c - m * m.dot(&c);
            if c.q < 0.0 { -c } else { c }
        };
        prop_assume!(on_q_plane || c.q > 1e-3 * c.norm());
        prop_assume!(c.norm() > 1e-3);
        let ds = b.tensor(&(c * k));
        let de = model.strain_in(&b, &ds).unwrap().total();
        let u = model.stress_increment_in(&b, &de);
        prop_assert!(u.is_ok(), "{:?}", u.err());
        let u = u.unwrap();
        prop_assert!(u.on_boundary(), "{:?}", u.zones);
        prop_assert!((u.dsigma - ds).norm() <= update_tolerance(&model, &b, &ds));
    }

    #[test]
    fn a_zone_compliance_is_the_model_inside_its_zone(
        model in elasto_plastic(), sigma in stress(), ds in increment()
    ) {
        let b = basis_of(&sigma);
        let zone = zone_of(&model, &b, &ds);
        let de = model.strain_in(&b, &ds).unwrap().total();
        let c = model.zone_compliance(&b, zone);
        let scale = c.norm() * ds.norm();
        prop_assert!((c.apply(&ds) - de).norm() <= tol(scale));
        // It is the elastic compliance plus the rule's compliance along dσ.
        let rule_c = model.rule().compliance(&sigma, &ds).unwrap();
        let sum = model.elastic().at(&b) + rule_c;
        prop_assert!((sum - c).norm() <= tol(c.norm()));
    }

    #[test]
    fn the_tangent_is_the_inverse_of_the_zone_compliance(
        model in elasto_plastic(), sigma in stress(), ds in increment()
    ) {
        let b = basis_of(&sigma);
        let de = model.strain_in(&b, &ds).unwrap().total();
        // Where several zones are consistent the update refuses (covered by
        // the round trip): those cases are redrawn, so that every accepted
        // one reaches the checks.
        let u = model.stress_increment_in(&b, &de);
        prop_assume!(u.is_ok());
        let u = u.unwrap();
        let c = model.zone_compliance(&b, u.zone).to_matrix();
        let eye = u.tangent.to_matrix() * c;
        let cond = Compliance::from_matrix(&c).condition();
        prop_assert!((eye - nalgebra::Matrix3::identity()).norm() <= tol(cond) * 8.0);
        // And it maps the strain increment to the stress increment.
        prop_assert!((u.tangent.apply(&de) - u.dsigma).norm() <= tol(cond * ds.norm()) * 8.0);
    }

    #[test]
    fn the_tangent_matches_finite_differences_inside_a_zone(
        model in elasto_plastic(), sigma in stress(), ds in increment()
    ) {
        let b = basis_of(&sigma);
        prop_assume!(inside_a_zone(&model, &b, &ds, 1e-3));
        let de = model.strain_in(&b, &ds).unwrap().total();
        let Ok(u) = model.stress_increment_in(&b, &de) else {
            // Several solutions: covered by the round trip.
            return Ok(());
        };
        // A step that moves dσ by at most 1e-4·|dσ|, inside the zone (its
        // boundaries are 1e-3·|dσ| away). The rounding of each solve,
        // ε·cond·|dσ|, is amplified by |dσ|/(h·|D|) = 1e4 in the difference.
        let d_norm = u.tangent.norm();
        let h = 1e-4 * ds.norm() / d_norm;
        let cond = model.zone_compliance(&b, u.zone).condition();
        let mut rows = [[0.0; 3]; 3];
        for j in 0..3 {
            let mut e = [0.0; 3];
            e[j] = h;
            let step = plasticity::Mandel(e).tensor();
            let plus = model.stress_increment_in(&b, &(de + step)).unwrap();
            let minus = model.stress_increment_in(&b, &(de - step)).unwrap();
            prop_assert_eq!(plus.zone, u.zone);
            prop_assert_eq!(minus.zone, u.zone);
            let col = ((plus.dsigma - minus.dsigma) * (0.5 / h)).mandel();
            for (i, row) in rows.iter_mut().enumerate() {
                row[j] = col.0[i];
            }
        }
        let fd = plasticity::Stiffness::new(rows);
        prop_assert!((fd - u.tangent).norm() <= tol(cond * 1e4) * 4.0 * d_norm,
            "fd {fd:?} analytic {:?}", u.tangent);
    }

    #[test]
    fn positive_loading_factors_give_exactly_one_solution_for_any_strain(
        model in elasto_plastic(), sigma in stress(), de in increment()
    ) {
        let b = basis_of(&sigma);
        let f = model.loading_factors(&b);
        prop_assume!(f.iter().all(|f| *f > 1e-6));
        let u = model.stress_increment_in(&b, &de);
        prop_assert!(u.is_ok(), "{:?}", u.err());
        let u = u.unwrap();
        // The solution gives the strain back.
        let back = model.strain_in(&b, &u.dsigma).unwrap().total();
        prop_assert!((back - de).norm() <= strain_tolerance(&model, &b, u.zone, &u.dsigma, &de));
    }

    #[test]
    fn an_associated_rule_always_has_positive_loading_factors(
        model in associated_elasto_plastic(), sigma in stress(), de in increment()
    ) {
        let b = basis_of(&sigma);
        prop_assert!(model.loading_factors(&b).iter().all(|f| *f > 1.0 - 1e-12));
        prop_assert!(model.stress_increment_in(&b, &de).is_ok());
    }

    #[test]
    fn an_anti_associated_rule_has_no_solution_or_two(
        model in anti_associated_elasto_plastic(), sigma in stress(), de in increment()
    ) {
        let b = basis_of(&sigma);
        prop_assert!(model.loading_factors(&b).iter().all(|f| *f < 0.0));
        // M̂1 is in-plane, so both halves behave alike; the unloading
        // solution D·dε decides: it loads (M̂1:D·dε > 0) → no solution, it
        // unloads → a loading solution as well.
        let unloading = model.zone_compliance(&b, Zone::ALL[0]).inverse().unwrap();
        let x = unloading.apply(&de);
        let w = b.components(&x).dot(&model.rule().m1());
        prop_assume!(w.abs() > 1e-6 * x.norm());
        match model.stress_increment_in(&b, &de) {
            Err(MaterialError::NoConsistentZone { deps, .. }) => {
                prop_assert!(w > 0.0);
                prop_assert_eq!(deps, de);
            }
            Err(MaterialError::SeveralConsistentZones { candidates, .. }) => {
                prop_assert!(w < 0.0);
                prop_assert_eq!(candidates.len(), 2);
                prop_assert_eq!(
                    candidates.iter().filter(|c| c.zone.loading).count(), 1
                );
                for c in &candidates {
                    let back = model.strain_in(&b, &c.dsigma).unwrap().total();
                    prop_assert!((back - de).norm() <= strain_tolerance(&model, &b, c.zone, &c.dsigma, &de));
                }
            }
            other => prop_assert!(false, "{other:?}"),
        }
    }
}
