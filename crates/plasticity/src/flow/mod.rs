//! Plastic flow rules: the [`FlowRule`] trait, its [`Compliance`], the
//! general multi-mechanism rule [`MultiMechanism`] and the calibrated
//! non-coaxial rule [`NonCoaxialRule`].
//!
//! A flow rule maps a stress state `σ` and a stress increment `dσ` to a
//! plastic strain increment `dε_p`. The rules here are *piecewise linear* in
//! `dσ`: the stress-increment space is cut by planes (`M̂_i:dσ = 0`) into
//! cones, and inside each cone `dε_p = C:dσ` with a constant compliance `C`.
//! [`FlowRule::compliance`] returns the `C` of the cone that contains a given
//! loading direction. All tensors are [`Sym2`] values; compliances act on
//! Mandel vectors `[A11, A22, √2·A12]`.
//!
//! The modelling choices (the rule for `dσ_q < 0`, isotropic states, the
//! compliance on the boundary between cones) are argued in [`crate::docs`].

mod compliance;
mod multi;
mod noncoaxial;

pub use compliance::{Compliance, Stiffness};
pub use multi::{Mechanism, MechanismKind, MultiMechanism};
pub use noncoaxial::{NonCoaxialRule, QBranch};

use crate::basis::BasisError;
use crate::tensor::Sym2;

/// Why a flow rule could not be built or evaluated. Each variant names the
/// parameter or argument at fault.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum FlowError {
    /// The canonical basis of the stress state could not be built (isotropic
    /// or non-finite stress).
    #[error(transparent)]
    Basis(#[from] BasisError),
    /// A parameter is NaN or infinite.
    #[error("flow-rule parameter `{name}` is not finite")]
    NonFiniteParameter {
        /// The parameter (`k1`, `n1`, `mechanisms[2].m`, …).
        name: &'static str,
    },
    /// A compliance modulus `K` is negative.
    #[error(
        "flow-rule parameter `{name}` = {value:e} is negative; a plastic modulus K must be ≥ 0"
    )]
    NegativeModulus {
        /// The parameter (`k1`, `k2`, `k`).
        name: &'static str,
        /// Its value.
        value: f64,
    },
    /// A direction parameter (`N̂` or `M̂`) has zero norm, so it has no
    /// direction.
    #[error("flow-rule direction `{name}` has zero norm")]
    ZeroDirection {
        /// The parameter (`n1`, `m1`, `n`, `m`).
        name: &'static str,
    },
    /// The flow direction `N̂1` of the non-coaxial rule has an out-of-plane
    /// (`q̂`) component; it must be in-plane (the rule's definition).
    #[error("flow direction `n1` must be in-plane, but its q̂ component is {q:e}")]
    OutOfPlaneFlowDirection {
        /// The `q̂` component given.
        q: f64,
    },
    /// An argument (`sigma`, `dsigma` or `direction`) is NaN or infinite.
    #[error("argument `{name}` is not finite")]
    NonFiniteArgument {
        /// The argument.
        name: &'static str,
    },
    /// The loading direction given to [`FlowRule::compliance`] is the zero
    /// tensor, which has no direction.
    #[error("the loading direction is the zero tensor")]
    ZeroLoadingDirection,
}

