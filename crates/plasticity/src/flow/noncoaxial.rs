//! The calibrated non-coaxial rule `dε_p = K1·N̂1·<M̂1:dσ> + K2·dσ_q`.

use super::{
    Compliance, FlowError, FlowRule, Mechanism, MechanismKind, MultiMechanism, check_argument,
    check_modulus, unit3,
};
use crate::basis::{Components, StressBasis};
use crate::tensor::Sym2;

/// Which half of stress-increment space an increment lies in, by the sign of
/// its out-of-plane component `dσ_q = dσ:q̂`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum QBranch {
    /// `dσ_q ≥ 0`: the half covered by the probes, where the rule's
    /// parameters are read as given.
    NonNegative,
    /// `dσ_q < 0`: the mirror image of the probed half.
    Negative,
}

impl QBranch {
    /// The branch of an increment with out-of-plane component `dsigma_q`
    /// (`0` and `−0` belong to [`QBranch::NonNegative`]).
    pub fn of(dsigma_q: f64) -> QBranch {
        if dsigma_q < 0.0 {
            QBranch::Negative
        } else {
            QBranch::NonNegative
        }
    }

    /// `+1` or `−1`.
    pub fn sign(self) -> f64 {
        match self {
            QBranch::NonNegative => 1.0,
            QBranch::Negative => -1.0,
        }
    }
}

/// The calibrated double-mechanism rule of the source paper (its Eq. 12; `docs/conventions.md`):
///
/// `dε_p = K1·N̂1·<M̂1:dσ> + K2·dσ_q`, with `dσ_q = (dσ:q̂)·q̂`,
///
/// whose directions are given by their components in the `(d̂, ŝ, q̂)` frame
/// of the current stress ([`StressBasis::of`]), so that they turn with the
/// stress: the rule is objective. `N̂1` is in-plane (its `q̂` component must be
/// zero, else [`FlowError::OutOfPlaneFlowDirection`]); `M̂1` may have a `q̂`
/// component `m1.q`, the coupling by which a rotation of the principal stress
/// axes produces in-plane plastic strain.
///
/// **Increments with `dσ_q < 0`.** The parameters are fitted on the probed
/// half `dσ_q ≥ 0`. The other half is its mirror image: the reflection
/// `x → −x` of a coaxial state flips `dσ_q` and keeps `dσ_d, dσ_s`, so the
/// in-plane plastic strain must be *even* in `dσ_q` and the out-of-plane
/// strain *odd*. The rule is therefore evaluated as
///
/// `M̂1:dσ := m1_d·dσ_d + m1_s·dσ_s + m1_q·|dσ_q|` (even), `K2·dσ_q` (odd),
///
/// which is the fitted rule on `dσ_q ≥ 0` and, for every state, makes the
/// rule objective under reflections as well as rotations (see
/// [`crate::docs`]). It is continuous across `dσ_q = 0`; its compliance
/// jumps there when `m1_q ≠ 0` and mechanism 1 is active.
///
/// **Isotropic states.** [`FlowRule`] builds the frame with
/// [`StressBasis::of`], which refuses a stress whose deviatoric direction is
/// not resolved ([`crate::ISOTROPY_THRESHOLD`]); the error is
/// [`FlowError::Basis`]. To evaluate the rule there anyway, pass a frame
/// built with a caller-chosen deviatoric direction to the `*_in` methods:
///
/// ```
/// use plasticity::{Components, FlowRule, NonCoaxialRule, StressBasis, Sym2};
/// let rule = NonCoaxialRule::new(
///     2.0,
///     0.5,
///     Components::new(0.3, 1.0, 0.0), // N̂1 (normalised on construction)
///     Components::new(0.0, 0.8, 0.6), // M̂1
/// )?;
/// let iso = Sym2::isotropic(-1.0);
/// let de = Sym2::new(0.0, -1e-3, 0.0);
/// assert!(rule.plastic_strain(&iso, &de).is_err());
/// // The direction of the previous loading (y compressed) as the reference.
/// let frame = StressBasis::of_or_reference(&iso, &Sym2::new(1.0, -1.0, 0.0))?;
/// let eps = rule.plastic_strain_in(&frame, &de)?;
/// assert!(eps.norm() > 0.0);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(try_from = "RawNonCoaxialRule", into = "RawNonCoaxialRule")
)]
pub struct NonCoaxialRule {
    k1: f64,
    k2: f64,
    n1: Components,
    m1: Components,
}

