//! A material model integrated along a stress path: the strains that the
//! elastic compliance and the flow rule predict for a sequence of stresses.
//!
//! Each step `σ_i → σ_{i+1}` is evaluated in the frame `(d̂, ŝ, q̂)` of the
//! midpoint stress `(σ_i + σ_{i+1})/2`, with the parameters that hold there
//! ([`MaterialAt`]): the parameters of one state ([`ElastoPlastic`] itself)
//! or parameters interpolated in the stress ratio `η` between calibrated
//! states ([`EtaTable`]). The midpoint makes the scheme second order in the
//! step for smooth paths; on a rotation of the principal axes at constant
//! `p` and `q` ([`rotation_path`]) it makes every step exactly
//! out-of-plane (`dσ ∥ q̂`), where the frame of the start of the step would
//! read a spurious in-plane unloading of order `dθ²` into each step.
//!
//! ```
//! use plasticity::path::{integrate, rotation_path};
//! use plasticity::{Compliance, Components, ElasticCompliance, ElastoPlastic, NonCoaxialRule};
//! let rule = NonCoaxialRule::new(
//!     10.0,
//!     2.0,
//!     Components::new(0.30, 0.95, 0.0),
//!     Components::new(-0.20, 0.85, 0.49),
//! )?;
//! let elastic = Compliance::new([[1.0, -0.3, 0.0], [-0.3, 1.0, 0.0], [0.0, 0.0, 1.3]]);
//! let model = ElastoPlastic::new(ElasticCompliance::InStressFrame(elastic.rows()), rule)?;
//! // 90° of rotation at p = 5e-3, q = 0.3·p, in 90 steps.
//! let path = rotation_path(5e-3, 1.5e-3, 0.0, 90f64.to_radians(), 90);
//! let points = integrate(&model, &path)?;
//! let last = points.last().unwrap();
//! // Plastic strain accumulates although p and q do not change.
//! assert!(last.eps_plastic.norm() > 0.0);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use crate::basis::{Components, StressBasis};
use crate::flow::{Compliance, FlowError, NonCoaxialRule};
use crate::material::{ElasticCompliance, ElastoPlastic, MaterialError, StrainIncrement, Zone};
use crate::tensor::{Sym2, axis_angle_between};

/// Why a stress path could not be integrated, or an [`EtaTable`] built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PathError {
    /// A point of the path is NaN or infinite.
    #[error("point {index} of the stress path is not finite")]
    NonFinitePoint {
        /// Its index.
        index: usize,
    },
    /// A step could not be evaluated.
    #[error("step {step} of the stress path (points {step} → {}): {source}", .step + 1)]
    Step {
        /// The index of its first point.
        step: usize,
        /// Why.
        source: MaterialError,
    },
    /// An η table is not valid.
    #[error("η table entry {index}: {reason}")]
    Table {
        /// The entry.
        index: usize,
        /// Why.
        reason: &'static str,
    },
    /// An η table has no entry.
    #[error("the η table has no entry")]
    EmptyTable,
}

/// The material model that holds at a stress.
pub trait MaterialAt {
    /// The model at the stress `sigma`.
    fn at(&self, sigma: &Sym2) -> Result<ElastoPlastic, MaterialError>;
}

/// The parameters of one state, wherever the path goes.
impl MaterialAt for ElastoPlastic {
    fn at(&self, _sigma: &Sym2) -> Result<ElastoPlastic, MaterialError> {
        Ok(*self)
    }
}

/// Parameters interpolated in the stress ratio `η = q/p` between calibrated
/// states, linearly between neighbouring entries: the moduli `K1`, `K2`,
/// the frame components of `N̂1` and `M̂1` (then normalised) and the entries
/// of the elastic compliance (all entries of one form). Outside the range
/// of the table the nearest entry holds: the table does not extrapolate.
///
/// ```
/// use plasticity::path::{EtaTable, MaterialAt};
/// use plasticity::{Compliance, Components, ElasticCompliance, ElastoPlastic, NonCoaxialRule, Sym2};
/// let e = ElasticCompliance::InStressFrame(Compliance::new([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]).rows());
/// let n = Components::new(0.3, 0.95, 0.0);
/// let m = Components::new(0.0, 0.8, 0.6);
/// let low = ElastoPlastic::new(e, NonCoaxialRule::new(10.0, 1.0, n, m)?)?;
/// let high = ElastoPlastic::new(e, NonCoaxialRule::new(30.0, 3.0, n, m)?)?;
/// let table = EtaTable::new(vec![(0.1, low), (0.3, high)])?;
/// let mid = table.at(&Sym2::from_p_q_axis(1.0, 0.2, 0.0))?;
/// assert!((mid.rule().k1() - 20.0).abs() < 1e-12);
/// let beyond = table.at(&Sym2::from_p_q_axis(1.0, 0.5, 0.0))?;
/// assert_eq!(beyond.rule().k1(), 30.0);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct EtaTable {
    entries: Vec<(f64, ElastoPlastic)>,
}

