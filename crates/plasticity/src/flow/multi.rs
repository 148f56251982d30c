//! The general multi-mechanism flow rule `dε_p = Σ K_i·N̂_i·[M̂_i:dσ]`.

use super::{Compliance, FlowError, FlowRule, check_argument, check_modulus, unit3};
use crate::tensor::{Mandel, Sym2};

/// How a mechanism responds to its loading measure `x = M̂:dσ`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum MechanismKind {
    /// Active only in loading: the Macaulay bracket `<x> = max(x, 0)`
    /// (mechanism 1 of the double-mechanism rule, a yield mechanism).
    Loading,
    /// Active in both senses: the plain bracket `(x) = x` (mechanism 2 of
    /// the double-mechanism rule, the out-of-plane mechanism `K2·dσ_q`).
    Linear,
}

impl MechanismKind {
    /// The bracket of this kind applied to `x`.
    pub fn bracket(self, x: f64) -> f64 {
        match self {
            MechanismKind::Loading => x.max(0.0),
            MechanismKind::Linear => x,
        }
    }

    /// True when a mechanism of this kind is active for loading measure `x`
    /// (for [`MechanismKind::Loading`]: strictly `x > 0`; on the plane
    /// `x = 0` both choices give the same strain).
    pub fn is_active(self, x: f64) -> bool {
        match self {
            MechanismKind::Loading => x > 0.0,
            MechanismKind::Linear => true,
        }
    }
}

/// One plastic mechanism `K·N̂·[M̂:dσ]`: a modulus `K ≥ 0`, a flow direction
/// `N̂` and a loading direction `M̂` (unit tensors, absolute `x, y`
/// components), and a [`MechanismKind`].
///
/// ```
/// use plasticity::{Mechanism, MechanismKind, Sym2};
/// let n = Sym2::new(1.0, -1.0, 0.0); // normalised on construction
/// let m = Sym2::new(0.0, -1.0, 0.0);
/// let mech = Mechanism::new(3.0, n, m, MechanismKind::Loading).unwrap();
/// assert!((mech.n().norm() - 1.0).abs() < 1e-15);
/// // Loading along M̂ produces strain along N̂; unloading produces none.
/// let de = mech.plastic_strain(&Sym2::new(0.0, -1e-3, 0.0));
/// assert!((de - mech.n() * 3e-3).norm() < 1e-18);
/// assert_eq!(mech.plastic_strain(&Sym2::new(0.0, 1e-3, 0.0)).norm(), 0.0);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(try_from = "RawMechanism", into = "RawMechanism")
)]
pub struct Mechanism {
    k: f64,
    n: Sym2,
    m: Sym2,
    kind: MechanismKind,
}

impl Mechanism {
    /// A mechanism with modulus `k` (finite, `≥ 0`), flow direction `n` and
    /// loading direction `m` (tensor components; finite and non-zero, they
    /// are normalised — a tensor already of unit norm to rounding is kept as
    /// it is).
    pub fn new(k: f64, n: Sym2, m: Sym2, kind: MechanismKind) -> Result<Mechanism, FlowError> {
        let k = check_modulus("k", k)?;
        let n = Sym2::from_mandel(Mandel(unit3("n", n.mandel().0)?));
        let m = Sym2::from_mandel(Mandel(unit3("m", m.mandel().0)?));
        Ok(Mechanism { k, n, m, kind })
    }

    /// The modulus `K` (strain per unit stress).
    pub fn k(&self) -> f64 {
        self.k
    }
    /// The unit flow direction `N̂` (tensor components).
    pub fn n(&self) -> Sym2 {
        self.n
    }
    /// The unit loading direction `M̂` (tensor components).
    pub fn m(&self) -> Sym2 {
        self.m
    }
    /// The kind of bracket.
    pub fn kind(&self) -> MechanismKind {
        self.kind
    }

    /// The loading measure `M̂:dσ`.
    pub fn loading(&self, dsigma: &Sym2) -> f64 {
        self.m.mandel().dot(&dsigma.mandel())
    }

    /// This mechanism's plastic strain `K·N̂·[M̂:dσ]`.
    pub fn plastic_strain(&self, dsigma: &Sym2) -> Sym2 {
        self.n * (self.k * self.kind.bracket(self.loading(dsigma)))
    }

    /// `K·N̂⊗M̂` if the mechanism is active for loading along `direction`,
    /// else zero.
    pub fn compliance(&self, direction: &Sym2) -> Compliance {
        if self.kind.is_active(self.loading(direction)) {
            Compliance::outer(&self.n, &self.m) * self.k
        } else {
            Compliance::ZERO
        }
    }
}

