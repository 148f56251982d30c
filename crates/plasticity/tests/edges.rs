//! The edges of the rule and of the material model, each against a value
//! known without the code: increments exactly on the planes between zones,
//! the branch of `dσ_q = 0` and `−0`, directions at the limits of `f64`,
//! the stiffness type's own operations, the rule through references and
//! boxes, and the message that names the zones of a strain increment with
//! two answers.

use plasticity::{
    Compliance, Components, ElasticCompliance, ElastoPlastic, FlowRule, MaterialError,
    MechanismKind, NonCoaxialRule, QBranch, Stiffness, StressBasis, Sym2, Zone,
};

fn rule(k1: f64, k2: f64, n1: [f64; 3], m1: [f64; 3]) -> NonCoaxialRule {
    NonCoaxialRule::new(
        k1,
        k2,
        Components::new(n1[0], n1[1], n1[2]),
        Components::new(m1[0], m1[1], m1[2]),
    )
    .unwrap()
}

const SIGMA: Sym2 = Sym2::new(-0.7, -1.3, 0.0);

#[test]
fn zero_and_minus_zero_belong_to_the_non_negative_branch() {
    assert_eq!(QBranch::of(0.0), QBranch::NonNegative);
    assert_eq!(QBranch::of(-0.0), QBranch::NonNegative);
    assert_eq!(QBranch::of(-1e-300), QBranch::Negative);
    assert_eq!(QBranch::of(1e-300), QBranch::NonNegative);
}

#[test]
fn a_mechanism_on_its_plane_is_inactive() {
    assert!(!MechanismKind::Loading.is_active(0.0));
    assert!(MechanismKind::Loading.is_active(1e-300));
    assert!(MechanismKind::Linear.is_active(-1.0));
    // M̂1 = ŝ and dσ along d̂: M̂1:dσ = 0 exactly, so only K2 remains.
    let r = rule(3.0, 0.5, [0.0, 1.0, 0.0], [0.0, 1.0, 0.0]);
    let c = r.compliance_components(&Components::new(1.0, 0.0, 0.0));
    assert_eq!(
        c,
        [[0.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 0.5]],
        "an increment on the plane M̂1:dσ = 0 loads no mechanism"
    );
    let zone = Zone::of(&r, &Components::new(1.0, 0.0, 0.0));
    assert!(!zone.loading);
    assert_eq!(zone.branch, QBranch::NonNegative);
}

#[test]
fn directions_whose_norm_overflows_are_normalised() {
    // |v| = 2.1e308 overflows; the components do not.
    let r = rule(1.0, 0.0, [1.5e308, 1.5e308, 0.0], [1.5e308, 0.0, -1.5e308]);
    let h = std::f64::consts::FRAC_1_SQRT_2;
    for (got, want) in [
        (r.n1().to_array(), [h, h, 0.0]),
        (r.m1().to_array(), [h, 0.0, -h]),
    ] {
        for (g, w) in got.iter().zip(want) {
            assert!(
                (g - w).abs() <= 2.0 * f64::EPSILON,
                "{got:?} against {want:?}"
            );
        }
    }
}

#[test]
fn a_direction_of_unit_norm_to_rounding_is_kept_bit_for_bit() {
    // Directions whose computed norm is not exactly 1 but within 4 ulp of
    // it, and which dividing by that norm would change.
    let mut kept = 0;
    for i in 1..200 {
        let a = i as f64 / 200.0;
        let v = [a, (1.0 - a * a).sqrt(), 0.0];
        let n = v[0].hypot(v[1]);
        if n == 1.0 || (n - 1.0).abs() > 4.0 * f64::EPSILON || v.iter().all(|x| x / n == *x) {
            continue;
        }
        let r = rule(1.0, 0.0, v, v);
        assert_eq!(r.n1().to_array(), v, "n1 from {v:?}");
        assert_eq!(r.m1().to_array(), v, "m1 from {v:?}");
        kept += 1;
    }
    assert!(kept >= 3, "only {kept} such directions");
}

#[test]
fn the_rule_through_a_reference_and_a_box_is_the_rule() {
    fn evaluate<R: FlowRule>(r: R) -> (Sym2, Compliance) {
        let ds = Sym2::new(1e-3, -2e-3, 5e-4);
        (
            r.plastic_strain(&SIGMA, &ds).unwrap(),
            r.compliance(&SIGMA, &ds).unwrap(),
        )
    }
    let r = rule(3.0, 0.5, [0.2, 0.98, 0.0], [0.35, 0.9, 0.25]);
    let direct = evaluate(r);
    assert!(direct.0.norm() > 0.0 && direct.1.norm() > 0.0);
    // The borrow is the point: it calls the impl for `&R`.
    #[allow(clippy::needless_borrows_for_generic_args)]
    let borrowed = evaluate(&r);
    assert_eq!(borrowed, direct);
    assert_eq!(evaluate(Box::new(r)), direct);
    let boxed: Box<dyn FlowRule> = Box::new(r);
    assert_eq!(evaluate(boxed), direct);
}

#[test]
fn the_condition_of_a_zero_compliance_is_infinite() {
    assert_eq!(Compliance::ZERO.condition(), f64::INFINITY);
    let c = Compliance::new([[2.0, 0.0, 0.0], [0.0, 0.5, 0.0], [0.0, 0.0, 1.0]]);
    assert!((c.condition() - 4.0).abs() < 1e-14);
}