impl NonCoaxialRule {
    /// The rule with moduli `k1, k2` (finite, `≥ 0`; strain per unit stress)
    /// and directions `n1, m1` in the `(d̂, ŝ, q̂)` frame (finite, non-zero;
    /// normalised, a vector already of unit norm to rounding being kept as it
    /// is). `n1.q` must be zero: use [`Components::in_plane`] to drop it.
    pub fn new(
        k1: f64,
        k2: f64,
        n1: Components,
        m1: Components,
    ) -> Result<NonCoaxialRule, FlowError> {
        let k1 = check_modulus("k1", k1)?;
        let k2 = check_modulus("k2", k2)?;
        let [nd, ns, nq] = unit3("n1", n1.to_array())?;
        if nq != 0.0 {
            return Err(FlowError::OutOfPlaneFlowDirection { q: n1.q });
        }
        let [md, ms, mq] = unit3("m1", m1.to_array())?;
        Ok(NonCoaxialRule {
            k1,
            k2,
            n1: Components::new(nd, ns, 0.0),
            m1: Components::new(md, ms, mq),
        })
    }

    /// The rule of moduli made dimensionless by the stiffness scale
    /// `kbar = E·r̄` (as the fit's rows store them): `K1 = k1_kbar/kbar`,
    /// `K2 = max(k2_kbar, 0)/kbar` (a negative fitted slope is no
    /// mechanism), `N̂1` in the plane (its `q` dropped) and `M̂1` as given,
    /// both `[d, s, q]`.
    pub fn from_scaled(
        kbar: f64,
        k1_kbar: f64,
        k2_kbar: f64,
        n1: [f64; 3],
        m1: [f64; 3],
    ) -> Result<NonCoaxialRule, FlowError> {
        NonCoaxialRule::new(
            k1_kbar / kbar,
            k2_kbar.max(0.0) / kbar,
            Components::new(n1[0], n1[1], 0.0),
            Components::new(m1[0], m1[1], m1[2]),
        )
    }

    /// The modulus `K1` of the in-plane loading mechanism.
    pub fn k1(&self) -> f64 {
        self.k1
    }
    /// The modulus `K2` of the out-of-plane mechanism.
    pub fn k2(&self) -> f64 {
        self.k2
    }
    /// The unit flow direction `N̂1` in the `(d̂, ŝ, q̂)` frame (`q = 0`).
    pub fn n1(&self) -> Components {
        self.n1
    }
    /// The unit loading direction `M̂1` in the `(d̂, ŝ, q̂)` frame, as fitted on
    /// the half `dσ_q ≥ 0`.
    pub fn m1(&self) -> Components {
        self.m1
    }

    /// `M̂1` as it acts on the half `branch`: `(m1_d, m1_s, ±m1_q)`.
    pub fn m1_on(&self, branch: QBranch) -> Components {
        Components::new(self.m1.d, self.m1.s, self.m1.q * branch.sign())
    }

    /// The loading measure of mechanism 1,
    /// `m1_d·dσ_d + m1_s·dσ_s + m1_q·|dσ_q|` (even in `dσ_q`).
    pub fn loading(&self, dsigma: &Components) -> f64 {
        self.m1.d * dsigma.d + self.m1.s * dsigma.s + self.m1.q * dsigma.q.abs()
    }

    /// The plastic strain increment in frame components, for an increment in
    /// frame components: `(K1·<L>·n1_d, K1·<L>·n1_s, K2·dσ_q)` with `L` the
    /// [`NonCoaxialRule::loading`].
    pub fn plastic_strain_components(&self, dsigma: &Components) -> Components {
        let e1 = self.k1 * self.loading(dsigma).max(0.0);
        Components::new(e1 * self.n1.d, e1 * self.n1.s, self.k2 * dsigma.q)
    }

