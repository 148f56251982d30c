//! The one module of proptest strategies shared by the property tests:
//! stress states, tensors, increments, rotations and flow rules. All
//! randomness lives here, so every failure shrinks and replays.
//!
//! Magnitudes span `1e-12 ..= 1e12`; tolerances are multiples of
//! [`f64::EPSILON`] scaled by the magnitudes involved ([`tol`]).

// Each test file uses a different subset of the strategies.
#![allow(dead_code)]

use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI};

use plasticity::{
    Compliance, Components, ElasticCompliance, ElastoPlastic, Mechanism, MechanismKind,
    MultiMechanism, NonCoaxialRule, StressBasis, Sym2,
};
use proptest::prelude::*;

/// The tolerance `64·ε_mach·scale`.
pub fn tol(scale: f64) -> f64 {
    64.0 * f64::EPSILON * scale
}

/// `|σ|/|s|`, by which rounding errors of the components of `σ` are
/// amplified in the direction `ŝ`.
pub fn conditioning(sigma: &Sym2) -> f64 {
    sigma.norm() / sigma.deviator().norm()
}

/// A positive magnitude `10^x`, `x` uniform in `[-12, 12]`.
pub fn magnitude() -> impl Strategy<Value = f64> {
    (-12.0..=12.0_f64).prop_map(|x| 10f64.powf(x))
}

/// A rotation angle (radians): uniform in `[-2π, 2π]`, or one of the special
/// angles `0, ±π/4, ±π/2, π`.
pub fn rotation() -> impl Strategy<Value = f64> {
    prop_oneof![
        4 => -2.0 * PI..=2.0 * PI,
        1 => prop::sample::select(vec![0.0, FRAC_PI_4, -FRAC_PI_4, FRAC_PI_2, -FRAC_PI_2, PI]),
    ]
}

/// The stress `−p·δ + q·(cos 2θ, −cos 2θ, sin 2θ)` (tensor components): mean
/// pressure `p`, deviatoric invariant `q`, major principal axis at `θ`.
pub fn stress_from(p: f64, eta: f64, theta: f64) -> Sym2 {
    Sym2::from_p_q_axis(p, eta * p, theta)
}

/// A stress ratio `η`: log-uniform in `[1e-6, 1]` or uniform in `[0, 0.95]`
/// (bounded away from 0 so that the basis exists).
pub fn eta() -> impl Strategy<Value = f64> {
    prop_oneof![
        (-6.0..=0.0_f64).prop_map(|x| 10f64.powf(x)),
        (1e-6..=0.95_f64),
    ]
}

/// A stress with a deviator: mostly compressed (`p > 0`, `η` from [`eta`]),
/// sheared (principal axes at any angle) or coaxial with x, y (`σxy = 0`
/// exactly, either axis the more compressed); one in five in tension
/// (`p < 0`, a deviator of the same size), which the rules and the frame
/// accept as well.
pub fn stress() -> impl Strategy<Value = Sym2> {
    prop_oneof![
        3 => (magnitude(), eta(), rotation()).prop_map(|(p, e, t)| stress_from(p, e, t)),
        1 => coaxial_stress(),
        1 => (magnitude(), eta(), rotation())
            .prop_map(|(p, e, t)| Sym2::from_p_q_axis(-p, e * p, t)),
    ]
}

/// A compressed stress with `σxy = 0` exactly and `σxx ≠ σyy`.
pub fn coaxial_stress() -> impl Strategy<Value = Sym2> {
    (magnitude(), eta(), any::<bool>()).prop_map(|(p, e, y_major)| {
        let q = e * p;
        let q = if y_major { q } else { -q };
        Sym2::new(-p + q, -p - q, 0.0)
    })
}

/// A stress with a ratio `η` log-uniform in `[1e-12, 1]`: from well inside
/// to well below the isotropy threshold. Returns `(σ, η, θ)`.
pub fn near_isotropic_stress() -> impl Strategy<Value = (Sym2, f64, f64)> {
    (magnitude(), -12.0..=0.0_f64, -FRAC_PI_2..FRAC_PI_2)
        .prop_map(|(p, x, t)| (stress_from(p, 10f64.powf(x), t), 10f64.powf(x), t))
}

/// A point uniform on the unit sphere, as `[x, y, z]`.
pub fn unit3() -> impl Strategy<Value = [f64; 3]> {
    (-1.0..=1.0_f64, -PI..PI).prop_map(|(z, az)| {
        let r = (1.0 - z * z).max(0.0).sqrt();
        [r * az.cos(), r * az.sin(), z]
    })
}

/// A unit tensor, direction uniform in Mandel space.
pub fn unit_tensor() -> impl Strategy<Value = Sym2> {
    unit3().prop_map(|m| plasticity::Mandel(m).tensor())
}

