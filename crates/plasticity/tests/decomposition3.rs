//! The split of a tensor on the principal frame of a 3D stress: the parts
//! sum to the tensor and are orthogonal, the coaxial part commutes with the
//! stress and the non-coaxial part does no work on it, the split turns with
//! a rotation of the stress and the tensor together, a stress with two
//! coinciding principal values makes its plane's shear coaxial, and a
//! tensor of the plane recovers the 2D split.

use plasticity::{Plane, StressBasis, StressBasis3, Sym2, Sym3};
use proptest::prelude::*;

/// A rotation (rows) from a unit quaternion of the four numbers.
fn rotation(a: f64, b: f64, c: f64, d: f64) -> [[f64; 3]; 3] {
    let n = (a * a + b * b + c * c + d * d).sqrt();
    let (w, x, y, z) = (a / n, b / n, c / n, d / n);
    [
        [
            1.0 - 2.0 * (y * y + z * z),
            2.0 * (x * y - w * z),
            2.0 * (x * z + w * y),
        ],
        [
            2.0 * (x * y + w * z),
            1.0 - 2.0 * (x * x + z * z),
            2.0 * (y * z - w * x),
        ],
        [
            2.0 * (x * z - w * y),
            2.0 * (y * z + w * x),
            1.0 - 2.0 * (x * x + y * y),
        ],
    ]
}

fn quaternion() -> impl Strategy<Value = [[f64; 3]; 3]> {
    (-1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64)
        .prop_filter("a quaternion away from zero", |(a, b, c, d)| {
            a * a + b * b + c * c + d * d > 1e-2
        })
        .prop_map(|(a, b, c, d)| rotation(a, b, c, d))
}

/// A compressive stress of distinct principal values (`0.05 ≤ b ≤ 0.95`),
/// `p = 1`, `q/p` in `[0.05, 1]`, on a random frame.
fn stress() -> impl Strategy<Value = Sym3> {
    (0.05..1.0f64, 0.05..0.95f64, quaternion()).prop_map(|(eta, b, q)| principal(eta, b, &q))
}

/// The stress of `p = 1`, `q = η` and Lode parameter `b` on the frame `q`.
fn principal(eta: f64, b: f64, q: &[[f64; 3]; 3]) -> Sym3 {
    // Compression magnitudes σ1 ≥ σ2 ≥ σ3 with σ1 − σ3 = g, σ2 = σ3 + b·g.
    let g = eta / (1.0 - b + b * b).sqrt();
    let s3 = 1.0 - g * (1.0 + b) / 3.0;
    let (s1, s2) = (s3 + g, s3 + b * g);
    Sym3::new(-s2, -s3, -s1, 0.0, 0.0, 0.0).rotated(q)
}

fn tensor() -> impl Strategy<Value = Sym3> {
    prop::array::uniform6(-1.0..1.0f64).prop_map(|a| Sym3::new(a[0], a[1], a[2], a[3], a[4], a[5]))
}

fn commutator(a: &Sym3, b: &Sym3) -> f64 {
    let (ab, ba) = (a.matmul(b), b.matmul(a));
    (0..3)
        .flat_map(|i| (0..3).map(move |j| (i, j)))
        .map(|(i, j)| (ab[i][j] - ba[i][j]).abs())
        .fold(0.0, f64::max)
}

