//! Symmetric 2D tensors and their Mandel vectors.
//!
//! Sign convention (solid mechanics): tension and extension are positive, so a
//! compressed assembly has `σxx, σyy < 0` and a positive pressure `p`.
//!
//! Two forms of the same quantity appear everywhere, and every accessor says
//! which one it speaks:
//! - *tensor components* `xx`, `yy`, `xy` (the shear component as it stands in
//!   the matrix, **not** scaled);
//! - the *Mandel vector* `[A11, A22, √2·A12]`, in which the Euclidean norm is
//!   the tensor norm `sqrt(A:A)` and the dot product is the double
//!   contraction `A:B`.

use std::ops::{Add, AddAssign, Index, Mul, Neg, Sub};

/// `√2`, the Mandel scale of the shear component.
pub const SQRT_2: f64 = std::f64::consts::SQRT_2;

/// A symmetric 2×2 tensor, stored by its tensor components.
///
/// ```
/// use plasticity::Sym2;
/// // A biaxially compressed state, y more compressed than x.
/// let sigma = Sym2::new(-0.8, -1.2, 0.0);
/// assert!((sigma.pressure() - 1.0).abs() < 1e-15);
/// assert!((sigma.q() - 0.2).abs() < 1e-15);
/// assert!((sigma.eta().unwrap() - 0.2).abs() < 1e-15);
/// // The Mandel vector scales the shear by √2, so norms agree.
/// let a = Sym2::new(1.0, 2.0, 3.0);
/// assert!((a.mandel().norm() - a.norm()).abs() < 1e-14);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Sym2 {
    /// Tensor component `A11`.
    pub xx: f64,
    /// Tensor component `A22`.
    pub yy: f64,
    /// Tensor component `A12 = A21` (not scaled).
    pub xy: f64,
}

/// A symmetric 2×2 tensor as its Mandel vector `[A11, A22, √2·A12]`.
///
/// Norms and dot products of Mandel vectors are the tensor norm and the
/// double contraction. The cross product is the 3-vector cross product of the
/// Mandel components (it defines `q̂ = ŝ × d̂`).
///
/// ```
/// use plasticity::{Mandel, Sym2};
/// let a = Sym2::new(1.0, 2.0, 3.0);
/// let m = a.mandel(); // [1, 2, 3√2]
/// assert!((m[2] - 3.0 * 2f64.sqrt()).abs() < 1e-15);
/// assert!((m.dot(&Sym2::new(0.5, 0.0, 1.0).mandel()) - a.ddot(&Sym2::new(0.5, 0.0, 1.0))).abs() < 1e-15);
/// assert_eq!(m.tensor(), Sym2::from_mandel(m));
/// let v: nalgebra::Vector3<f64> = m.into(); // Mandel components
/// assert_eq!(Mandel::from(v), m);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Mandel(pub [f64; 3]);

impl Sym2 {
    /// The zero tensor.
    pub const ZERO: Sym2 = Sym2 {
        xx: 0.0,
        yy: 0.0,
        xy: 0.0,
    };
    /// The identity `δ`.
    pub const IDENTITY: Sym2 = Sym2 {
        xx: 1.0,
        yy: 1.0,
        xy: 0.0,
    };

    /// From tensor components (`xy` unscaled).
    pub const fn new(xx: f64, yy: f64, xy: f64) -> Sym2 {
        Sym2 { xx, yy, xy }
    }

    /// The tensor of `[xx, yy, xy]`, as the run folder's files store it.
    pub const fn from_array(a: [f64; 3]) -> Sym2 {
        Sym2::new(a[0], a[1], a[2])
    }

    /// `[xx, yy, xy]`, as the run folder's files store it.
    pub const fn to_array(&self) -> [f64; 3] {
        [self.xx, self.yy, self.xy]
    }

    /// From a Mandel vector `[A11, A22, √2·A12]`.
    pub fn from_mandel(m: Mandel) -> Sym2 {
        Sym2::new(m.0[0], m.0[1], m.0[2] / SQRT_2)
    }

