//! The calibrated rule as a material model: an elastic compliance plus the
//! flow rule, driven by stress increments (`dσ → dε`) or, as a finite-element
//! or material-point code drives it, by strain increments (`dε → dσ` and the
//! consistent tangent).
//!
//! The model at a stress `σ`, with `C_e` the elastic compliance and the rule
//! `K1·N̂1·<M̂1:dσ> + K2·dσ_q` stated in the frame `(d̂, ŝ, q̂)` of `σ`:
//!
//! `dε = C_e·dσ + K1·N̂1·<m1_d·dσ_d + m1_s·dσ_s + m1_q·|dσ_q|> + K2·dσ_q·q̂`.
//!
//! It is piecewise linear in `dσ`. Four [`Zone`]s of stress-increment space —
//! mechanism 1 loading or not, `dσ_q ≥ 0` or `< 0` (the mirrored half, see
//! [`crate::docs`]) — each have a constant compliance `C_z`
//! ([`ElastoPlastic::zone_compliance`]). A strain increment is inverted zone
//! by zone: `dσ_z = C_z⁻¹·dε` is a solution where it lies in its own zone
//! (the zone is *consistent*). The solution is unique when exactly one
//! stress increment is consistent; none, or several distinct ones, are
//! errors that say so ([`MaterialError::NoConsistentZone`],
//! [`MaterialError::SeveralConsistentZones`]).
//!
//! **When the inversion is unique.** The two zones of one half differ by the
//! rank-one term `K1·N̂1⊗M̂1`, so (matrix determinant lemma)
//! `det C_loading = det C_unloading · (1 + K1·M̂1:D·N̂1)` with
//! `D = (C_e + K2·q̂⊗q̂)⁻¹` ([`ElastoPlastic::loading_factors`]). When both
//! halves have a positive factor and `C_e` is positive definite, the four
//! compliances have determinants of one sign and the map `dσ → dε` is one to
//! one and onto (tested: `tests/material.rs`). A factor `≤ 0` (a strongly
//! non-associated rule, `N̂1` far from `M̂1` and `K1` large against the
//! elastic compliance) makes some strain increments reachable from two stress
//! increments and others from none: the rule then does not define a
//! strain-driven material, and the update says which case it met.
//!
//! **The frame.** `dσ_q` and the rule's directions are components in the
//! frame of the stress at the start of the increment; the update is explicit
//! in that frame (the frame turns by the increment's own rotation of the axes,
//! a second-order effect in the increment size). [`crate::path`] integrates
//! the model along a stress path with the frame of each step's midpoint.
//!
//! ```
//! use plasticity::{Compliance, Components, ElasticCompliance, ElastoPlastic, NonCoaxialRule, Sym2};
//! let rule = NonCoaxialRule::new(
//!     10.0,
//!     2.0,
//!     Components::new(0.30, 0.95, 0.0),
//!     Components::new(-0.20, 0.85, 0.49),
//! )?;
//! let elastic = ElasticCompliance::Fixed(Compliance::new([
//!     [1.0, -0.3, 0.0],
//!     [-0.3, 1.0, 0.0],
//!     [0.0, 0.0, 1.3],
//! ]));
//! let model = ElastoPlastic::new(elastic, rule)?;
//! let sigma = Sym2::new(-0.8e-2, -1.2e-2, 0.0);
//! let dsigma = Sym2::new(1e-5, -3e-5, 2e-5);
//! // Stress-driven: the strain increment …
//! let deps = model.strain(&sigma, &dsigma)?.total();
//! // … and strain-driven: back to the stress increment, with its zone and tangent.
//! let update = model.stress_increment(&sigma, &deps)?;
//! assert!((update.dsigma - dsigma).norm() < 1e-15);
//! assert!(update.zone.loading);
//! assert!((update.tangent.apply(&deps) - dsigma).norm() < 1e-15);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use crate::basis::{Components, StressBasis};
use crate::flow::{Compliance, FlowError, NonCoaxialRule, QBranch, Stiffness};
use crate::tensor::{Mandel, Sym2};