proptest! {
    #[test]
    fn the_parts_sum_are_orthogonal_and_the_coaxial_part_commutes(sigma in stress(), a in tensor()) {
        let basis = StressBasis3::of(&sigma).unwrap();
        prop_assert_eq!(basis.coincident, None);
        let (p, q) = basis.split(&a);
        prop_assert!((p + q - a).norm() < 1e-13);
        prop_assert!(p.ddot(&q).abs() < 1e-13);
        prop_assert!(q.ddot(&sigma).abs() < 1e-13);
        prop_assert!(q.trace().abs() < 1e-13);
        prop_assert!(commutator(&p, &sigma) < 1e-12, "[A_p, σ] = {}", commutator(&p, &sigma));
        // Components and tensor are inverse: the six directions are a basis.
        prop_assert!((basis.tensor(&basis.components(&a)) - a).norm() < 1e-13);
        // σ itself is coaxial, on d̂ and ŝ alone.
        let c = basis.components(&sigma);
        prop_assert!(c.w.abs() < 1e-12 && c.q.iter().all(|v| v.abs() < 1e-12), "{:?}", c);
        prop_assert!((c.s - sigma.deviator().norm()).abs() < 1e-12);
    }

    #[test]
    fn the_split_turns_with_the_stress_and_the_tensor(
        sigma in stress(), a in tensor(), r in quaternion()
    ) {
        let (p, q) = StressBasis3::of(&sigma).unwrap().split(&a);
        let turned = StressBasis3::of(&sigma.rotated(&r)).unwrap();
        let (pr, qr) = turned.split(&a.rotated(&r));
        prop_assert!((pr - p.rotated(&r)).norm() < 1e-12);
        prop_assert!((qr - q.rotated(&r)).norm() < 1e-12);
        // The Lode parameter is a property of the principal values.
        prop_assert!((turned.b - StressBasis3::of(&sigma).unwrap().b).abs() < 1e-12);
    }

    #[test]
    fn at_coinciding_principal_values_the_plane_s_shear_is_coaxial(
        eta in 0.05..1.0f64, r in quaternion(), a in tensor(), b_is_one in any::<bool>()
    ) {
        let b = if b_is_one { 1.0 } else { 0.0 };
        let sigma = principal(eta, b, &r);
        let basis = StressBasis3::of(&sigma).unwrap();
        let plane = if b_is_one { Plane::P12 } else { Plane::P23 };
        prop_assert_eq!(basis.coincident, Some(plane));
        prop_assert_eq!(basis.b, b);
        let (p, q) = basis.split(&a);
        prop_assert!((p + q - a).norm() < 1e-13);
        prop_assert!(q.ddot(&sigma).abs() < 1e-13);
        prop_assert!(commutator(&p, &sigma) < 1e-11, "[A_p, σ] = {}", commutator(&p, &sigma));
        // Two non-coaxial dimensions: no part of q along the plane's shear.
        let k = Plane::ALL.iter().position(|&x| x == plane).unwrap();
        prop_assert!(basis.components(&q).q[k].abs() < 1e-13);
        // A turn within the coinciding plane changes nothing of the split.
        let (i, j) = plane.pair();
        let (ni, nj) = (basis.directions[i], basis.directions[j]);
        let t = 0.7f64;
        let spin: [[f64; 3]; 3] = std::array::from_fn(|x| std::array::from_fn(|y| {
            let id = if x == y { 1.0 } else { 0.0 };
            let nn = ni[x] * ni[y] + nj[x] * nj[y];
            let w = nj[x] * ni[y] - ni[x] * nj[y];
            id + (t.cos() - 1.0) * nn + t.sin() * w
        }));
        let turned = StressBasis3::of(&sigma.rotated(&spin)).unwrap();
        let (pt, qt) = turned.split(&a);
        prop_assert!((pt - p).norm() < 1e-9 && (qt - q).norm() < 1e-9);
    }

    #[test]
    fn a_tensor_of_the_plane_recovers_the_2d_split(
        sxx in -2.0..-0.1f64, syy in -2.0..-0.1f64, sxy in -0.5..0.5f64,
        a in prop::array::uniform3(-1.0..1.0f64)
    ) {
        let s2 = Sym2::new(sxx, syy, sxy);
        prop_assume!(s2.deviator().norm() > 1e-3);
        // The out-of-plane stress apart from both in-plane ones.
        let (hi, lo) = s2.principal_values();
        let szz = lo - 1.0 - (hi - lo);
        let sigma = Sym3::new(sxx, syy, szz, 0.0, 0.0, sxy);
        let a2 = Sym2::new(a[0], a[1], a[2]);
        let a3 = Sym3::new(a[0], a[1], 0.0, 0.0, 0.0, a[2]);
        let (p3, q3) = StressBasis3::of(&sigma).unwrap().split(&a3);
        let (p2, q2) = StressBasis::of(&s2).unwrap().split(&a2);
        let embed = |t: Sym2| Sym3::new(t.xx, t.yy, 0.0, 0.0, 0.0, t.xy);
        prop_assert!((p3 - embed(p2)).norm() < 1e-12, "{:?} against {:?}", p3, p2);
        prop_assert!((q3 - embed(q2)).norm() < 1e-12);
    }
}

#[test]
fn the_lode_direction_raises_b_and_keeps_p_and_q() {
    // σ1 = 3, σ2 = 2, σ3 = 1 (compression) along z, x, y: b = 1/2.
    let sigma = Sym3::new(-2.0, -1.0, -3.0, 0.0, 0.0, 0.0);
    let basis = StressBasis3::of(&sigma).unwrap();
    let w = Sym3::from_mandel(basis.coaxial[2]);
    let h = 1e-6;
    let moved = StressBasis3::of(&(sigma + w * h)).unwrap();
    assert!(moved.b > basis.b + 0.5 * h, "b {} → {}", basis.b, moved.b);
    assert!(((sigma + w * h).pressure() - sigma.pressure()).abs() < 1e-15);
    assert!(((sigma + w * h).q() - sigma.q()).abs() < 1e-11);
}

#[test]
fn isotropic_and_non_finite_stresses_have_no_basis() {
    assert!(StressBasis3::of(&Sym3::isotropic(-1.0)).is_err());
    assert!(StressBasis3::of(&Sym3::ZERO).is_err());
    assert!(StressBasis3::of(&Sym3::new(f64::NAN, -1.0, -1.0, 0.0, 0.0, 0.0)).is_err());
}
