//! Coaxial single-mechanism plasticity.

use calib::{FitOptions, ProbeSet, RuleFit, RuleForm, fit_rule};
use plasticity::{Compliance, Components, FlowError, FlowRule, NonCoaxialRule, Sym2};
use serde::{Deserialize, Serialize};

use crate::{BaselineError, Calibrated, in_plane_direction};

/// Classical (coaxial) plasticity with one mechanism:
/// `dε_p = K1·N̂1·<M̂1:dσ>` with `N̂1` and `M̂1` in-plane and `K2 = 0`
/// (`docs/physics.md`). A rotation of the principal stress axes (`dσ_q`) produces no
/// plastic strain at all, and the plastic strain is always coaxial with the
/// stress.
///
/// ```
/// use baselines::CoaxialRule;
/// use plasticity::{Components, FlowRule, Sym2};
/// let rule = CoaxialRule::new(2.0, Components::new(0.3, 1.0, 0.0), Components::new(0.0, 1.0, 0.0))?;
/// let sigma = Sym2::new(-0.8, -1.2, 0.0);
/// let shear = Sym2::new(0.0, 0.0, 1e-3); // along q̂ at this state
/// assert_eq!(rule.plastic_strain(&sigma, &shear)?.norm(), 0.0);
/// # Ok::<(), baselines::BaselineError>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "NonCoaxialRule", into = "NonCoaxialRule")]
pub struct CoaxialRule {
    inner: NonCoaxialRule,
}

impl CoaxialRule {
    /// The rule with modulus `k1` and in-plane directions `n1`, `m1` (frame
    /// components; a non-zero `q` component of `m1` is
    /// [`BaselineError::OutOfPlaneLoadingDirection`], of `n1` a flow error).
    pub fn new(k1: f64, n1: Components, m1: Components) -> Result<CoaxialRule, BaselineError> {
        let m1 = in_plane_direction(m1)?;
        Ok(CoaxialRule {
            inner: NonCoaxialRule::new(k1, 0.0, n1, m1)?,
        })
    }

    /// Fits the rule to the probes of `set` with [`FitOptions::default`].
    pub fn calibrate(set: &ProbeSet) -> Result<Calibrated<CoaxialRule>, BaselineError> {
        Self::calibrate_with(set, &FitOptions::default())
    }

    /// Fits the rule: `N̂1` as for the main model, `g = K1·M̂1` by the hinge
    /// regression on the in-plane stress components only
    /// ([`RuleForm::COAXIAL`]).
    pub fn calibrate_with(
        set: &ProbeSet,
        opts: &FitOptions,
    ) -> Result<Calibrated<CoaxialRule>, BaselineError> {
        let fit: RuleFit = fit_rule(set, RuleForm::COAXIAL, opts)?;
        let rule = &fit.rule;
        let model = CoaxialRule::new(rule.k1(), rule.n1(), rule.m1())?;
        Ok(Calibrated { model, fit })
    }

    /// `K1`.
    pub fn k1(&self) -> f64 {
        self.inner.k1()
    }
    /// `N̂1` (frame components).
    pub fn n1(&self) -> Components {
        self.inner.n1()
    }
    /// `M̂1` (frame components, `q = 0`).
    pub fn m1(&self) -> Components {
        self.inner.m1()
    }
    /// The same rule as a [`NonCoaxialRule`] with `K2 = 0` and `m1_q = 0`.
    pub fn as_non_coaxial(&self) -> NonCoaxialRule {
        self.inner
    }
}

impl FlowRule for CoaxialRule {
    fn plastic_strain(&self, sigma: &Sym2, dsigma: &Sym2) -> Result<Sym2, FlowError> {
        self.inner.plastic_strain(sigma, dsigma)
    }
    fn compliance(&self, sigma: &Sym2, direction: &Sym2) -> Result<Compliance, FlowError> {
        self.inner.compliance(sigma, direction)
    }
}

impl TryFrom<NonCoaxialRule> for CoaxialRule {
    type Error = BaselineError;
    /// A non-coaxial rule that is coaxial: `K2 = 0` and `m1_q = 0`.
    fn try_from(r: NonCoaxialRule) -> Result<CoaxialRule, BaselineError> {
        if r.k2() != 0.0 {
            return Err(BaselineError::NonZeroK2 { k2: r.k2() });
        }
        CoaxialRule::new(r.k1(), r.n1(), r.m1())
    }
}

impl From<CoaxialRule> for NonCoaxialRule {
    fn from(r: CoaxialRule) -> NonCoaxialRule {
        r.inner
    }
}
