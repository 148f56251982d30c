//! The canonical basis `(d̂, ŝ, q̂)` of a stress state and the split of any
//! tensor into its in-plane (coaxial) and out-of-plane (non-coaxial) parts.
//!
//! With Mandel vectors, `d̂ = [1, 1, 0]/√2` (isotropic), `ŝ = s/|s|` (the
//! current deviatoric direction) and `q̂ = ŝ × d̂`. For `σxy = 0` and
//! `σxx > σyy` (y more compressed), `ŝ = [1, −1, 0]/√2` and `q̂ = [0, 0, 1]`.
//!
//! `A_p = (A:ŝ)ŝ + (A:d̂)d̂` commutes with σ (it is coaxial with it);
//! `A_q = (A:q̂)q̂` rotates the principal axes.

use crate::tensor::{Mandel, SQRT_2, Sym2};

/// Below this ratio `|s|/|σ|` the deviatoric direction of a stress is not
/// resolved: the basis is refused with [`BasisError::Isotropic`].
///
/// The deviator is computed from differences of components, each known to a
/// relative accuracy of a few ulps of `|σ|`; the direction `ŝ` is then accurate
/// to about `ε_mach·|σ|/|s|`. At the threshold `1e-9` this is about `2e-7`
/// rad, still a well-conditioned basis; below it the direction is dominated
/// by rounding of the inputs and a caller must say which deviatoric direction
/// it means ([`StressBasis::with_reference`]).
pub const ISOTROPY_THRESHOLD: f64 = 1e-9;

/// Why a basis could not be built.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum BasisError {
    /// The stress is (numerically) isotropic: `ŝ` is undefined.
    #[error(
        "stress is isotropic (|s|/|σ| = {ratio:e} below {ISOTROPY_THRESHOLD:e}): the deviatoric direction ŝ is undefined; supply a reference direction"
    )]
    Isotropic {
        /// The ratio `|s|/|σ|` found.
        ratio: f64,
    },
    /// A component is NaN or infinite.
    #[error("stress has a non-finite component")]
    NonFinite,
    /// A supplied reference deviatoric direction has no deviatoric part.
    #[error("the reference direction has no deviatoric part")]
    DegenerateReference,
}

/// Components `(A_d, A_s, A_q)` of a tensor in the basis `(d̂, ŝ, q̂)` of a
/// stress (frame components, not tensor or Mandel components).
///
/// ```
/// use plasticity::{Components, StressBasis, Sym2};
/// let b = StressBasis::of(&Sym2::new(-0.8, -1.2, 0.0))?;
/// let dsigma = Sym2::new(1e-3, -1e-3, 5e-4);
/// let c = b.components(&dsigma);
/// // Here ŝ = [1, −1, 0]/√2 and q̂ = [0, 0, 1]: A_s = √2·1e-3, A_q = √2·5e-4.
/// assert!((c.s - 2f64.sqrt() * 1e-3).abs() < 1e-18);
/// assert!((c.q - 2f64.sqrt() * 5e-4).abs() < 1e-18);
/// assert!((b.tensor(&(c * 2.0)) - dsigma * 2.0).norm() < 1e-18);
/// # Ok::<(), plasticity::BasisError>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Components {
    /// Along `d̂` (isotropic): `A:d̂`.
    pub d: f64,
    /// Along `ŝ` (current deviator): `A:ŝ`.
    pub s: f64,
    /// Along `q̂` (rotation of principal axes): `A:q̂`.
    pub q: f64,
}

crate::tensor::linear_ops!(Components, d, s, q);

impl Components {
    /// From `[d, s, q]`.
    pub const fn new(d: f64, s: f64, q: f64) -> Components {
        Components { d, s, q }
    }
    /// As `[d, s, q]`.
    pub fn to_array(&self) -> [f64; 3] {
        [self.d, self.s, self.q]
    }
    /// Euclidean norm (equal to the tensor norm, the basis being orthonormal).
    pub fn norm(&self) -> f64 {
        self.d.hypot(self.s).hypot(self.q)
    }
    /// The in-plane part `(d, s, 0)`.
    pub fn in_plane(&self) -> Components {
        Components::new(self.d, self.s, 0.0)
    }
    /// Dot product.
    pub fn dot(&self, o: &Components) -> f64 {
        self.d * o.d + self.s * o.s + self.q * o.q
    }
}