impl EtaTable {
    /// The table of `(η, model)` entries, sorted by `η`. Every `η` must be
    /// finite and non-negative, no two alike, and every elastic compliance
    /// of one form (all [`ElasticCompliance::Fixed`] or all
    /// [`ElasticCompliance::InStressFrame`]).
    pub fn new(mut entries: Vec<(f64, ElastoPlastic)>) -> Result<EtaTable, PathError> {
        if entries.is_empty() {
            return Err(PathError::EmptyTable);
        }
        for (index, (eta, _)) in entries.iter().enumerate() {
            if !(eta.is_finite() && *eta >= 0.0) {
                return Err(PathError::Table {
                    index,
                    reason: "η must be finite and non-negative",
                });
            }
        }
        let fixed = |m: &ElastoPlastic| matches!(m.elastic(), ElasticCompliance::Fixed(_));
        let first = fixed(&entries[0].1);
        if let Some(index) = entries.iter().position(|(_, m)| fixed(m) != first) {
            return Err(PathError::Table {
                index,
                reason: "its elastic compliance is not of the form of entry 0 (fixed components or the frame of the stress)",
            });
        }
        entries.sort_by(|a, b| a.0.total_cmp(&b.0));
        if let Some(i) = entries.windows(2).position(|w| w[0].0 == w[1].0) {
            return Err(PathError::Table {
                index: i + 1,
                reason: "η repeats another entry's (after sorting)",
            });
        }
        Ok(EtaTable { entries })
    }

    /// The entries, sorted by `η`.
    pub fn entries(&self) -> &[(f64, ElastoPlastic)] {
        &self.entries
    }

    /// The model at the stress ratio `eta` (the nearest entry outside the
    /// table's range).
    pub fn at_eta(&self, eta: f64) -> Result<ElastoPlastic, MaterialError> {
        let e = &self.entries;
        let k = e.partition_point(|(x, _)| *x <= eta);
        if k == 0 {
            return Ok(e[0].1);
        }
        if k == e.len() {
            return Ok(e[k - 1].1);
        }
        let ((x0, a), (x1, b)) = (e[k - 1], e[k]);
        let t = (eta - x0) / (x1 - x0);
        if t == 0.0 {
            return Ok(a);
        }
        interpolate(&a, &b, t)
    }
}

/// `a + t·(b − a)` of every parameter, directions normalised.
fn interpolate(
    a: &ElastoPlastic,
    b: &ElastoPlastic,
    t: f64,
) -> Result<ElastoPlastic, MaterialError> {
    let lerp = |x: f64, y: f64| x + t * (y - x);
    let lerp_c = |x: Components, y: Components| x + (y - x) * t;
    let (ra, rb) = (a.rule(), b.rule());
    let rule = NonCoaxialRule::new(
        lerp(ra.k1(), rb.k1()),
        lerp(ra.k2(), rb.k2()),
        lerp_c(ra.n1(), rb.n1()),
        lerp_c(ra.m1(), rb.m1()),
    )?;
    let lerp_m = |x: [[f64; 3]; 3], y: [[f64; 3]; 3]| {
        (Compliance::new(x) + (Compliance::new(y) - Compliance::new(x)) * t).rows()
    };
    let elastic = match (a.elastic(), b.elastic()) {
        (ElasticCompliance::Fixed(x), ElasticCompliance::Fixed(y)) => {
            ElasticCompliance::Fixed(Compliance::new(lerp_m(x.rows(), y.rows())))
        }
        (ElasticCompliance::InStressFrame(x), ElasticCompliance::InStressFrame(y)) => {
            ElasticCompliance::InStressFrame(lerp_m(*x, *y))
        }
        _ => unreachable!("EtaTable::new checks that the forms agree"),
    };
    ElastoPlastic::new(elastic, rule)
}