/// A zone compliance whose condition number exceeds this is treated as
/// singular ([`MaterialError::SingularZone`]): the stress increment it
/// would give is not determined to better than about
/// `64·ε_mach·1e12 ≈ 1.4 %`.
pub const SINGULAR_CONDITION: f64 = 1e12;

/// Why a material model could not be built or driven.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MaterialError {
    /// The rule could not be evaluated (isotropic stress, non-finite argument).
    #[error(transparent)]
    Flow(#[from] FlowError),
    /// The elastic compliance has a NaN or infinite entry.
    #[error("the elastic compliance has a non-finite entry")]
    NonFiniteElastic,
    /// The symmetric part of the elastic compliance is not positive definite.
    #[error(
        "the elastic compliance is not positive definite (smallest eigenvalue of its symmetric part {min_eigenvalue:e}): an elastic strain would release energy"
    )]
    ElasticNotPositive {
        /// The smallest eigenvalue of `(C_e + C_eᵀ)/2`.
        min_eigenvalue: f64,
    },
    /// No zone's stress increment lies in its own zone: no stress increment
    /// gives this strain increment.
    #[error(
        "no stress increment gives the strain increment dε = ({:.4e}, {:.4e}, {:.4e}) (xx, yy, xy): no zone of the rule is consistent with it; the loading factors 1 + K1·M̂1:D·N̂1 are {:.3e} (dσ_q ≥ 0) and {:.3e} (dσ_q < 0), a factor ≤ 0 marks a rule too strongly non-associated to be driven by strain",
        .deps.xx, .deps.yy, .deps.xy, .loading_factors[0], .loading_factors[1]
    )]
    NoConsistentZone {
        /// The strain increment.
        deps: Sym2,
        /// [`ElastoPlastic::loading_factors`] at the state.
        loading_factors: [f64; 2],
    },
    /// Several distinct stress increments give this strain increment.
    #[error(
        "{} distinct stress increments give the strain increment dε = ({:.4e}, {:.4e}, {:.4e}) (xx, yy, xy), in zones {}: the rule does not determine dσ; the loading factors 1 + K1·M̂1:D·N̂1 are {:.3e} (dσ_q ≥ 0) and {:.3e} (dσ_q < 0)",
        .candidates.len(), .deps.xx, .deps.yy, .deps.xy,
        zone_list(.candidates), .loading_factors[0], .loading_factors[1]
    )]
    SeveralConsistentZones {
        /// The strain increment.
        deps: Sym2,
        /// Each distinct solution and the first zone it is consistent with.
        candidates: Vec<Candidate>,
        /// [`ElastoPlastic::loading_factors`] at the state.
        loading_factors: [f64; 2],
    },
    /// Parameters given as functions of the stress ratio were asked for at a
    /// stress without one.
    #[error(
        "the stress ratio η = q/p is undefined (p ≤ 0): parameters interpolated in η need a compressed state"
    )]
    UndefinedStressRatio,
    /// A zone's compliance is singular: the stress increment is not
    /// determined there.
    #[error(
        "the compliance of zone ({zone}) is singular (condition number {condition:.3e} above {SINGULAR_CONDITION:e}): the rule does not determine dσ there"
    )]
    SingularZone {
        /// The zone.
        zone: Zone,
        /// Its condition number.
        condition: f64,
    },
}

fn zone_list(c: &[Candidate]) -> String {
    c.iter()
        .map(|c| format!("({})", c.zone))
        .collect::<Vec<_>>()
        .join(", ")
}

/// One zone of stress-increment space where the model is linear.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Zone {
    /// Mechanism 1 is loading (`M̂1:dσ > 0` with the branch's `M̂1`).
    pub loading: bool,
    /// The half by the sign of `dσ_q`.
    pub branch: QBranch,
}

impl Zone {
    /// The four zones, in the order in which a solution on a boundary between
    /// zones is attributed: unloading before loading (the rule counts a
    /// mechanism on its plane `M̂1:dσ = 0` as inactive) and `dσ_q ≥ 0` before
    /// `dσ_q < 0` (the rule's branch of `dσ_q = 0`).
    pub const ALL: [Zone; 4] = [
        Zone {
            loading: false,
            branch: QBranch::NonNegative,
        },
        Zone {
            loading: false,
            branch: QBranch::Negative,
        },
        Zone {
            loading: true,
            branch: QBranch::NonNegative,
        },
        Zone {
            loading: true,
            branch: QBranch::Negative,
        },
    ];