/// Frame components of a unit direction, uniform on the sphere.
pub fn unit_components() -> impl Strategy<Value = Components> {
    unit3().prop_map(|[d, s, q]| Components::new(d, s, q))
}

/// An arbitrary symmetric tensor of magnitude over many decades, including
/// structured ones (zero, signed zeros, isotropic, pure shear, diagonal).
pub fn tensor() -> impl Strategy<Value = Sym2> {
    let special = prop::sample::select(vec![
        Sym2::ZERO,
        Sym2::new(-0.0, 0.0, -0.0),
        Sym2::new(1.0, 0.0, -0.0),
        Sym2::new(0.0, 1.0, -0.0),
        Sym2::IDENTITY,
        Sym2::new(0.0, 0.0, 1.0),
        Sym2::new(0.0, 0.0, -1.0),
        Sym2::new(1.0, -1.0, 0.0),
        Sym2::new(-1.0, 1.0, 0.0),
        Sym2::new(1.0, 1.0, 1e-300),
    ]);
    prop_oneof![
        6 => (unit_tensor(), magnitude()).prop_map(|(u, k)| u * k),
        1 => (special, magnitude()).prop_map(|(u, k)| u * k),
    ]
}

/// A stress increment: magnitude over many decades times a uniform direction.
pub fn increment() -> impl Strategy<Value = Sym2> {
    (unit_tensor(), magnitude()).prop_map(|(u, k)| u * k)
}

/// A calibrated rule: `K1` over six decades, `K2/K1` in `[0, 2]`, `N̂1`
/// in-plane at any angle, `M̂1` anywhere on the sphere.
pub fn noncoaxial_rule() -> impl Strategy<Value = NonCoaxialRule> {
    (
        (-3.0..=3.0_f64).prop_map(|x| 10f64.powf(x)),
        0.0..=2.0_f64,
        -PI..PI,
        unit_components(),
    )
        .prop_map(|(k1, ratio, a, m1)| {
            NonCoaxialRule::new(k1, ratio * k1, Components::new(a.cos(), a.sin(), 0.0), m1)
                .expect("valid parameters")
        })
}

/// One mechanism with `K` over six decades, any directions, either kind.
pub fn mechanism() -> impl Strategy<Value = Mechanism> {
    (
        (-3.0..=3.0_f64).prop_map(|x| 10f64.powf(x)),
        unit_tensor(),
        unit_tensor(),
        any::<bool>(),
    )
        .prop_map(|(k, n, m, lin)| {
            let kind = if lin {
                MechanismKind::Linear
            } else {
                MechanismKind::Loading
            };
            Mechanism::new(k, n, m, kind).expect("valid parameters")
        })
}

/// A general rule of zero to four mechanisms.
pub fn multi_mechanism() -> impl Strategy<Value = MultiMechanism> {
    prop::collection::vec(mechanism(), 0..=4).prop_map(MultiMechanism::new)
}

/// The sum of the moduli of a rule: the scale of its strains per unit stress.
pub fn modulus_scale(rule: &NonCoaxialRule) -> f64 {
    rule.k1() + rule.k2()
}

/// The sum of the moduli of a general rule.
pub fn multi_modulus_scale(rule: &MultiMechanism) -> f64 {
    rule.mechanisms.iter().map(Mechanism::k).sum()
}

/// The basis of a stress from [`stress`] (which always has one).
pub fn basis_of(sigma: &Sym2) -> StressBasis {
    StressBasis::of(sigma).expect("strategy stresses are not isotropic")
}

/// An elastic compliance: a symmetric positive-definite matrix with
/// eigenvalues log-uniform in `[0.2, 5]` along a random orthonormal frame of
/// Mandel space, plus an antisymmetric part of up to a tenth of the smallest
/// eigenvalue (fits to DEM twins are slightly asymmetric), given either in
/// fixed components or in the frame of the stress.
pub fn elastic_compliance() -> impl Strategy<Value = ElasticCompliance> {
    (
        prop::array::uniform3((0.2f64).ln()..=(5.0f64).ln()),
        prop::array::uniform4(-1.0..=1.0_f64),
        prop::array::uniform3(-1.0..=1.0_f64),
        0.0..=0.1_f64,
        any::<bool>(),
    )
        .prop_filter_map(
            "a rotation needs a non-zero quaternion",
            |(log_eig, quat, anti, a, fixed)| {
                let q = nalgebra::Quaternion::new(quat[0], quat[1], quat[2], quat[3]);
                (q.norm() > 1e-3).then(|| {
                    let r = nalgebra::UnitQuaternion::from_quaternion(q).to_rotation_matrix();
                    let eig = nalgebra::Matrix3::from_diagonal(&nalgebra::Vector3::from(
                        log_eig.map(f64::exp),
                    ));
                    let sym = r.matrix() * eig * r.matrix().transpose();
                    let min = log_eig.iter().copied().fold(f64::INFINITY, f64::min).exp();
                    let w = nalgebra::Matrix3::new(
                        0.0, anti[0], anti[1], -anti[0], 0.0, anti[2], -anti[1], -anti[2], 0.0,
                    );
                    let norm = w.norm().max(1e-300);
                    let c = Compliance::from_matrix(&(sym + w * (a * min / norm)));
                    if fixed {
                        ElasticCompliance::Fixed(c)
                    } else {
                        ElasticCompliance::InStressFrame(c.rows())
                    }
                })
            },
        )
}