/// The orthonormal basis `(d̂, ŝ, q̂)` (Mandel vectors) of a stress state.
///
/// ```
/// use plasticity::{StressBasis, Sym2};
/// let sigma = Sym2::new(-0.7, -1.3, 0.2);
/// let b = StressBasis::of(&sigma)?;
/// let a = Sym2::new(0.3, -0.1, 0.4);
/// let (a_p, a_q) = b.split(&a);
/// assert!((a_p + a_q - a).norm() < 1e-15);
/// assert!(a_q.ddot(&sigma).abs() < 1e-15); // A_q:σ = 0
/// assert!(a_q.trace().abs() < 1e-15); //      A_q:δ = 0
/// # Ok::<(), plasticity::BasisError>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct StressBasis {
    /// `d̂ = [1, 1, 0]/√2`.
    pub d: Mandel,
    /// `ŝ = s/|s|`.
    pub s: Mandel,
    /// `q̂ = ŝ × d̂`.
    pub q: Mandel,
}

impl StressBasis {
    /// The isotropic direction `d̂ = [1, 1, 0]/√2`.
    pub const D_HAT: Mandel = Mandel([1.0 / SQRT_2, 1.0 / SQRT_2, 0.0]);

    /// The basis of a stress state, or an error where its deviatoric
    /// direction is not resolved (see [`ISOTROPY_THRESHOLD`]).
    ///
    /// ```
    /// use plasticity::{StressBasis, Sym2};
    /// let b = StressBasis::of(&Sym2::new(-0.8, -1.2, 0.0)).unwrap();
    /// assert!((b.q.0[2] - 1.0).abs() < 1e-15); // q̂ = [0, 0, 1]
    /// assert!(StressBasis::of(&Sym2::isotropic(-1.0)).is_err());
    /// ```
    pub fn of(sigma: &Sym2) -> Result<StressBasis, BasisError> {
        if !sigma.is_finite() {
            return Err(BasisError::NonFinite);
        }
        let sigma = without_overflow(sigma);
        let dev = sigma.deviator();
        let (ds, ns) = (dev.norm(), sigma.norm());
        let ratio = if ns > 0.0 { ds / ns } else { 0.0 };
        if ratio <= ISOTROPY_THRESHOLD {
            return Err(BasisError::Isotropic { ratio });
        }
        Ok(Self::from_deviator_direction(&dev))
    }

    /// The basis with a caller-chosen deviatoric direction `reference` (only
    /// its deviatoric part is used), for isotropic or near-isotropic states
    /// where `ŝ` of the stress itself is undefined. The stress does not enter.
    pub fn with_reference(reference: &Sym2) -> Result<StressBasis, BasisError> {
        if !reference.is_finite() {
            return Err(BasisError::NonFinite);
        }
        let dev = without_overflow(reference).deviator();
        if dev.norm() <= 0.0 {
            return Err(BasisError::DegenerateReference);
        }
        Ok(Self::from_deviator_direction(&dev))
    }

    /// The basis of `sigma` where it is defined, else the one with `reference`.
    pub fn of_or_reference(sigma: &Sym2, reference: &Sym2) -> Result<StressBasis, BasisError> {
        match Self::of(sigma) {
            Err(BasisError::Isotropic { .. }) => Self::with_reference(reference),
            other => other,
        }
    }

    /// `dev` must be finite, non-zero and of finite norm.
    fn from_deviator_direction(dev: &Sym2) -> StressBasis {
        // `dev` is exactly traceless; scale before normalising so that tiny
        // or huge magnitudes keep full precision.
        let m = dev.mandel();
        let s = m.direction().expect("non-zero deviator");
        let d = Self::D_HAT;
        let q = s.cross(&d);
        StressBasis { d, s, q }
    }

