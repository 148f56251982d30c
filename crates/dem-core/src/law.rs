//! The linear frictional contact law of two discs and the integration
//! parameters.
//!
//! Sign conventions, written once:
//! - the contact normal `n` is the unit vector from the centre of disc `a` to
//!   the centre of (the image of) disc `b`; the tangent is `t = e_z × n`;
//! - the overlap `δ = r_a + r_b − |l|` is positive in contact (`l` the branch
//!   vector from `a` to `b`); a pair with `δ ≤ 0` carries nothing and loses its
//!   history;
//! - forces are stored as the force that `a` exerts on `b`: the normal part
//!   `f_n·n` with `f_n = k_n·δ ≥ 0` (repulsive, cohesionless) and the
//!   tangential part `f_t·t`; `a` receives the opposite.

use bincode::{Decode, Encode};
use serde::{Deserialize, Serialize};

/// How a contact resists sliding during a stage.
#[derive(Debug, Clone, Copy, PartialEq, Encode, Decode, Serialize, Deserialize)]
pub enum Friction {
    /// No tangential force at all (`μ = 0`): the tangential spring is not integrated.
    Frictionless,
    /// Coulomb friction `|f_t| ≤ μ·f_n` with `μ > 0`.
    Coulomb(f64),
    /// Sliding suppressed (`μ = ∞`): the tangential spring is never capped.
    NoSliding,
}

impl Friction {
    /// From a friction coefficient: 0 is [`Friction::Frictionless`], `∞` is
    /// [`Friction::NoSliding`]. Negative or NaN values are refused.
    pub fn from_mu(mu: f64) -> Option<Friction> {
        if mu.is_nan() || mu < 0.0 {
            None
        } else if mu == 0.0 {
            Some(Friction::Frictionless)
        } else if mu.is_infinite() {
            Some(Friction::NoSliding)
        } else {
            Some(Friction::Coulomb(mu))
        }
    }

    /// The coefficient `μ` (0 or `∞` for the limits).
    pub fn mu(&self) -> f64 {
        match *self {
            Friction::Frictionless => 0.0,
            Friction::Coulomb(mu) => mu,
            Friction::NoSliding => f64::INFINITY,
        }
    }
}

/// The linear spring contact law (`docs/physics.md`): `k_n = k_t = E·2r_a r_b/(r_a + r_b)`.
#[derive(Debug, Clone, Copy, PartialEq, Encode, Decode, Serialize, Deserialize)]
pub struct ContactLaw {
    /// Contact modulus `E` (force per length, per unit thickness).
    pub young: f64,
    /// Ratio `k_t/k_n` (1 in the study).
    pub stiffness_ratio: f64,
    /// Friction of the current stage; applies to every contact, new or old.
    pub friction: Friction,
}

impl ContactLaw {
    /// Normal stiffness of a pair, `E·2r_a r_b/(r_a + r_b)`.
    #[inline(always)]
    pub fn normal_stiffness(&self, ra: f64, rb: f64) -> f64 {
        self.young * 2.0 * ra * rb / (ra + rb)
    }

    /// The stiffest contact possible between discs of radius at most `r_max`:
    /// `E·r_max`.
    pub fn max_stiffness(&self, r_max: f64) -> f64 {
        self.young * r_max * self.stiffness_ratio.max(1.0)
    }
}

/// Parameters of the time integration and the neighbour search.
#[derive(Debug, Clone, Copy, PartialEq, Encode, Decode, Serialize, Deserialize)]
pub struct Params {
    /// The contact law.
    pub law: ContactLaw,
    /// Time step.
    pub dt: f64,
    /// Cundall local damping factor `λ` (0 = undamped; YADE's default 0.2).
    pub damping: f64,
    /// Verlet skin: pairs closer than `r_a + r_b + skin` are tracked; the list
    /// is rebuilt when a disc may have moved half of it.
    pub skin: f64,
}

/// The critical time step `sqrt(m_min/k_max)` (`docs/physics.md`) for discs of
/// smallest mass `m_min` and largest radius `r_max`.
pub fn critical_time_step(law: &ContactLaw, m_min: f64, r_max: f64) -> f64 {
    (m_min / law.max_stiffness(r_max)).sqrt()
}