impl MaterialAt for EtaTable {
    fn at(&self, sigma: &Sym2) -> Result<ElastoPlastic, MaterialError> {
        let eta = sigma.eta().ok_or(MaterialError::UndefinedStressRatio)?;
        self.at_eta(eta)
    }
}

/// One point of an integrated path.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PathPoint {
    /// The stress.
    pub sigma: Sym2,
    /// The strain increment of the step that ends here (zero at the first
    /// point).
    pub deps: StrainIncrement,
    /// The zone of that step's stress increment in the frame of its
    /// midpoint (`None` at the first point).
    pub zone: Option<Zone>,
    /// The accumulated elastic strain.
    pub eps_elastic: Sym2,
    /// The accumulated plastic strain.
    pub eps_plastic: Sym2,
}

impl PathPoint {
    /// The accumulated strain `ε_e + ε_p`.
    pub fn eps(&self) -> Sym2 {
        self.eps_elastic + self.eps_plastic
    }
}

/// The midpoint `(σ0 + σ1)/2` of a step, where it is evaluated.
pub fn midpoint(sigma0: &Sym2, sigma1: &Sym2) -> Sym2 {
    (*sigma0 + *sigma1) * 0.5
}

/// The non-coaxiality angle of a step: from the principal axes of the
/// stress at its midpoint to those of its strain increment `deps` (total or
/// plastic), in `(−π/2, π/2]` ([`axis_angle_between`]), or `None` where
/// either has no deviatoric part.
pub fn step_non_coaxiality(deps: &Sym2, sigma0: &Sym2, sigma1: &Sym2) -> Option<f64> {
    axis_angle_between(deps, &midpoint(sigma0, sigma1))
}

/// Integrates `material` along the stresses `path` (at least one point);
/// strains accumulate from zero at the first point.
///
/// Errors name the point or the step at fault: a non-finite point, a
/// midpoint whose frame is undefined (isotropic), parameters undefined there.
pub fn integrate<M: MaterialAt + ?Sized>(
    material: &M,
    path: &[Sym2],
) -> Result<Vec<PathPoint>, PathError> {
    if let Some(index) = path.iter().position(|s| !s.is_finite()) {
        return Err(PathError::NonFinitePoint { index });
    }
    let mut out = Vec::with_capacity(path.len());
    let Some(first) = path.first() else {
        return Ok(out);
    };
    let zero = StrainIncrement {
        elastic: Sym2::ZERO,
        plastic: Sym2::ZERO,
    };
    out.push(PathPoint {
        sigma: *first,
        deps: zero,
        zone: None,
        eps_elastic: Sym2::ZERO,
        eps_plastic: Sym2::ZERO,
    });
    for (step, w) in path.windows(2).enumerate() {
        let fail = |source: MaterialError| PathError::Step { step, source };
        let mid = midpoint(&w[0], &w[1]);
        let basis = StressBasis::of(&mid).map_err(|e| fail(FlowError::from(e).into()))?;
        let model = material.at(&mid).map_err(fail)?;
        let dsigma = w[1] - w[0];
        let deps = model
            .strain_in(&basis, &dsigma)
            .map_err(|e| fail(e.into()))?;
        let prev = out.last().expect("the first point is in");
        out.push(PathPoint {
            sigma: w[1],
            deps,
            zone: Some(Zone::of(model.rule(), &basis.components(&dsigma))),
            eps_elastic: prev.eps_elastic + deps.elastic,
            eps_plastic: prev.eps_plastic + deps.plastic,
        });
    }
    Ok(out)
}

/// The stresses `Sym2::from_p_q_axis(p, q, θ)` at `steps + 1` angles evenly
/// spaced from `theta0` to `theta1` (radians): a rotation of the principal
/// axes at constant `p` and `q` (`steps = 0`: the first stress alone).
/// Steps should stay well below 90° each: a chord of 90° has an isotropic
/// midpoint, and beyond it the midpoint's frame faces the other way.
pub fn rotation_path(p: f64, q: f64, theta0: f64, theta1: f64, steps: usize) -> Vec<Sym2> {
    (0..=steps)
        .map(|i| {
            let f = if steps == 0 {
                0.0
            } else {
                i as f64 / steps as f64
            };
            let t = theta0 + (theta1 - theta0) * f;
            Sym2::from_p_q_axis(p, q, t)
        })
        .collect()
}