    /// Components `(A:d̂, A:ŝ, A:q̂)` of a tensor.
    pub fn components(&self, a: &Sym2) -> Components {
        let m = a.mandel();
        Components::new(m.dot(&self.d), m.dot(&self.s), m.dot(&self.q))
    }

    /// The tensor with components `c` in this basis.
    pub fn tensor(&self, c: &Components) -> Sym2 {
        Sym2::from_mandel(self.d * c.d + self.s * c.s + self.q * c.q)
    }

    /// In-plane (coaxial) part `A_p = (A:ŝ)ŝ + (A:d̂)d̂`.
    pub fn in_plane(&self, a: &Sym2) -> Sym2 {
        let c = self.components(a);
        Sym2::from_mandel(self.d * c.d + self.s * c.s)
    }

    /// Out-of-plane (non-coaxial) part `A_q = (A:q̂)q̂`.
    pub fn out_of_plane(&self, a: &Sym2) -> Sym2 {
        let c = self.components(a);
        Sym2::from_mandel(self.q * c.q)
    }

    /// Both parts `(A_p, A_q)`.
    pub fn split(&self, a: &Sym2) -> (Sym2, Sym2) {
        (self.in_plane(a), self.out_of_plane(a))
    }
}

/// `a`, or `a·2⁻⁵¹²` (exact) where its norm would overflow, so that norms of
/// finite tensors near the top of the `f64` range stay finite.
fn without_overflow(a: &Sym2) -> Sym2 {
    if a.norm().is_finite() {
        *a
    } else {
        *a * 2f64.powi(-512)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn canonical_state_gives_the_spec_basis() {
        let b = StressBasis::of(&Sym2::new(-0.8, -1.2, 0.0)).unwrap();
        let r = 1.0 / SQRT_2;
        for (got, want) in b.s.0.iter().zip([r, -r, 0.0]) {
            assert!((got - want).abs() < 1e-15);
        }
        for (got, want) in b.q.0.iter().zip([0.0, 0.0, 1.0]) {
            assert!((got - want).abs() < 1e-15);
        }
    }

    #[test]
    fn general_q_direction_matches_closed_form() {
        // q ∝ [−√2σxy, √2σxy, σxx − σyy]
        let sig = Sym2::new(-0.7, -1.3, 0.2);
        let b = StressBasis::of(&sig).unwrap();
        let w = Mandel([-SQRT_2 * sig.xy, SQRT_2 * sig.xy, sig.xx - sig.yy])
            .direction()
            .unwrap();
        assert!((b.q - w).norm() < 1e-15);
    }

    #[test]
    fn isotropic_is_refused_and_reference_is_accepted() {
        let iso = Sym2::isotropic(-2.0);
        assert!(matches!(
            StressBasis::of(&iso),
            Err(BasisError::Isotropic { .. })
        ));
        let b = StressBasis::of_or_reference(&iso, &Sym2::new(1.0, -1.0, 0.0)).unwrap();
        assert!((b.q.0[2] - 1.0).abs() < 1e-15);
        assert_eq!(
            StressBasis::with_reference(&Sym2::isotropic(1.0)),
            Err(BasisError::DegenerateReference)
        );
        assert_eq!(
            StressBasis::of(&Sym2::new(f64::NAN, 0.0, 0.0)),
            Err(BasisError::NonFinite)
        );
    }

    #[test]
    fn finite_stresses_near_overflow_give_a_basis() {
        let big = Sym2::new(-1e308, -1.7e308, 1e308);
        let b = StressBasis::of(&big).unwrap();
        let small = StressBasis::of(&(big * 1e-300)).unwrap();
        assert!((b.s - small.s).norm() < 1e-15);
        let r = StressBasis::with_reference(&Sym2::new(1.7e308, -1.7e308, 0.0)).unwrap();
        assert!((r.q.0[2] - 1.0).abs() < 1e-15);
    }
}