#[test]
fn a_stiffness_inverts_indexes_subtracts_and_turns_to_a_frame() {
    let c = Compliance::new([[1.3, -0.2, 0.05], [-0.2, 1.1, 0.02], [0.04, 0.03, 1.6]]);
    let d = c.inverse().unwrap();
    assert!(d.is_finite());
    // D·C = I entry by entry, through the index operator.
    let cr = c.rows();
    for i in 0..3 {
        for j in 0..3 {
            let dc: f64 = (0..3).map(|k| d[(i, k)] * cr[k][j]).sum();
            assert!(
                (dc - f64::from(u8::from(i == j))).abs() < 1e-14,
                "(D·C)[{i}][{j}] = {dc}"
            );
            assert_eq!(d[(i, j)], d.rows()[i][j]);
        }
    }
    let back = d.inverse().unwrap();
    assert!((back - c).norm() < 1e-14);
    // The Frobenius norm.
    let frob = d.rows().iter().flatten().map(|x| x * x).sum::<f64>().sqrt();
    assert!((d.norm() - frob).abs() < 1e-14 * frob);
    assert_eq!((d - d).rows(), [[0.0; 3]; 3]);
    let twice = Stiffness::new(d.rows().map(|r| r.map(|x| 2.0 * x)));
    assert_eq!((twice - d).rows(), d.rows());
    let nan = Stiffness::new([[f64::NAN, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]);
    assert!(!nan.is_finite());
    // In the frame of σ = diag(−0.7, −1.3): d̂, ŝ, q̂ are the Mandel unit
    // vectors [1, 1, 0]/√2, [1, −1, 0]/√2 and [0, 0, 1].
    let h = std::f64::consts::FRAC_1_SQRT_2;
    let e = [[h, h, 0.0], [h, -h, 0.0], [0.0, 0.0, 1.0]];
    let f = d.in_frame(&StressBasis::of(&SIGMA).unwrap());
    for i in 0..3 {
        for j in 0..3 {
            let want: f64 = (0..3)
                .flat_map(|k| (0..3).map(move |l| (k, l)))
                .map(|(k, l)| e[i][k] * d[(k, l)] * e[j][l])
                .sum();
            assert!((f[i][j] - want).abs() < 1e-14, "frame entry [{i}][{j}]");
        }
    }
}

/// An anti-associated rule (`M̂1 = −N̂1`, `K1 = 3` against an identity
/// elastic compliance): along `ŝ` the loading factor is `1 − 3 = −2` and
/// `dε = ŝ` has two answers, `dσ = ŝ` (unloading) and `dσ = −ŝ/2`
/// (loading: `(1 − 3)·dσ_s = 1`).
#[test]
fn a_strain_increment_with_two_answers_names_both_zones() {
    let r = rule(3.0, 0.0, [0.0, 1.0, 0.0], [0.0, -1.0, 0.0]);
    let eye = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    let model = ElastoPlastic::new(ElasticCompliance::InStressFrame(eye), r).unwrap();
    let basis = StressBasis::of(&SIGMA).unwrap();
    let s_hat = basis.tensor(&Components::new(0.0, 1.0, 0.0));
    let err = model.stress_increment(&SIGMA, &s_hat).unwrap_err();
    let MaterialError::SeveralConsistentZones { candidates, .. } = &err else {
        panic!("{err:?}");
    };
    let ds: Vec<[f64; 3]> = candidates
        .iter()
        .map(|c| basis.components(&c.dsigma).to_array())
        .collect();
    for (got, want) in ds.iter().zip([[0.0, 1.0, 0.0], [0.0, -0.5, 0.0]]) {
        for (g, w) in got.iter().zip(want) {
            assert!((g - w).abs() < 1e-14, "{ds:?}");
        }
    }
    let text = err.to_string();
    assert!(
        text.contains("in zones (unloading, dσ_q ≥ 0), (loading, dσ_q ≥ 0):"),
        "{text}"
    );
    let z = Zone {
        loading: true,
        branch: QBranch::Negative,
    };
    assert_eq!(z.to_string(), "loading, dσ_q < 0");
}

#[test]
fn a_compliance_with_a_zero_eigenvalue_is_refused() {
    let singular =
        ElasticCompliance::InStressFrame([[1.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 1.0]]);
    assert_eq!(
        singular.check(),
        Err(MaterialError::ElasticNotPositive {
            min_eigenvalue: 0.0
        })
    );
    let tiny =
        ElasticCompliance::InStressFrame([[1.0, 0.0, 0.0], [0.0, 1e-300, 0.0], [0.0, 0.0, 1.0]]);
    assert_eq!(tiny.check(), Ok(()));
}

#[test]
fn an_update_inside_a_zone_is_not_on_a_boundary_and_one_on_dsigma_q_0_is() {
    let r = rule(3.0, 0.5, [0.2, 0.98, 0.0], [0.35, 0.9, 0.0]);
    let eye = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    let model = ElastoPlastic::new(ElasticCompliance::InStressFrame(eye), r).unwrap();
    let basis = StressBasis::of(&SIGMA).unwrap();
    let inside = model
        .stress_increment(&SIGMA, &basis.tensor(&Components::new(0.1, 1.0, 0.3)))
        .unwrap();
    assert_eq!(inside.zones.len(), 1);
    assert!(!inside.on_boundary());
    // In-plane M̂1 and an in-plane strain: dσ_q = 0, on the boundary
    // between the two halves.
    let plane = model
        .stress_increment(&SIGMA, &basis.tensor(&Components::new(0.1, 1.0, 0.0)))
        .unwrap();
    assert_eq!(plane.zones.len(), 2, "{:?}", plane.zones);
    assert!(plane.on_boundary());
}