/// The general multi-mechanism rule `dε_p = Σ_i K_i·N̂_i·[M̂_i:dσ]` (Eq. 6–9
/// of the source paper), with every direction in absolute `x, y` components.
///
/// Its mechanisms are fixed tensors, so it describes the response at one
/// stress state: the `sigma` argument of [`FlowRule`] is checked for
/// finiteness and otherwise not used. (Build it for a state from a rule
/// stated in the frame of the stress with [`crate::NonCoaxialRule::multi_mechanism`].)
///
/// ```
/// use plasticity::{FlowRule, Mechanism, MechanismKind, MultiMechanism, Sym2};
/// let shear = Sym2::new(0.0, 0.0, 1.0);
/// let rule = MultiMechanism::new(vec![
///     Mechanism::new(1.0, Sym2::new(1.0, -1.0, 0.0), Sym2::new(1.0, -1.0, 0.0), MechanismKind::Loading)?,
///     Mechanism::new(0.5, shear, shear, MechanismKind::Linear)?,
/// ]);
/// let sigma = Sym2::new(-0.8, -1.2, 0.0);
/// // The linear mechanism answers a shear increment of either sign.
/// let de = rule.plastic_strain(&sigma, &Sym2::new(0.0, 0.0, -1e-3))?;
/// assert!((de.xy + 0.5e-3).abs() < 1e-18);
/// # Ok::<(), plasticity::FlowError>(())
/// ```
#[derive(Debug, Clone, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct MultiMechanism {
    /// The mechanisms, each valid by construction.
    pub mechanisms: Vec<Mechanism>,
}

impl MultiMechanism {
    /// A rule from its mechanisms (none: no plastic strain).
    pub fn new(mechanisms: Vec<Mechanism>) -> MultiMechanism {
        MultiMechanism { mechanisms }
    }

    /// `Σ K_i·N̂_i·[M̂_i:dσ]`, without the argument checks of [`FlowRule`].
    pub fn plastic_strain_of(&self, dsigma: &Sym2) -> Sym2 {
        self.mechanisms
            .iter()
            .fold(Sym2::ZERO, |acc, m| acc + m.plastic_strain(dsigma))
    }

    /// `Σ_active K_i·N̂_i⊗M̂_i` for loading along `direction`, without the
    /// argument checks of [`FlowRule`].
    pub fn compliance_of(&self, direction: &Sym2) -> Compliance {
        self.mechanisms
            .iter()
            .fold(Compliance::ZERO, |acc, m| acc + m.compliance(direction))
    }
}

impl FlowRule for MultiMechanism {
    fn plastic_strain(&self, sigma: &Sym2, dsigma: &Sym2) -> Result<Sym2, FlowError> {
        check_argument("sigma", sigma)?;
        check_argument("dsigma", dsigma)?;
        Ok(self.plastic_strain_of(dsigma))
    }

    fn compliance(&self, sigma: &Sym2, direction: &Sym2) -> Result<Compliance, FlowError> {
        check_argument("sigma", sigma)?;
        check_argument("direction", direction)?;
        let u = direction
            .direction()
            .ok_or(FlowError::ZeroLoadingDirection)?;
        Ok(self.compliance_of(&u))
    }
}

/// The stored form of a [`Mechanism`], validated on loading.
#[cfg(feature = "serde")]
#[derive(Clone, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct RawMechanism {
    k: f64,
    n: Sym2,
    m: Sym2,
    kind: MechanismKind,
}

#[cfg(feature = "serde")]
impl TryFrom<RawMechanism> for Mechanism {
    type Error = FlowError;
    fn try_from(r: RawMechanism) -> Result<Mechanism, FlowError> {
        Mechanism::new(r.k, r.n, r.m, r.kind)
    }
}

#[cfg(feature = "serde")]
impl From<Mechanism> for RawMechanism {
    fn from(m: Mechanism) -> RawMechanism {
        RawMechanism {
            k: m.k,
            n: m.n,
            m: m.m,
            kind: m.kind,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bad_parameters_are_named() {
        let t = Sym2::new(1.0, 0.0, 0.0);
        let l = MechanismKind::Loading;
        assert_eq!(
            Mechanism::new(-1.0, t, t, l),
            Err(FlowError::NegativeModulus {
                name: "k",
                value: -1.0
            })
        );
        assert_eq!(
            Mechanism::new(f64::NAN, t, t, l),
            Err(FlowError::NonFiniteParameter { name: "k" })
        );
        assert_eq!(
            Mechanism::new(1.0, Sym2::ZERO, t, l),
            Err(FlowError::ZeroDirection { name: "n" })
        );
        assert_eq!(
            Mechanism::new(1.0, t, Sym2::new(f64::INFINITY, 0.0, 0.0), l),
            Err(FlowError::NonFiniteParameter { name: "m" })
        );
    }

    #[test]
    fn zero_direction_compliance_is_refused() {
        let rule = MultiMechanism::default();
        let s = Sym2::new(-1.0, -2.0, 0.0);
        assert_eq!(
            rule.compliance(&s, &Sym2::ZERO),
            Err(FlowError::ZeroLoadingDirection)
        );
        assert_eq!(rule.plastic_strain(&s, &Sym2::ZERO), Ok(Sym2::ZERO));
    }
}