/// A rate-independent plastic flow rule `dε_p = C(σ, dσ̂) : dσ`.
///
/// Implementations are positively homogeneous of degree one in `dσ`
/// (`dε_p(σ, λ·dσ) = λ·dε_p(σ, dσ)` for `λ ≥ 0`), give exactly zero for
/// `dσ = 0`, and never return NaN: undefined cases are errors.
///
/// ```
/// use plasticity::{Components, FlowRule, NonCoaxialRule, Sym2};
/// // K1 = 2, K2 = 0.5; N̂1 along ŝ; M̂1 between ŝ and q̂ (coupling).
/// let rule = NonCoaxialRule::new(
///     2.0,
///     0.5,
///     Components::new(0.0, 1.0, 0.0),
///     Components::new(0.0, 0.8, 0.6),
/// )
/// .unwrap();
/// let sigma = Sym2::new(-0.8, -1.2, 0.0);
/// let dsigma = Sym2::new(0.0, 0.0, 1e-3); // pure shear increment: along q̂ here
/// let de = rule.plastic_strain(&sigma, &dsigma).unwrap();
/// let c = rule.compliance(&sigma, &dsigma).unwrap();
/// assert!((c.apply(&dsigma) - de).norm() < 1e-18);
/// ```
pub trait FlowRule {
    /// The plastic strain increment `dε_p` for the stress increment `dsigma`
    /// at the stress state `sigma`.
    fn plastic_strain(&self, sigma: &Sym2, dsigma: &Sym2) -> Result<Sym2, FlowError>;

    /// The plastic compliance `C` (acting on Mandel vectors) for loading in
    /// `direction` at `sigma`: `dε_p = C:dσ` for every `dσ = λ·direction`
    /// with `λ > 0`. Only the direction of `direction` matters; the zero
    /// tensor is refused ([`FlowError::ZeroLoadingDirection`]).
    fn compliance(&self, sigma: &Sym2, direction: &Sym2) -> Result<Compliance, FlowError>;
}

impl<R: FlowRule + ?Sized> FlowRule for &R {
    fn plastic_strain(&self, sigma: &Sym2, dsigma: &Sym2) -> Result<Sym2, FlowError> {
        (**self).plastic_strain(sigma, dsigma)
    }
    fn compliance(&self, sigma: &Sym2, direction: &Sym2) -> Result<Compliance, FlowError> {
        (**self).compliance(sigma, direction)
    }
}

impl<R: FlowRule + ?Sized> FlowRule for Box<R> {
    fn plastic_strain(&self, sigma: &Sym2, dsigma: &Sym2) -> Result<Sym2, FlowError> {
        (**self).plastic_strain(sigma, dsigma)
    }
    fn compliance(&self, sigma: &Sym2, direction: &Sym2) -> Result<Compliance, FlowError> {
        (**self).compliance(sigma, direction)
    }
}

/// A modulus `K`: finite and `≥ 0`.
fn check_modulus(name: &'static str, k: f64) -> Result<f64, FlowError> {
    if !k.is_finite() {
        Err(FlowError::NonFiniteParameter { name })
    } else if k < 0.0 {
        Err(FlowError::NegativeModulus { name, value: k })
    } else {
        // −0.0 is stored as +0.0 so that a rule prints and saves as given.
        Ok(k + 0.0)
    }
}

/// `v/|v|`, keeping a vector whose norm is already 1 to rounding bit for bit
/// (so that a saved rule loads identically), or an error naming `name`.
fn unit3(name: &'static str, v: [f64; 3]) -> Result<[f64; 3], FlowError> {
    if !v.iter().all(|x| x.is_finite()) {
        return Err(FlowError::NonFiniteParameter { name });
    }
    let norm = |v: [f64; 3]| v[0].hypot(v[1]).hypot(v[2]);
    let mut n = norm(v);
    if n == 0.0 {
        return Err(FlowError::ZeroDirection { name });
    }
    if n.is_infinite() {
        // Finite components whose norm overflows: scale exactly first.
        let v = v.map(|x| x * 2f64.powi(-512));
        n = norm(v);
        return Ok(v.map(|x| x / n));
    }
    if (n - 1.0).abs() <= 4.0 * f64::EPSILON {
        Ok(v)
    } else {
        Ok(v.map(|x| x / n))
    }
}

/// A finite argument, or an error naming it.
fn check_argument(name: &'static str, a: &Sym2) -> Result<(), FlowError> {
    if a.is_finite() {
        Ok(())
    } else {
        Err(FlowError::NonFiniteArgument { name })
    }
}