    /// The Mandel vector `[A11, A22, √2·A12]`.
    pub fn mandel(&self) -> Mandel {
        Mandel([self.xx, self.yy, SQRT_2 * self.xy])
    }

    /// The stress `σ = −p·δ + q·(cos 2θ, −cos 2θ, sin 2θ)` (tensor
    /// components): mean pressure `p`, deviatoric invariant `q` and the
    /// principal axis of the algebraically larger (least compressive)
    /// principal stress at `θ` counter-clockwise from x. At `θ = 0` and
    /// `p > q > 0`, y is the more compressed axis (`σxy = 0`).
    ///
    /// ```
    /// use plasticity::Sym2;
    /// let s = Sym2::from_p_q_axis(1.0, 0.3, 0.4);
    /// assert!((s.pressure() - 1.0).abs() < 1e-15);
    /// assert!((s.q() - 0.3).abs() < 1e-15);
    /// assert!((s.principal_angle() - 0.4).abs() < 1e-15);
    /// assert_eq!(Sym2::from_p_q_axis(1.0, 0.3, 0.0), Sym2::new(-0.7, -1.3, 0.0));
    /// ```
    pub fn from_p_q_axis(p: f64, q: f64, theta: f64) -> Sym2 {
        let (s, c) = (2.0 * theta).sin_cos();
        Sym2::new(-p + q * c, -p - q * c, q * s)
    }

    /// An isotropic tensor `c·δ`.
    pub const fn isotropic(c: f64) -> Sym2 {
        Sym2::new(c, c, 0.0)
    }

    /// True when every component is finite.
    pub fn is_finite(&self) -> bool {
        self.xx.is_finite() && self.yy.is_finite() && self.xy.is_finite()
    }

    /// Trace `A11 + A22`.
    pub fn trace(&self) -> f64 {
        self.xx + self.yy
    }

    /// Pressure `p = −tr(σ)/2` (positive in compression).
    pub fn pressure(&self) -> f64 {
        -0.5 * (self.xx + self.yy)
    }

    /// Deviator `s = σ + p·δ`, computed from differences so that it is
    /// exactly traceless.
    pub fn deviator(&self) -> Sym2 {
        let h = 0.5 * (self.xx - self.yy);
        Sym2::new(h, -h, self.xy)
    }

    /// Deviatoric invariant `q = sqrt(s:s/2)`; in principal stresses
    /// `q = |σ1 − σ2|/2`.
    pub fn q(&self) -> f64 {
        let h = 0.5 * (self.xx - self.yy);
        h.hypot(self.xy)
    }

    /// Stress ratio `η = q/p`, or `None` where `p ≤ 0` (no compression: the
    /// ratio is undefined for a cohesionless material) or a value is not finite.
    pub fn eta(&self) -> Option<f64> {
        let p = self.pressure();
        let eta = self.q() / p;
        (p > 0.0 && eta.is_finite()).then_some(eta)
    }

    /// Tensor norm `|A| = sqrt(A:A)` (equal to the Mandel vector norm).
    pub fn norm(&self) -> f64 {
        self.mandel().norm()
    }

    /// Double contraction `A:B = A11·B11 + A22·B22 + 2·A12·B12`.
    pub fn ddot(&self, other: &Sym2) -> f64 {
        self.xx * other.xx + self.yy * other.yy + 2.0 * self.xy * other.xy
    }

    /// Direction `Â = A/|A|`, or `None` for a zero (or non-finite) tensor.
    pub fn direction(&self) -> Option<Sym2> {
        self.mandel().direction().map(Sym2::from_mandel)
    }

    /// Principal values `(a1, a2)` with `a1 ≥ a2` (algebraically).
    pub fn principal_values(&self) -> (f64, f64) {
        let c = 0.5 * (self.xx + self.yy);
        let r = self.q();
        (c + r, c - r)
    }

    /// Angle `θ` of the principal direction of the algebraically larger
    /// principal value, measured from x, in `(−π/2, π/2]`.
    pub fn principal_angle(&self) -> f64 {
        // `+ 0.0`: no −0.0 reaches atan2 (see `alpha`).
        0.5 * (2.0 * self.xy + 0.0).atan2((self.xx - self.yy) + 0.0)
    }