    /// The compliance in frame components (rows and columns `d, s, q`) for
    /// loading along `direction` (frame components, any non-zero length):
    /// `K1·n1⊗m1_on(branch)` if mechanism 1 is active, plus `K2·q̂⊗q̂`. The
    /// branch is [`QBranch::of`]`(direction.q)`; mechanism 1 is active where
    /// its loading measure is strictly positive.
    pub fn compliance_components(&self, direction: &Components) -> [[f64; 3]; 3] {
        let m = self.m1_on(QBranch::of(direction.q));
        let active = m.dot(direction) > 0.0;
        let n = self.n1.to_array();
        let m = m.to_array();
        let mut c: [[f64; 3]; 3] = std::array::from_fn(|i| {
            std::array::from_fn(|j| if active { self.k1 * n[i] * m[j] } else { 0.0 })
        });
        c[2][2] += self.k2;
        c
    }

    /// [`FlowRule::plastic_strain`] in a given frame (for instance one built
    /// with a reference direction at an isotropic state).
    pub fn plastic_strain_in(&self, basis: &StressBasis, dsigma: &Sym2) -> Result<Sym2, FlowError> {
        check_argument("dsigma", dsigma)?;
        let c = basis.components(dsigma);
        Ok(basis.tensor(&self.plastic_strain_components(&c)))
    }

    /// [`FlowRule::compliance`] in a given frame.
    pub fn compliance_in(
        &self,
        basis: &StressBasis,
        direction: &Sym2,
    ) -> Result<Compliance, FlowError> {
        check_argument("direction", direction)?;
        let u = direction
            .direction()
            .ok_or(FlowError::ZeroLoadingDirection)?;
        let frame = self.compliance_components(&basis.components(&u));
        Ok(Compliance::from_frame(basis, &frame))
    }

    /// The same rule at one state, as a [`MultiMechanism`] in absolute
    /// components valid on the half `branch`: mechanism 1
    /// ([`MechanismKind::Loading`]) with `N̂1` and `M̂1` of
    /// [`NonCoaxialRule::m1_on`], and mechanism 2 ([`MechanismKind::Linear`])
    /// with `M̂2 = N̂2 = q̂`. On [`QBranch::NonNegative`] this is the
    /// study's double-mechanism form.
    pub fn multi_mechanism(
        &self,
        basis: &StressBasis,
        branch: QBranch,
    ) -> Result<MultiMechanism, FlowError> {
        let n1 = basis.tensor(&self.n1);
        let m1 = basis.tensor(&self.m1_on(branch));
        let q = basis.q.tensor();
        Ok(MultiMechanism::new(vec![
            Mechanism::new(self.k1, n1, m1, MechanismKind::Loading)?,
            Mechanism::new(self.k2, q, q, MechanismKind::Linear)?,
        ]))
    }
}

impl FlowRule for NonCoaxialRule {
    fn plastic_strain(&self, sigma: &Sym2, dsigma: &Sym2) -> Result<Sym2, FlowError> {
        let basis = StressBasis::of(sigma)?;
        self.plastic_strain_in(&basis, dsigma)
    }

    fn compliance(&self, sigma: &Sym2, direction: &Sym2) -> Result<Compliance, FlowError> {
        let basis = StressBasis::of(sigma)?;
        self.compliance_in(&basis, direction)
    }
}

/// The stored form of a [`NonCoaxialRule`], validated on loading.
#[cfg(feature = "serde")]
#[derive(Clone, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct RawNonCoaxialRule {
    k1: f64,
    k2: f64,
    n1: Components,
    m1: Components,
}

#[cfg(feature = "serde")]
impl TryFrom<RawNonCoaxialRule> for NonCoaxialRule {
    type Error = FlowError;
    fn try_from(r: RawNonCoaxialRule) -> Result<NonCoaxialRule, FlowError> {
        NonCoaxialRule::new(r.k1, r.k2, r.n1, r.m1)
    }
}

