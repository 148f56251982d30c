//! Property tests of the identities of the split of a tensor into its
//! in-plane and out-of-plane parts (noncoax `docs/conventions.md`), the frame `(d̂, ŝ, q̂)`, the
//! Mandel form and the direction angles.

use crate::strategies;

use std::f64::consts::{FRAC_PI_2, PI, SQRT_2};

use plasticity::{BasisError, ISOTROPY_THRESHOLD, Mandel, StressBasis, Sym2, axis_angle_between};
use proptest::prelude::*;
use strategies::{
    basis_of, coaxial_stress, conditioning, increment, magnitude, near_isotropic_stress, rotation,
    stress, tensor, tol,
};

fn frame_error(b: &StressBasis) -> f64 {
    let v = [b.d, b.s, b.q];
    let mut worst = 0.0_f64;
    for i in 0..3 {
        for j in 0..3 {
            let want = if i == j { 1.0 } else { 0.0 };
            worst = worst.max((v[i].dot(&v[j]) - want).abs());
        }
    }
    worst
}

/// The largest entry of the commutator `A·B − B·A`.
fn commutator(a: &Sym2, b: &Sym2) -> f64 {
    let (ab, ba) = (a.matmul(b), b.matmul(a));
    let mut worst = 0.0_f64;
    for i in 0..2 {
        for j in 0..2 {
            worst = worst.max((ab[i][j] - ba[i][j]).abs());
        }
    }
    worst
}