    /// `R(θ)·A·R(θ)ᵀ`: the tensor rotated counter-clockwise by `theta`.
    pub fn rotated(&self, theta: f64) -> Sym2 {
        let (s, c) = (2.0 * theta).sin_cos();
        let m = 0.5 * (self.xx + self.yy);
        let h = 0.5 * (self.xx - self.yy);
        let h2 = h * c - self.xy * s;
        let xy = h * s + self.xy * c;
        Sym2::new(m + h2, m - h2, xy)
    }

    /// Matrix product `A·B` (not symmetric in general) as `[[r11, r12], [r21, r22]]`.
    pub fn matmul(&self, other: &Sym2) -> [[f64; 2]; 2] {
        [
            [
                self.xx * other.xx + self.xy * other.xy,
                self.xx * other.xy + self.xy * other.yy,
            ],
            [
                self.xy * other.xx + self.yy * other.xy,
                self.xy * other.xy + self.yy * other.yy,
            ],
        ]
    }

    /// As an nalgebra matrix of tensor components `[[xx, xy], [xy, yy]]`.
    pub fn to_matrix(&self) -> nalgebra::Matrix2<f64> {
        nalgebra::Matrix2::new(self.xx, self.xy, self.xy, self.yy)
    }

    /// The symmetric part `(M + Mᵀ)/2` of an nalgebra matrix of tensor
    /// components.
    pub fn sym_of_matrix(m: &nalgebra::Matrix2<f64>) -> Sym2 {
        Sym2::new(m[(0, 0)], m[(1, 1)], 0.5 * (m[(0, 1)] + m[(1, 0)]))
    }

    /// Direction angle `α = ½·atan2(2·A_xy, A_yy − A_xx)` (Gutierrez et al.
    /// 1991), from the tensor components, in radians in `(−π/2, π/2]`.
    ///
    /// Unlike the paper's `½·tan⁻¹(2A_xy/(A_yy − A_xx))` it is defined where
    /// `A_yy = A_xx` and keeps the quadrant. For a tensor with no deviatoric
    /// part it returns 0 (see [`Sym2::alpha_checked`] for the undefined case);
    /// a non-finite tensor gives NaN. The difference of two such angles is the
    /// angle between the principal axes of the two tensors
    /// ([`axis_angle_between`]). The angle is measured clockwise: rotating a
    /// tensor counter-clockwise by `θ` ([`Sym2::rotated`]) lowers `α` by `θ`
    /// (modulo π); for `A_xy = 0`, `α = 0` when `A_yy > A_xx` and `π/2` when
    /// `A_xx > A_yy`.
    pub fn alpha(&self) -> f64 {
        // `+ 0.0` turns −0.0 into +0.0, so that atan2 never returns −π (the
        // range stays half-open) and a tensor with no deviator gives 0.
        0.5 * (2.0 * self.xy + 0.0).atan2((self.yy - self.xx) + 0.0)
    }

    /// [`Sym2::alpha`], or `None` where it is undefined: no deviatoric part
    /// (`A_xx = A_yy` and `A_xy = 0`) or a non-finite component.
    pub fn alpha_checked(&self) -> Option<f64> {
        (self.is_finite() && self.q() > 0.0).then(|| self.alpha())
    }

    /// The mirror image under the reflection `x → −x`: `R·A·Rᵀ` with
    /// `R = diag(−1, 1)`, which flips the sign of the shear component `xy`
    /// (tensor and Mandel forms alike). Reflecting `y → −y` gives the same
    /// tensor.
    pub const fn mirrored(&self) -> Sym2 {
        Sym2::new(self.xx, self.yy, -self.xy)
    }
}