    /// The zone of a stress increment (frame components) by the rule's own
    /// convention ([`NonCoaxialRule::compliance_components`]).
    pub fn of(rule: &NonCoaxialRule, dsigma: &Components) -> Zone {
        let branch = QBranch::of(dsigma.q);
        Zone {
            loading: rule.m1_on(branch).dot(dsigma) > 0.0,
            branch,
        }
    }
}

impl std::fmt::Display for Zone {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let m = if self.loading { "loading" } else { "unloading" };
        let q = match self.branch {
            QBranch::NonNegative => "dσ_q ≥ 0",
            QBranch::Negative => "dσ_q < 0",
        };
        write!(f, "{m}, {q}")
    }
}

/// A stress increment consistent with a strain increment, and its zone.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Candidate {
    /// The first zone (in [`Zone::ALL`] order) it is consistent with.
    pub zone: Zone,
    /// The stress increment.
    pub dsigma: Sym2,
}

/// The elastic compliance of a material model.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum ElasticCompliance {
    /// Fixed entries in Mandel components of `x, y`: the compliance measured
    /// at a state, which does not turn when the stress turns (the contact
    /// network is held).
    Fixed(Compliance),
    /// Entries in the `(d̂, ŝ, q̂)` frame of the current stress (rows and
    /// columns `d, s, q`): the compliance turns with the stress, like the
    /// rule's directions.
    InStressFrame([[f64; 3]; 3]),
}

impl ElasticCompliance {
    /// A compliance measured at the stress `sigma` (Mandel components),
    /// restated in the frame of that stress so that it turns with the stress.
    pub fn in_stress_frame_of(
        compliance: &Compliance,
        sigma: &Sym2,
    ) -> Result<ElasticCompliance, FlowError> {
        let basis = StressBasis::of(sigma)?;
        Ok(ElasticCompliance::InStressFrame(
            compliance.in_frame(&basis),
        ))
    }

    /// The compliance (Mandel components) at a stress of frame `basis`.
    pub fn at(&self, basis: &StressBasis) -> Compliance {
        match self {
            ElasticCompliance::Fixed(c) => *c,
            ElasticCompliance::InStressFrame(f) => Compliance::from_frame(basis, f),
        }
    }

    /// The entries in the frame `basis` (rows and columns `d, s, q`).
    pub fn frame_entries(&self, basis: &StressBasis) -> [[f64; 3]; 3] {
        match self {
            ElasticCompliance::Fixed(c) => c.in_frame(basis),
            ElasticCompliance::InStressFrame(f) => *f,
        }
    }

    /// The entries as stored (Mandel components for [`ElasticCompliance::Fixed`],
    /// frame components for [`ElasticCompliance::InStressFrame`]).
    fn entries(&self) -> [[f64; 3]; 3] {
        match self {
            ElasticCompliance::Fixed(c) => c.rows(),
            ElasticCompliance::InStressFrame(f) => *f,
        }
    }

    /// Finite, with a positive-definite symmetric part (the property does not
    /// depend on the orthonormal frame the entries are given in).
    pub fn check(&self) -> Result<(), MaterialError> {
        let c = Compliance::new(self.entries());
        if !c.is_finite() {
            return Err(MaterialError::NonFiniteElastic);
        }
        let sym = c.symmetric_part().to_matrix();
        let min = sym.symmetric_eigenvalues().min();
        if min > 0.0 {
            Ok(())
        } else {
            Err(MaterialError::ElasticNotPositive {
                min_eigenvalue: min,
            })
        }
    }
}

/// The strain increment of a stress increment, split into its elastic and
/// plastic parts.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StrainIncrement {
    /// `C_e·dσ`.
    pub elastic: Sym2,
    /// The rule's `dε_p`.
    pub plastic: Sym2,
}

impl StrainIncrement {
    /// `dε = dε_e + dε_p`.
    pub fn total(&self) -> Sym2 {
        self.elastic + self.plastic
    }
}

