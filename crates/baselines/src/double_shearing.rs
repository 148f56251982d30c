//! Double shearing (Mehrabadi & Cowin 1978): a fixed proportion between the
//! principal plastic strain increments.

use calib::{FitError, FitOptions, ProbeSet, RANK_TOLERANCE, SlopeFit, fit_slope};
use plasticity::{Components, StressBasis, Sym2};
use serde::{Deserialize, Serialize};

use crate::{BaselineError, Calibrated};

/// The kinematic relation of double shearing (`docs/physics.md`):
///
/// `dε1 + dε2 = A·(dε1 − dε2)·cos 2δ`,
///
/// with `dε1 ≥ dε2` the principal plastic strain increments and `δ` the
/// angle from the principal axis of the algebraically larger principal
/// stress `σ1` (tension positive, so the least compressive one) to that of
/// `dε1` (`tan 2δ = 2·dε_xy/(dε_xx − dε_yy)` in the stress's principal
/// frame). `A` is a constant of the material (it stands for its friction
/// and dilatancy angles); `A > 0` is dilatant.
///
/// **In the frame of the stress.** `dε1 + dε2 = tr dε = √2·dε_d` and
/// `(dε1 − dε2)·cos 2δ = dε_11 − dε_22` in the stress's principal frame
/// `= √2·dε_s` (`ŝ` points along `σ1`), so the relation reads
/// `dε_p,d = A·dε_p,s`: it fixes the volumetric part of the plastic strain
/// from its coaxial deviatoric part, and leaves the non-coaxial part
/// `dε_p,q` and the magnitude free.
///
/// **Prediction (the choice made for scoring).** Double shearing is not a
/// flow rule: it does not say how much plastic strain a stress increment
/// causes, so it does not implement [`plasticity::FlowRule`]. For a probe it
/// predicts the plastic strain whose deviatoric parts (`dε_s`, `dε_q`) are
/// the measured ones and whose volumetric part follows from the relation:
/// `(A·dε_s, dε_s, dε_q)` ([`DoubleShearing::predict_components`]). Its
/// error under the common measure is thus the error of the relation alone
/// (`|dε_d − A·dε_s|` against `|dε_p|`), which is what double shearing
/// claims. It has measured information the flow rules do not get, so its
/// score is a test of its relation, shown beside the rules' scores, not a
/// like-for-like ranking.
///
/// ```
/// use baselines::DoubleShearing;
/// use plasticity::{StressBasis, Sym2};
/// let ds = DoubleShearing::new(0.4)?;
/// let basis = StressBasis::of(&Sym2::new(-0.8, -1.2, 0.0))?;
/// // A measured plastic strain with coaxial part along ŝ and a non-coaxial part.
/// let measured = Sym2::new(1e-3, -1e-3, 2e-4);
/// let c = basis.components(&ds.predict_in(&basis, &measured));
/// let m = basis.components(&measured);
/// assert!((c.d - 0.4 * m.s).abs() < 1e-18);
/// assert!((c.s - m.s).abs() < 1e-18 && (c.q - m.q).abs() < 1e-18);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "RawDoubleShearing", into = "RawDoubleShearing")]
pub struct DoubleShearing {
    a: f64,
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawDoubleShearing {
    a: f64,
}

impl TryFrom<RawDoubleShearing> for DoubleShearing {
    type Error = BaselineError;
    fn try_from(r: RawDoubleShearing) -> Result<DoubleShearing, BaselineError> {
        DoubleShearing::new(r.a)
    }
}

impl From<DoubleShearing> for RawDoubleShearing {
    fn from(d: DoubleShearing) -> RawDoubleShearing {
        RawDoubleShearing { a: d.a }
    }
}

impl DoubleShearing {
    /// The relation with constant `a` (finite).
    pub fn new(a: f64) -> Result<DoubleShearing, BaselineError> {
        if a.is_finite() {
            Ok(DoubleShearing { a: a + 0.0 })
        } else {
            Err(BaselineError::NonFiniteParameter { name: "a" })
        }
    }

    /// The constant `A`.
    pub fn a(&self) -> f64 {
        self.a
    }

    /// Fits `A` to the probes of `set` with [`FitOptions::default`].
    pub fn calibrate(
        set: &ProbeSet,
    ) -> Result<Calibrated<DoubleShearing, SlopeFit>, BaselineError> {
        Self::calibrate_with(set, &FitOptions::default())
    }

    /// Fits `A` as the least-squares slope through the origin of `dε_p,d`
    /// against `dε_p,s` over the probes (which minimises exactly the error
    /// of the prediction). The report's R² is that of the relation.
    ///
    /// A set without coaxial deviatoric plastic strain (every `|dε_p,s|` at
    /// or below [`RANK_TOLERANCE`] times the largest `|dε_p|`) is
    /// [`FitError::NoLoadingProbes`].
    pub fn calibrate_with(
        set: &ProbeSet,
        opts: &FitOptions,
    ) -> Result<Calibrated<DoubleShearing, SlopeFit>, BaselineError> {
        opts.validate()?;
        let sel = set.selection(opts.use_unconverged)?;
        let xs: Vec<f64> = sel.deps_p.iter().map(|e| e.s).collect();
        let yd: Vec<f64> = sel.deps_p.iter().map(|e| e.d).collect();
        let scale = sel.deps_p.iter().map(|e| e.norm()).fold(0.0_f64, f64::max);
        let smax = xs.iter().map(|v| v.abs()).fold(0.0_f64, f64::max);
        if sel.is_empty() || smax <= RANK_TOLERANCE * scale {
            return Err(FitError::NoLoadingProbes {
                loading: 0,
                needed: 1,
            }
            .into());
        }
        let fit = fit_slope("double_shearing", &xs, &yd)?;
        let model = DoubleShearing::new(fit.slope)?;
        Ok(Calibrated { model, fit })
    }

    /// The predicted plastic strain (frame components) for a measured one:
    /// `(A·dε_s, dε_s, dε_q)`.
    pub fn predict_components(&self, measured: &Components) -> Components {
        Components::new(self.a * measured.s, measured.s, measured.q)
    }

    /// [`DoubleShearing::predict_components`] for a tensor, in `basis`.
    pub fn predict_in(&self, basis: &StressBasis, measured: &Sym2) -> Sym2 {
        basis.tensor(&self.predict_components(&basis.components(measured)))
    }
}

/// The two sides of the double-shearing relation for a plastic strain
/// increment at a stress, computed from principal values and axes as the
/// relation is written: `(dε1 + dε2, (dε1 − dε2)·cos 2δ)`. `None` where the stress
/// has no deviator (no principal axes); a strain without deviator gives
/// `(tr dε, 0)`.
pub fn principal_sides(sigma: &Sym2, deps_p: &Sym2) -> Option<(f64, f64)> {
    if !(sigma.is_finite() && deps_p.is_finite()) || sigma.q() <= 0.0 {
        return None;
    }
    let (e1, e2) = deps_p.principal_values();
    let delta = deps_p.principal_angle() - sigma.principal_angle();
    Some((e1 + e2, (e1 - e2) * (2.0 * delta).cos()))
}