/// The angle from the principal axes of `b` to those of `a`,
/// `α(a) − α(b)` brought into `(−π/2, π/2]` (principal axes are lines, so the
/// angle is defined modulo π), or `None` where either tensor has no
/// deviatoric part ([`Sym2::alpha_checked`]).
///
/// With `a = dε_p` and `b = σ` this is the non-coaxiality angle of a plastic
/// strain increment.
///
/// ```
/// use plasticity::{Sym2, tensor::axis_angle_between};
/// let sigma = Sym2::new(-0.8, -1.2, 0.0);
/// let a = sigma.rotated(0.3);
/// // α is measured clockwise: a counter-clockwise rotation lowers it.
/// assert!((axis_angle_between(&a, &sigma).unwrap() + 0.3).abs() < 1e-14);
/// assert_eq!(axis_angle_between(&Sym2::isotropic(1.0), &sigma), None);
/// ```
pub fn axis_angle_between(a: &Sym2, b: &Sym2) -> Option<f64> {
    use std::f64::consts::{FRAC_PI_2, PI};
    let d = a.alpha_checked()? - b.alpha_checked()?;
    // d ∈ (−π, π); bring it into (−π/2, π/2].
    Some(if d > FRAC_PI_2 {
        d - PI
    } else if d <= -FRAC_PI_2 {
        d + PI
    } else {
        d
    })
}

/// `a − b` for angles of axes in degrees (an axis is a line: its angle is
/// defined modulo 180°), in `(−90°, 90°]`.
///
/// ```
/// use plasticity::tensor::axial_difference_deg;
/// assert_eq!(axial_difference_deg(89.0, -89.0), -2.0);
/// assert_eq!(axial_difference_deg(10.0, 190.0), 0.0);
/// assert_eq!(axial_difference_deg(0.0, 90.0), 90.0);
/// ```
pub fn axial_difference_deg(a: f64, b: f64) -> f64 {
    let w = (a - b).rem_euclid(180.0);
    if w > 90.0 { w - 180.0 } else { w }
}

/// A tensor written `XX,YY,XY` (three numbers, commas between).
///
/// ```
/// use plasticity::Sym2;
/// assert_eq!("-1, -2.5,0.1".parse::<Sym2>(), Ok(Sym2::new(-1.0, -2.5, 0.1)));
/// assert!("1,2".parse::<Sym2>().is_err());
/// ```
impl std::str::FromStr for Sym2 {
    type Err = String;
    fn from_str(text: &str) -> Result<Sym2, String> {
        let bad = || "give three numbers, XX,YY,XY".to_owned();
        let v: Vec<f64> = text
            .split(',')
            .map(|x| x.trim().parse::<f64>())
            .collect::<Result<_, _>>()
            .map_err(|_| bad())?;
        let [xx, yy, xy] = v[..] else {
            return Err(bad());
        };
        Ok(Sym2::new(xx, yy, xy))
    }
}

impl From<Sym2> for nalgebra::Matrix2<f64> {
    fn from(a: Sym2) -> nalgebra::Matrix2<f64> {
        a.to_matrix()
    }
}

impl From<nalgebra::Vector3<f64>> for Mandel {
    fn from(v: nalgebra::Vector3<f64>) -> Mandel {
        Mandel([v[0], v[1], v[2]])
    }
}

impl From<Mandel> for nalgebra::Vector3<f64> {
    fn from(m: Mandel) -> nalgebra::Vector3<f64> {
        nalgebra::Vector3::new(m.0[0], m.0[1], m.0[2])
    }
}

impl From<Mandel> for Sym2 {
    fn from(m: Mandel) -> Sym2 {
        Sym2::from_mandel(m)
    }
}

impl From<Sym2> for Mandel {
    fn from(a: Sym2) -> Mandel {
        a.mandel()
    }
}

impl Mandel {
    /// The zero vector.
    pub const ZERO: Mandel = Mandel([0.0; 3]);

    /// From Mandel components `[A11, A22, √2·A12]`.
    pub const fn new(a11: f64, a22: f64, sqrt2_a12: f64) -> Mandel {
        Mandel([a11, a22, sqrt2_a12])
    }

    /// Dot product (the double contraction of the tensors).
    pub fn dot(&self, other: &Mandel) -> f64 {
        self.0[0] * other.0[0] + self.0[1] * other.0[1] + self.0[2] * other.0[2]
    }