/// The result of a strain-driven update.
#[derive(Debug, Clone, PartialEq)]
pub struct StressUpdate {
    /// The stress increment.
    pub dsigma: Sym2,
    /// Its zone: the first of [`Zone::ALL`] it is consistent with.
    pub zone: Zone,
    /// Every zone it is consistent with: more than one where it lies on a
    /// boundary between zones (the stress increment is the same from each,
    /// the tangent is not).
    pub zones: Vec<Zone>,
    /// The consistent tangent `D = C_z⁻¹` of [`StressUpdate::zone`]
    /// (Mandel components): `dσ = D·dε` for every strain increment whose
    /// solution lies in that zone.
    pub tangent: Stiffness,
}

impl StressUpdate {
    /// True where the solution lies on a boundary between zones.
    pub fn on_boundary(&self) -> bool {
        self.zones.len() > 1
    }
}

/// A material model: an elastic compliance and a calibrated rule, both
/// evaluated in the frame of the current stress (see the module docs).
///
/// The comparison models of the study (coaxial plasticity,
/// Tsutsumi–Hashiguchi) are special cases of the rule (`K2 = 0`, `m1_q = 0`)
/// and drive the same way.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct ElastoPlastic {
    elastic: ElasticCompliance,
    rule: NonCoaxialRule,
}

impl ElastoPlastic {
    /// The model, with the elastic compliance checked ([`ElasticCompliance::check`]).
    pub fn new(
        elastic: ElasticCompliance,
        rule: NonCoaxialRule,
    ) -> Result<ElastoPlastic, MaterialError> {
        elastic.check()?;
        Ok(ElastoPlastic { elastic, rule })
    }

    /// The elastic compliance.
    pub fn elastic(&self) -> &ElasticCompliance {
        &self.elastic
    }

    /// The flow rule.
    pub fn rule(&self) -> &NonCoaxialRule {
        &self.rule
    }

    /// The strain increment of the stress increment `dsigma` at the stress
    /// of frame `basis`.
    pub fn strain_in(
        &self,
        basis: &StressBasis,
        dsigma: &Sym2,
    ) -> Result<StrainIncrement, FlowError> {
        let plastic = self.rule.plastic_strain_in(basis, dsigma)?;
        Ok(StrainIncrement {
            elastic: self.elastic.at(basis).apply(dsigma),
            plastic,
        })
    }

    /// The strain increment of the stress increment `dsigma` at `sigma`.
    pub fn strain(&self, sigma: &Sym2, dsigma: &Sym2) -> Result<StrainIncrement, FlowError> {
        self.strain_in(&StressBasis::of(sigma)?, dsigma)
    }

    /// The total compliance of `zone` in the frame `basis` (rows and
    /// columns `d, s, q`): `C_e + K2·q̂⊗q̂`, plus `K1·N̂1⊗M̂1` (the branch's
    /// `M̂1`) where mechanism 1 is loading.
    pub fn zone_frame_compliance(&self, basis: &StressBasis, zone: Zone) -> [[f64; 3]; 3] {
        let mut c = self.elastic.frame_entries(basis);
        c[2][2] += self.rule.k2();
        if zone.loading {
            let n = self.rule.n1().to_array();
            let m = self.rule.m1_on(zone.branch).to_array();
            for (i, row) in c.iter_mut().enumerate() {
                for (j, v) in row.iter_mut().enumerate() {
                    *v += self.rule.k1() * n[i] * m[j];
                }
            }
        }
        c
    }

    /// The total compliance of `zone` (Mandel components): `dε = C_z·dσ`
    /// for every `dσ` in the zone.
    pub fn zone_compliance(&self, basis: &StressBasis, zone: Zone) -> Compliance {
        Compliance::from_frame(basis, &self.zone_frame_compliance(basis, zone))
    }