proptest! {
    #[test]
    fn parts_add_up_to_the_tensor(sigma in stress(), a in tensor()) {
        let b = basis_of(&sigma);
        let (ap, aq) = b.split(&a);
        prop_assert!((ap + aq - a).norm() <= tol(a.norm()));
        // The components rebuild the tensor too.
        prop_assert!((b.tensor(&b.components(&a)) - a).norm() <= tol(a.norm()));
    }

    #[test]
    fn out_of_plane_part_is_orthogonal_to_stress_and_identity(sigma in stress(), a in tensor()) {
        let aq = basis_of(&sigma).out_of_plane(&a);
        prop_assert!(aq.ddot(&sigma).abs() <= tol(a.norm() * sigma.norm()));
        prop_assert!(aq.ddot(&Sym2::IDENTITY).abs() <= tol(a.norm()));
        prop_assert!(aq.trace().abs() <= tol(a.norm()));
    }

    #[test]
    fn squared_norms_add_up(sigma in stress(), a in tensor()) {
        let (ap, aq) = basis_of(&sigma).split(&a);
        let n2 = a.norm().powi(2);
        prop_assert!((n2 - ap.norm().powi(2) - aq.norm().powi(2)).abs() <= tol(n2));
        let c = basis_of(&sigma).components(&a);
        prop_assert!((c.norm() - a.norm()).abs() <= tol(a.norm()));
    }

    #[test]
    fn in_plane_part_commutes_with_stress(sigma in stress(), a in tensor()) {
        let ap = basis_of(&sigma).in_plane(&a);
        prop_assert!(commutator(&ap, &sigma) <= tol(a.norm() * sigma.norm()));
        // while the out-of-plane part generally does not: it rotates the axes.
    }

    #[test]
    fn frame_is_orthonormal_and_canonical(sigma in stress()) {
        let b = basis_of(&sigma);
        prop_assert!(frame_error(&b) <= 8.0 * f64::EPSILON);
        prop_assert_eq!(b.d, StressBasis::D_HAT);
        // ŝ is the deviator's direction, q̂ ∝ [−√2σxy, √2σxy, σxx − σyy].
        let s = sigma.deviator().mandel().direction().unwrap();
        prop_assert!((b.s - s).norm() <= tol(1.0));
        let q = Mandel([-SQRT_2 * sigma.xy, SQRT_2 * sigma.xy, sigma.xx - sigma.yy])
            .direction()
            .unwrap();
        prop_assert!((b.q - q).norm() <= tol(conditioning(&sigma)));
    }

    #[test]
    fn split_is_objective_under_rotation(sigma in stress(), a in tensor(), theta in rotation()) {
        let (ap, aq) = basis_of(&sigma).split(&a);
        let (rp, rq) = basis_of(&sigma.rotated(theta)).split(&a.rotated(theta));
        // Rotating σ rounds its components, which moves ŝ by up to ε·|σ|/|s|.
        let t = tol(a.norm() * conditioning(&sigma));
        prop_assert!((rp - ap.rotated(theta)).norm() <= t);
        prop_assert!((rq - aq.rotated(theta)).norm() <= t);
        // The frame components of A are invariant, up to the sign of q̂ … which
        // a rotation keeps.
        let (c, cr) = (basis_of(&sigma).components(&a), basis_of(&sigma.rotated(theta)).components(&a.rotated(theta)));
        prop_assert!((c.d - cr.d).abs() <= t && (c.s - cr.s).abs() <= t && (c.q - cr.q).abs() <= t);
    }

    #[test]
    fn reflection_flips_q_hat(sigma in stress(), a in tensor()) {
        // q̂ = ŝ × d̂ is a pseudo-direction: q̂(σ̄) = −q̂(σ)‾ for the mirror image ‾.
        let (b, bm) = (basis_of(&sigma), basis_of(&sigma.mirrored()));
        prop_assert!((bm.s.tensor() - b.s.tensor().mirrored()).norm() <= tol(1.0));
        prop_assert!((bm.q.tensor() + b.q.tensor().mirrored()).norm() <= tol(1.0));
        let (c, cm) = (b.components(&a), bm.components(&a.mirrored()));
        let t = tol(a.norm());
        prop_assert!((c.d - cm.d).abs() <= t && (c.s - cm.s).abs() <= t && (c.q + cm.q).abs() <= t);
    }

    #[test]
    fn coaxial_stress_splits_into_diagonal_and_shear(sigma in coaxial_stress(), a in tensor()) {
        let (ap, aq) = basis_of(&sigma).split(&a);
        let t = tol(a.norm());
        prop_assert!((ap - Sym2::new(a.xx, a.yy, 0.0)).norm() <= t);
        prop_assert!((aq - Sym2::new(0.0, 0.0, a.xy)).norm() <= t);
        // q̂ = ±[0, 0, 1]: + when x is the less compressed axis.
        let q = basis_of(&sigma).q;
        let sign = if sigma.xx > sigma.yy { 1.0 } else { -1.0 };
        prop_assert!((q - Mandel::new(0.0, 0.0, sign)).norm() <= tol(1.0));
    }

    #[test]
    fn mandel_norm_is_the_tensor_norm(a in tensor()) {
        let by_contraction = a.ddot(&a).sqrt();
        prop_assert!((a.mandel().norm() - by_contraction).abs() <= tol(a.norm()));
        prop_assert!((a.norm() - a.to_matrix().norm()).abs() <= tol(a.norm()));
        prop_assert_eq!(Sym2::from_mandel(a.mandel()).xx, a.xx);
        prop_assert!((Sym2::from_mandel(a.mandel()) - a).norm() <= tol(a.norm()));
    }

    #[test]
    fn contraction_is_the_mandel_dot_product(a in tensor(), b in tensor()) {
        let t = tol(a.norm() * b.norm());
        prop_assert!((a.ddot(&b) - a.mandel().dot(&b.mandel())).abs() <= t);
        prop_assert!((a.ddot(&b) - (a.to_matrix().transpose() * b.to_matrix()).trace()).abs() <= t);
    }

    #[test]
    fn angles_are_in_range(a in tensor(), b in tensor()) {
        for angle in [a.alpha(), a.principal_angle()] {
            prop_assert!(angle > -FRAC_PI_2 && angle <= FRAC_PI_2, "angle {angle}");
        }
        if let Some(d) = axis_angle_between(&a, &b) {
            prop_assert!(d > -FRAC_PI_2 && d <= FRAC_PI_2, "angle {d}");
        }
        prop_assert_eq!(a.alpha_checked().is_some(), a.q() > 0.0);
    }

    #[test]
    fn alpha_turns_against_a_rotation(a in increment(), theta in rotation()) {
        let d = axis_angle_between(&a.rotated(theta), &a).unwrap();
        // d = −θ modulo π, within rounding of the rotated components.
        let e = (d + theta).rem_euclid(PI);
        prop_assert!(e.min(PI - e) <= tol(a.norm() / a.q()), "d = {d}, θ = {theta}");
    }

    #[test]
    fn directions_are_scale_invariant(sigma in stress(), k in magnitude()) {
        let (b, bk) = (basis_of(&sigma), basis_of(&(sigma * k)));
        let t = tol(conditioning(&sigma));
        prop_assert!((b.s - bk.s).norm() <= t && (b.q - bk.q).norm() <= t);
        prop_assert_eq!(sigma.alpha().to_bits(), (sigma * 2.0).alpha().to_bits());
    }

    #[test]
    fn near_isotropic_stress_gives_a_good_basis_or_the_error((sigma, eta, theta) in near_isotropic_stress()) {
        let ratio = eta / (1.0 + eta * eta).sqrt(); // |s|/|σ| of the exact stress
        match StressBasis::of(&sigma) {
            Ok(b) => {
                prop_assert!(ratio > 0.5 * ISOTROPY_THRESHOLD, "accepted at ratio {ratio:e}");
                prop_assert!(frame_error(&b) <= 8.0 * f64::EPSILON);
                // ŝ of the exact stress, to the accuracy the rounded inputs allow.
                let (s2, c2) = (2.0 * theta).sin_cos();
                let exact = Mandel::new(c2, -c2, SQRT_2 * s2) * (1.0 / SQRT_2);
                prop_assert!((b.s - exact).norm() <= 8.0 * f64::EPSILON * (1.0 + 1.0 / ratio));
            }
            Err(BasisError::Isotropic { ratio: found }) => {
                prop_assert!(ratio < 2.0 * ISOTROPY_THRESHOLD, "refused at ratio {ratio:e}");
                prop_assert!(found <= ISOTROPY_THRESHOLD && found.is_finite());
            }
            Err(e) => prop_assert!(false, "unexpected {e}"),
        }
    }
}

#[test]
fn isotropic_stress_at_every_magnitude_is_an_error_and_reference_frames_work() {
    for k in [1e-300, 1e-12, 1.0, 1e12, 1e300] {
        let iso = Sym2::isotropic(-k);
        assert!(matches!(
            StressBasis::of(&iso),
            Err(BasisError::Isotropic { .. })
        ));
        let b = StressBasis::of_or_reference(&iso, &Sym2::new(0.0, 0.0, k)).unwrap();
        assert!(frame_error(&b) <= 8.0 * f64::EPSILON);
        assert!((b.s - Mandel::new(0.0, 0.0, 1.0)).norm() <= 1e-15);
    }
    assert_eq!(
        StressBasis::of(&Sym2::ZERO),
        Err(BasisError::Isotropic { ratio: 0.0 })
    );
}