/// A material model: [`elastic_compliance`] and [`noncoaxial_rule`].
pub fn elasto_plastic() -> impl Strategy<Value = ElastoPlastic> {
    (elastic_compliance(), noncoaxial_rule())
        .prop_map(|(e, r)| ElastoPlastic::new(e, r).expect("positive-definite elastic part"))
}

/// A model with an associated rule `N̂1 = M̂1` (in-plane, any angle).
pub fn associated_elasto_plastic() -> impl Strategy<Value = ElastoPlastic> {
    (
        elastic_compliance(),
        (-3.0..=3.0_f64).prop_map(|x| 10f64.powf(x)),
        0.0..=2.0_f64,
        -PI..PI,
    )
        .prop_map(|(e, k1, ratio, a)| {
            let n = Components::new(a.cos(), a.sin(), 0.0);
            let rule = NonCoaxialRule::new(k1, ratio * k1, n, n).expect("valid parameters");
            ElastoPlastic::new(e, rule).expect("positive-definite elastic part")
        })
}

/// A model whose rule flows against its loading direction (`N̂1 = −M̂1`,
/// in-plane) with `K1` of 100 to 1000 times the elastic compliance and
/// `K2 ≤ 10`: `1 + K1·M̂1:D·N̂1 < 0`, too strongly non-associated to be
/// driven by strain.
pub fn anti_associated_elasto_plastic() -> impl Strategy<Value = ElastoPlastic> {
    (elastic_compliance(), 2.0..=3.0_f64, 0.0..=10.0_f64, -PI..PI).prop_map(|(e, x, k2, a)| {
        let m = Components::new(a.cos(), a.sin(), 0.0);
        let rule = NonCoaxialRule::new(10f64.powf(x), k2, -m, m).expect("valid parameters");
        ElastoPlastic::new(e, rule).expect("positive-definite elastic part")
    })
}
/// A rule of `n` mechanisms (`n` in `sizes`) and an increment `dσ`, where
/// mechanism `i` has kind `kinds[i]` and loads under `dσ` (`M̂:dσ > 0`) when
/// `loads[i]`, unloads otherwise: each `M̂` is turned to `−M̂` as needed, so
/// the strategy reaches active and inactive mechanisms side by side as often
/// as asked instead of by chance.
fn rule_and_increment(
    sizes: std::ops::RangeInclusive<usize>,
    kind: impl Strategy<Value = MechanismKind> + Clone,
    loads: impl Strategy<Value = bool> + Clone,
) -> impl Strategy<Value = (MultiMechanism, Sym2)> {
    let one = (
        (-3.0..=3.0_f64).prop_map(|x| 10f64.powf(x)),
        unit_tensor(),
        unit_tensor(),
        kind,
        loads,
    );
    (prop::collection::vec(one, sizes), increment()).prop_map(|(parts, ds)| {
        let mechanisms = parts
            .into_iter()
            .map(|(k, n, m, kind, load)| {
                let along = m.mandel().dot(&ds.mandel()) > 0.0;
                let m = if along == load { m } else { m * -1.0 };
                Mechanism::new(k, n, m, kind).expect("valid parameters")
            })
            .collect();
        (MultiMechanism::new(mechanisms), ds)
    })
}

/// One to four bracketed mechanisms, every one unloading under the increment.
pub fn unloading_rule_and_increment() -> impl Strategy<Value = (MultiMechanism, Sym2)> {
    rule_and_increment(1..=4, Just(MechanismKind::Loading), Just(false))
}

/// Two to four mechanisms of either kind, each loading or unloading under the
/// increment at random (half and half).
pub fn mixed_rule_and_increment() -> impl Strategy<Value = (MultiMechanism, Sym2)> {
    let kind = prop_oneof![Just(MechanismKind::Loading), Just(MechanismKind::Linear)];
    rule_and_increment(2..=4, kind, any::<bool>())
}