#[cfg(feature = "serde")]
impl From<NonCoaxialRule> for RawNonCoaxialRule {
    fn from(r: NonCoaxialRule) -> RawNonCoaxialRule {
        RawNonCoaxialRule {
            k1: r.k1,
            k2: r.k2,
            n1: r.n1,
            m1: r.m1,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rule() -> NonCoaxialRule {
        NonCoaxialRule::new(
            2.0,
            0.5,
            Components::new(0.6, 0.8, 0.0),
            Components::new(0.0, 0.8, 0.6),
        )
        .unwrap()
    }

    #[test]
    fn parameters_are_checked_and_named() {
        let n = Components::new(0.0, 1.0, 0.0);
        assert_eq!(
            NonCoaxialRule::new(1.0, -0.1, n, n),
            Err(FlowError::NegativeModulus {
                name: "k2",
                value: -0.1
            })
        );
        assert_eq!(
            NonCoaxialRule::new(f64::INFINITY, 0.1, n, n),
            Err(FlowError::NonFiniteParameter { name: "k1" })
        );
        assert_eq!(
            NonCoaxialRule::new(1.0, 0.1, Components::default(), n),
            Err(FlowError::ZeroDirection { name: "n1" })
        );
        assert_eq!(
            NonCoaxialRule::new(1.0, 0.1, n, Components::new(f64::NAN, 0.0, 0.0)),
            Err(FlowError::NonFiniteParameter { name: "m1" })
        );
        assert_eq!(
            NonCoaxialRule::new(1.0, 0.1, Components::new(0.0, 1.0, 1e-20), n),
            Err(FlowError::OutOfPlaneFlowDirection { q: 1e-20 })
        );
        // Directions are normalised; K of −0 is stored as +0.
        let r = NonCoaxialRule::new(-0.0, 1.0, Components::new(0.0, 2.0, 0.0), n).unwrap();
        assert_eq!(r.n1(), n);
        assert!(r.k1().is_sign_positive());
    }

    #[test]
    fn canonical_state_pure_rotation_of_axes() {
        // σxy = 0, y more compressed: q̂ is the pure shear [0, 0, 1].
        let sigma = Sym2::new(-0.8, -1.2, 0.0);
        let r = rule();
        let dq = 1e-3 * std::f64::consts::FRAC_1_SQRT_2; // dσ_q = 1e-3
        let up = r.plastic_strain(&sigma, &Sym2::new(0.0, 0.0, dq)).unwrap();
        let down = r.plastic_strain(&sigma, &Sym2::new(0.0, 0.0, -dq)).unwrap();
        // In-plane: K1·N̂1·m1_q·|dσ_q| = 2·0.6e-3·(0.6 d̂ + 0.8 ŝ), for both signs.
        let b = StressBasis::of(&sigma).unwrap();
        let (cu, cd) = (b.components(&up), b.components(&down));
        assert!((cu.d - 2.0 * 0.6e-3 * 0.6).abs() < 1e-18);
        assert!((cu.s - 2.0 * 0.6e-3 * 0.8).abs() < 1e-18);
        assert!((cu.q - 0.5e-3).abs() < 1e-18);
        assert_eq!((cd.d, cd.s), (cu.d, cu.s));
        assert!((cd.q + 0.5e-3).abs() < 1e-18);
    }

    #[test]
    fn isotropic_state_is_an_error_not_nan() {
        let r = rule();
        let iso = Sym2::isotropic(-3.0);
        let d = Sym2::new(0.0, -1.0, 0.0);
        assert!(matches!(
            r.plastic_strain(&iso, &d),
            Err(FlowError::Basis(crate::BasisError::Isotropic { .. }))
        ));
        assert!(matches!(
            r.compliance(&iso, &d),
            Err(FlowError::Basis(crate::BasisError::Isotropic { .. }))
        ));
        assert_eq!(
            r.plastic_strain(&Sym2::new(-1.0, -2.0, 0.0), &Sym2::new(f64::NAN, 0.0, 0.0)),
            Err(FlowError::NonFiniteArgument { name: "dsigma" })
        );
    }
}