    /// `1 + K1·M̂1:D·N̂1` with `D = (C_e + K2·q̂⊗q̂)⁻¹`, for the halves
    /// `dσ_q ≥ 0` and `dσ_q < 0`: the ratio of the determinants of the
    /// loading and the unloading compliances of each half. Both positive:
    /// the strain-driven update is unique.
    pub fn loading_factors(&self, basis: &StressBasis) -> [f64; 2] {
        let unloading = Compliance::new(self.zone_frame_compliance(basis, Zone::ALL[0]));
        let Some(d) = unloading.inverse() else {
            return [f64::NAN; 2];
        };
        let n = Mandel(self.rule.n1().to_array());
        let dn = d.apply_mandel(&n);
        [QBranch::NonNegative, QBranch::Negative].map(|b| {
            let m = Mandel(self.rule.m1_on(b).to_array());
            1.0 + self.rule.k1() * m.dot(&dn)
        })
    }

    /// The strain-driven update at `sigma`: the stress increment that gives
    /// the strain increment `deps`, its zone and the consistent tangent.
    pub fn stress_increment(
        &self,
        sigma: &Sym2,
        deps: &Sym2,
    ) -> Result<StressUpdate, MaterialError> {
        self.stress_increment_in(&StressBasis::of(sigma).map_err(FlowError::from)?, deps)
    }

    /// [`ElastoPlastic::stress_increment`] in a given frame.
    ///
    /// Each zone's compliance is inverted (condition number above
    /// [`SINGULAR_CONDITION`]: [`MaterialError::SingularZone`]), and its
    /// stress increment kept where it lies in the zone to within
    /// `64·ε_mach·cond·|dσ|`, `cond` the largest condition number of the four
    /// zones (the rounding of a strain computed through any of them). Solutions of
    /// several zones that agree to within their tolerances are one solution
    /// on a boundary.
    pub fn stress_increment_in(
        &self,
        basis: &StressBasis,
        deps: &Sym2,
    ) -> Result<StressUpdate, MaterialError> {
        if !deps.is_finite() {
            return Err(FlowError::NonFiniteArgument { name: "deps" }.into());
        }
        let e = nalgebra::Vector3::from(basis.components(deps).to_array());
        let mut found: Vec<Solution> = Vec::new();
        let mut inverses = Vec::with_capacity(Zone::ALL.len());
        for zone in Zone::ALL {
            let c = Compliance::new(self.zone_frame_compliance(basis, zone));
            let condition = c.condition();
            let d = c
                .inverse()
                .filter(|_| condition <= SINGULAR_CONDITION)
                .ok_or(MaterialError::SingularZone { zone, condition })?;
            inverses.push((zone, d, condition));
        }
        // One tolerance scale for all zones, that of the worst-conditioned:
        // a strain increment computed through any zone carries its rounding.
        let condition = inverses.iter().map(|z| z.2).fold(1.0, f64::max);
        for (zone, d, _) in inverses {
            let x = d.to_matrix() * e;
            let x = Components::new(x[0], x[1], x[2]);
            let tol = 64.0 * f64::EPSILON * condition * x.norm();
            if !consistent(&self.rule, zone, &x, tol) {
                continue;
            }
            match found
                .iter_mut()
                .find(|s| (s.dsigma - x).norm() <= tol + s.tol)
            {
                Some(s) => s.zones.push(zone),
                None => found.push(Solution {
                    zones: vec![zone],
                    dsigma: x,
                    tol,
                    stiffness: d.rows(),
                }),
            }
        }
        let loading_factors = || self.loading_factors(basis);
        match found.len() {
            0 => Err(MaterialError::NoConsistentZone {
                deps: *deps,
                loading_factors: loading_factors(),
            }),
            1 => {
                let s = found.pop().expect("one solution");
                Ok(StressUpdate {
                    dsigma: basis.tensor(&s.dsigma),
                    zone: s.zones[0],
                    zones: s.zones,
                    tangent: Stiffness::from_frame(basis, &s.stiffness),
                })
            }
            _ => Err(MaterialError::SeveralConsistentZones {
                deps: *deps,
                candidates: found
                    .iter()
                    .map(|s| Candidate {
                        zone: s.zones[0],
                        dsigma: basis.tensor(&s.dsigma),
                    })
                    .collect(),
                loading_factors: loading_factors(),
            }),
        }
    }
}

