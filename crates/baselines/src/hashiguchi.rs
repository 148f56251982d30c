//! Tsutsumi & Hashiguchi (2005) as the source paper characterises it.

use calib::{FitOptions, ProbeSet, RuleForm, fit_rule};
use plasticity::{Compliance, Components, FlowError, FlowRule, NonCoaxialRule, Sym2};
use serde::{Deserialize, Serialize};

use crate::{BaselineError, Calibrated, in_plane_direction};

/// The model of Tsutsumi & Hashiguchi (2005) as the source paper
/// characterises it (`docs/physics.md`): the two terms of the non-coaxial rule,
/// `dε_p = K1·N̂1·<M̂1:dσ> + K2·dσ_q`, but with the yield direction `M̂1`
/// forced in-plane (`m1_q = 0`), so that out-of-plane stress increments
/// cause out-of-plane plastic strain (`K2`) and no in-plane plastic strain.
///
/// ```
/// use baselines::HashiguchiRule;
/// use plasticity::{Components, FlowRule, StressBasis, Sym2};
/// let rule = HashiguchiRule::new(2.0, 0.5, Components::new(0.3, 1.0, 0.0), Components::new(0.0, 1.0, 0.0))?;
/// let sigma = Sym2::new(-0.8, -1.2, 0.0);
/// let basis = StressBasis::of(&sigma)?;
/// let de = rule.plastic_strain(&sigma, &basis.q.tensor())?; // a unit dσ along q̂
/// let c = basis.components(&de);
/// assert_eq!((c.d, c.s), (0.0, 0.0));
/// assert!((c.q - 0.5).abs() < 1e-15);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "NonCoaxialRule", into = "NonCoaxialRule")]
pub struct HashiguchiRule {
    inner: NonCoaxialRule,
}

impl HashiguchiRule {
    /// The rule with moduli `k1, k2`, flow direction `n1` (in-plane) and
    /// loading direction `m1` (in-plane: a non-zero `q` component is
    /// [`BaselineError::OutOfPlaneLoadingDirection`]).
    pub fn new(
        k1: f64,
        k2: f64,
        n1: Components,
        m1: Components,
    ) -> Result<HashiguchiRule, BaselineError> {
        let m1 = in_plane_direction(m1)?;
        Ok(HashiguchiRule {
            inner: NonCoaxialRule::new(k1, k2, n1, m1)?,
        })
    }

    /// Fits the rule to the probes of `set` with [`FitOptions::default`].
    pub fn calibrate(set: &ProbeSet) -> Result<Calibrated<HashiguchiRule>, BaselineError> {
        Self::calibrate_with(set, &FitOptions::default())
    }

    /// Fits the rule like the main model, with the hinge regression on the
    /// in-plane stress components only ([`RuleForm::IN_PLANE_LOADING`]).
    pub fn calibrate_with(
        set: &ProbeSet,
        opts: &FitOptions,
    ) -> Result<Calibrated<HashiguchiRule>, BaselineError> {
        let fit = fit_rule(set, RuleForm::IN_PLANE_LOADING, opts)?;
        let model = HashiguchiRule::try_from(fit.rule)?;
        Ok(Calibrated { model, fit })
    }

    /// `K1`.
    pub fn k1(&self) -> f64 {
        self.inner.k1()
    }
    /// `K2`.
    pub fn k2(&self) -> f64 {
        self.inner.k2()
    }
    /// `N̂1` (frame components).
    pub fn n1(&self) -> Components {
        self.inner.n1()
    }
    /// `M̂1` (frame components, `q = 0`).
    pub fn m1(&self) -> Components {
        self.inner.m1()
    }
    /// The same rule as a [`NonCoaxialRule`] with `m1_q = 0`.
    pub fn as_non_coaxial(&self) -> NonCoaxialRule {
        self.inner
    }
}

impl FlowRule for HashiguchiRule {
    fn plastic_strain(&self, sigma: &Sym2, dsigma: &Sym2) -> Result<Sym2, FlowError> {
        self.inner.plastic_strain(sigma, dsigma)
    }
    fn compliance(&self, sigma: &Sym2, direction: &Sym2) -> Result<Compliance, FlowError> {
        self.inner.compliance(sigma, direction)
    }
}

impl TryFrom<NonCoaxialRule> for HashiguchiRule {
    type Error = BaselineError;
    /// A non-coaxial rule whose `M̂1` is in-plane.
    fn try_from(r: NonCoaxialRule) -> Result<HashiguchiRule, BaselineError> {
        HashiguchiRule::new(r.k1(), r.k2(), r.n1(), r.m1())
    }
}

impl From<HashiguchiRule> for NonCoaxialRule {
    fn from(r: HashiguchiRule) -> NonCoaxialRule {
        r.inner
    }
}