    /// Euclidean norm (the tensor norm), without overflow or underflow for
    /// components anywhere in the `f64` range.
    pub fn norm(&self) -> f64 {
        self.0[0].hypot(self.0[1]).hypot(self.0[2])
    }

    /// Cross product `self × other` of the Mandel 3-vectors.
    pub fn cross(&self, other: &Mandel) -> Mandel {
        let [a0, a1, a2] = self.0;
        let [b0, b1, b2] = other.0;
        Mandel([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0])
    }

    /// Unit vector along `self`, or `None` for a zero or non-finite vector.
    pub fn direction(&self) -> Option<Mandel> {
        // Divide (rather than multiply by 1/n) so that vectors of subnormal
        // norm, whose reciprocal overflows, still give a unit vector.
        let n = self.norm();
        (n > 0.0 && n.is_finite()).then(|| Mandel(self.0.map(|v| v / n)))
    }

    /// True when every component is finite.
    pub fn is_finite(&self) -> bool {
        self.0.iter().all(|v| v.is_finite())
    }

    /// The symmetric tensor this vector represents.
    pub fn tensor(&self) -> Sym2 {
        Sym2::from_mandel(*self)
    }
}

impl Index<usize> for Mandel {
    type Output = f64;
    fn index(&self, i: usize) -> &f64 {
        &self.0[i]
    }
}

macro_rules! linear_ops {
    ($t:ty, $($f:tt),+) => {
        impl ::std::ops::Add for $t {
            type Output = $t;
            fn add(self, o: $t) -> $t {
                let mut r = self;
                $(r.$f = self.$f + o.$f;)+
                r
            }
        }
        impl ::std::ops::Sub for $t {
            type Output = $t;
            fn sub(self, o: $t) -> $t {
                let mut r = self;
                $(r.$f = self.$f - o.$f;)+
                r
            }
        }
        impl ::std::ops::Neg for $t {
            type Output = $t;
            fn neg(self) -> $t {
                let mut r = self;
                $(r.$f = -self.$f;)+
                r
            }
        }
        impl ::std::ops::Mul<f64> for $t {
            type Output = $t;
            fn mul(self, k: f64) -> $t {
                let mut r = self;
                $(r.$f = self.$f * k;)+
                r
            }
        }
        impl ::std::ops::Mul<$t> for f64 {
            type Output = $t;
            fn mul(self, a: $t) -> $t {
                a * self
            }
        }
        impl ::std::ops::AddAssign for $t {
            fn add_assign(&mut self, o: $t) {
                *self = *self + o;
            }
        }
        impl ::std::ops::SubAssign for $t {
            fn sub_assign(&mut self, o: $t) {
                *self = *self - o;
            }
        }
    };
}

pub(crate) use linear_ops;

linear_ops!(Sym2, xx, yy, xy);