/// A stress increment consistent with a strain increment, found in frame
/// components.
struct Solution {
    /// The zones it is consistent with, in [`Zone::ALL`] order.
    zones: Vec<Zone>,
    /// The stress increment.
    dsigma: Components,
    /// Its rounding tolerance.
    tol: f64,
    /// The frame entries of the stiffness of its first zone.
    stiffness: [[f64; 3]; 3],
}

/// Whether the stress increment `x` (frame components) lies in `zone`, to
/// within `tol`.
fn consistent(rule: &NonCoaxialRule, zone: Zone, x: &Components, tol: f64) -> bool {
    let branch_ok = match zone.branch {
        QBranch::NonNegative => x.q >= -tol,
        QBranch::Negative => x.q <= tol,
    };
    let l = rule.m1_on(zone.branch).dot(x);
    let loading_ok = if zone.loading { l >= -tol } else { l <= tol };
    branch_ok && loading_ok
}

#[cfg(test)]
mod tests {
    use super::*;

    fn model(k1: f64, n1: Components, m1: Components) -> ElastoPlastic {
        let rule = NonCoaxialRule::new(k1, 0.5, n1, m1).unwrap();
        let e = Compliance::new([[1.0, -0.2, 0.0], [-0.2, 1.0, 0.0], [0.0, 0.0, 1.2]]);
        ElastoPlastic::new(ElasticCompliance::Fixed(e), rule).unwrap()
    }

    #[test]
    fn elastic_compliance_is_checked() {
        let rule = NonCoaxialRule::new(
            1.0,
            0.0,
            Components::new(0.0, 1.0, 0.0),
            Components::new(0.0, 1.0, 0.0),
        )
        .unwrap();
        let neg = Compliance::new([[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, 1.0]]);
        assert!(matches!(
            ElastoPlastic::new(ElasticCompliance::Fixed(neg), rule),
            Err(MaterialError::ElasticNotPositive { min_eigenvalue }) if min_eigenvalue < 0.0
        ));
        let nan = Compliance::new([[f64::NAN, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]);
        assert_eq!(
            ElastoPlastic::new(ElasticCompliance::InStressFrame(nan.rows()), rule),
            Err(MaterialError::NonFiniteElastic)
        );
    }

    #[test]
    fn zero_strain_gives_zero_stress_on_the_boundary_of_every_zone() {
        let m = model(
            2.0,
            Components::new(0.3, 0.95, 0.0),
            Components::new(0.0, 0.8, 0.6),
        );
        let sigma = Sym2::new(-0.8, -1.2, 0.0);
        let u = m.stress_increment(&sigma, &Sym2::ZERO).unwrap();
        assert_eq!(u.dsigma, Sym2::ZERO);
        assert_eq!(u.zones, Zone::ALL.to_vec());
        assert_eq!(u.zone, Zone::ALL[0]);
    }

    #[test]
    fn a_strongly_non_associated_rule_is_refused_with_the_reason() {
        // N̂1 opposite to M̂1 and K1 well above the elastic compliance:
        // 1 + K1·M̂1:D·N̂1 < 0.
        let m = model(
            10.0,
            Components::new(0.0, -1.0, 0.0),
            Components::new(0.0, 1.0, 0.0),
        );
        let sigma = Sym2::new(-0.8, -1.2, 0.0);
        let b = StressBasis::of(&sigma).unwrap();
        assert!(m.loading_factors(&b).iter().all(|f| *f < 0.0));
        // Along ŝ (y compressed more): dσ_s > 0 loads; its strain is reached
        // also by an unloading increment.
        let up = m.strain(&sigma, &b.s.tensor()).unwrap().total();
        match m.stress_increment(&sigma, &up) {
            Err(e @ MaterialError::SeveralConsistentZones { .. }) => {
                let text = e.to_string();
                assert!(text.contains("2 distinct"), "{text}");
                assert!(text.contains("loading factors"), "{text}");
            }
            other => panic!("{other:?}"),
        }
        match m.stress_increment(&sigma, &(-up)) {
            Err(e @ MaterialError::NoConsistentZone { .. }) => {
                assert!(e.to_string().contains("no zone"), "{e}");
            }
            other => panic!("{other:?}"),
        }
    }
}