impl Add for Mandel {
    type Output = Mandel;
    fn add(self, o: Mandel) -> Mandel {
        Mandel([self.0[0] + o.0[0], self.0[1] + o.0[1], self.0[2] + o.0[2]])
    }
}
impl Sub for Mandel {
    type Output = Mandel;
    fn sub(self, o: Mandel) -> Mandel {
        Mandel([self.0[0] - o.0[0], self.0[1] - o.0[1], self.0[2] - o.0[2]])
    }
}
impl Neg for Mandel {
    type Output = Mandel;
    fn neg(self) -> Mandel {
        Mandel([-self.0[0], -self.0[1], -self.0[2]])
    }
}
impl Mul<f64> for Mandel {
    type Output = Mandel;
    fn mul(self, k: f64) -> Mandel {
        Mandel([self.0[0] * k, self.0[1] * k, self.0[2] * k])
    }
}
impl Mul<Mandel> for f64 {
    type Output = Mandel;
    fn mul(self, m: Mandel) -> Mandel {
        m * self
    }
}
impl AddAssign for Mandel {
    fn add_assign(&mut self, o: Mandel) {
        *self = *self + o;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn compressed_state_invariants() {
        // σ1 = −0.8 (x), σ2 = −1.2 (y): p = 1, q = 0.2, η = (σ1−σ2)/(σ1+σ2) in magnitudes.
        let s = Sym2::new(-0.8, -1.2, 0.0);
        assert_eq!(s.pressure(), 1.0);
        assert!((s.q() - 0.2).abs() < 1e-15);
        assert!((s.eta().unwrap() - 0.4 / 2.0).abs() < 1e-15);
        assert!((s.deviator() - Sym2::new(0.2, -0.2, 0.0)).norm() < 1e-15);
        assert_eq!(s.deviator().trace(), 0.0, "deviator is exactly traceless");
        assert_eq!(Sym2::new(1.0, 1.0, 0.0).eta(), None, "tension has no η");
    }

    #[test]
    fn mandel_round_trip_and_contraction() {
        let a = Sym2::new(1.5, -2.0, 0.25);
        let b = Sym2::new(-0.5, 3.0, -1.25);
        assert_eq!(Sym2::from_mandel(a.mandel()), a);
        assert!((a.ddot(&b) - a.mandel().dot(&b.mandel())).abs() < 1e-14);
    }

    #[test]
    fn rotation_keeps_invariants_and_matches_matrix_form() {
        let a = Sym2::new(1.5, -2.0, 0.25);
        let t = 0.7_f64;
        let r = nalgebra::Matrix2::new(t.cos(), -t.sin(), t.sin(), t.cos());
        let expect = Sym2::sym_of_matrix(&(r * a.to_matrix() * r.transpose()));
        let got = a.rotated(t);
        assert!((got - expect).norm() < 1e-14);
        assert!((got.q() - a.q()).abs() < 1e-14);
        assert!((got.trace() - a.trace()).abs() < 1e-14);
    }

    #[test]
    fn alpha_is_defined_where_tan_form_divides_by_zero() {
        // Pure shear with equal normal components: tan form 2xy/(yy−xx) = ∞.
        let a = Sym2::new(1.0, 1.0, 0.5);
        assert!((a.alpha() - std::f64::consts::FRAC_PI_4).abs() < 1e-15);
        assert_eq!(Sym2::ZERO.alpha(), 0.0);
    }

    #[test]
    fn angles_of_signed_zero_shear_stay_in_range() {
        // atan2(−0, x < 0) is −π: a shear of −0.0 gave −π/2, outside (−π/2, π/2].
        let half_pi = std::f64::consts::FRAC_PI_2;
        assert_eq!(Sym2::new(1.0, 0.0, -0.0).alpha(), half_pi);
        assert_eq!(Sym2::new(0.0, 1.0, -0.0).principal_angle(), half_pi);
        assert_eq!(Sym2::new(-0.0, 0.0, -0.0).principal_angle(), 0.0);
        assert_eq!(Sym2::new(-0.0, 0.0, -0.0).alpha(), 0.0);
        assert_eq!(Sym2::new(-0.0, 0.0, -0.0).alpha_checked(), None);
    }

    #[test]
    fn mirror_flips_the_shear_only() {
        let a = Sym2::new(1.5, -2.0, 0.25);
        assert_eq!(a.mirrored(), Sym2::new(1.5, -2.0, -0.25));
        let r = nalgebra::Matrix2::new(-1.0, 0.0, 0.0, 1.0);
        assert_eq!(
            Sym2::sym_of_matrix(&(r * a.to_matrix() * r.transpose())),
            a.mirrored()
        );
    }

    #[test]
    fn norm_survives_extreme_magnitudes() {
        for k in [1e-300, 1e-12, 1.0, 1e12, 1e300] {
            let a = Sym2::new(3.0 * k, 4.0 * k, 0.0);
            assert!((a.norm() / k - 5.0).abs() < 1e-14, "k = {k}");
            let d = a.direction().unwrap();
            assert!((d.norm() - 1.0).abs() < 1e-15);
        }
        assert_eq!(Sym2::ZERO.direction(), None);
    }
}
