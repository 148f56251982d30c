//! The 3D rule as a material model: an elastic compliance plus a
//! [`SpaceRule`], on the principal frame of the state, driven by stress or
//! by strain increments as a finite-element or material-point code drives
//! it.
//!
//! The rule is piecewise linear in `dσ`: inside a *zone* — which coaxial
//! mechanisms load (`M̂ᵢ:dσ̃ > 0`) and the sign of each shear increment (the
//! loading measure takes the shears by magnitude) — the total compliance is
//! the constant
//!
//! `C = C_e + Σ_{i loading} Kᵢ·(N̂ᵢ + tᵢ) ⊗ M̃ᵢ + [0, K_q]`,
//!
//! `M̃ᵢ` the loading direction with its shear components signed as the
//! zone's shears. A strain increment is driven by solving `C·dσ = dε` in
//! every zone and keeping the stress increments that lie in their own
//! zone: one is the answer; none or several distinct ones are errors that
//! say so (a rule too strongly non-associated to be driven by strain).

use crate::flow3::SpaceRule;
use nalgebra::{SMatrix, SVector};

type M6 = SMatrix<f64, 6, 6>;
type V6 = SVector<f64, 6>;

/// Why a strain increment could not be driven.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SpaceMaterialError {
    /// A non-finite entry in the compliance or the increment.
    #[error("a non-finite entry in the {0}")]
    NonFinite(&'static str),
    /// No zone's stress increment lies in its own zone.
    #[error(
        "no stress increment gives the strain increment {deps:?} (frame components): no zone of the rule is consistent with it"
    )]
    NoConsistentZone {
        /// The strain increment.
        deps: [f64; 6],
    },
    /// Several distinct stress increments give the strain increment.
    #[error(
        "{count} distinct stress increments give the strain increment {deps:?} (frame components): the rule does not determine dσ"
    )]
    Ambiguous {
        /// The strain increment.
        deps: [f64; 6],
        /// How many.
        count: usize,
    },
}

/// The answer to a strain increment.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpaceUpdate {
    /// The stress increment, frame components.
    pub dsigma: [f64; 6],
    /// The consistent tangent `dσ = D·dε` of its zone (rows).
    pub tangent: [[f64; 6]; 6],
    /// The mechanisms that load.
    pub loading: [bool; 2],
}

/// An elastic compliance plus the 3D rule, on the state's principal frame.
#[derive(Debug, Clone, PartialEq)]
pub struct SpaceMaterial {
    /// `C_e` with `dε_e = C_e·dσ` on `(d, s, w, q₂₃, q₁₃, q₁₂)` (rows).
    pub elastic: [[f64; 6]; 6],
    /// The rule.
    pub rule: SpaceRule,
}

impl SpaceMaterial {
    /// The total strain of the stress increment `dsigma`.
    pub fn strain(&self, dsigma: &[f64; 6]) -> [f64; 6] {
        let p = self.rule.on_frame(dsigma);
        std::array::from_fn(|i| p[i] + (0..6).map(|j| self.elastic[i][j] * dsigma[j]).sum::<f64>())
    }

    /// The compliance of a zone: the mechanisms `active` load, the shears
    /// have the signs `signs`.
    fn zone(&self, active: &[bool], signs: [f64; 3]) -> M6 {
        let mut c = M6::from_fn(|i, j| self.elastic[i][j]);
        for (m, _) in self.rule.mechanisms.iter().zip(active).filter(|(_, a)| **a) {
            let flow = [m.n[0], m.n[1], m.n[2], m.t[0], m.t[1], m.t[2]];
            let load = [
                m.m[0],
                m.m[1],
                m.m[2],
                m.m[3] * signs[0],
                m.m[4] * signs[1],
                m.m[5] * signs[2],
            ];
            for i in 0..6 {
                for j in 0..6 {
                    c[(i, j)] += m.k * flow[i] * load[j];
                }
            }
        }
        for j in 0..3 {
            for k in 0..3 {
                c[(3 + j, 3 + k)] += self.rule.kq[j][k];
            }
        }
        c
    }

    /// The stress increment of the strain increment `deps`, with its zone's
    /// tangent.
    pub fn stress_increment(&self, deps: &[f64; 6]) -> Result<SpaceUpdate, SpaceMaterialError> {
        if !self.elastic.iter().flatten().all(|v| v.is_finite()) {
            return Err(SpaceMaterialError::NonFinite("elastic compliance"));
        }
        if !deps.iter().all(|v| v.is_finite()) {
            return Err(SpaceMaterialError::NonFinite("strain increment"));
        }
        let n = self.rule.mechanisms.len().min(2);
        let e = V6::from_column_slice(deps);
        let scale = deps.iter().map(|v| v * v).sum::<f64>().sqrt();
        let mut found: Vec<SpaceUpdate> = Vec::new();
        for zone in 0..(1usize << n) {
            let active: Vec<bool> = (0..n).map(|i| zone >> i & 1 == 1).collect();
            for pattern in 0..8usize {
                let signs: [f64; 3] =
                    std::array::from_fn(|k| if pattern >> k & 1 == 1 { -1.0 } else { 1.0 });
                let Some(d) = self.zone(&active, signs).try_inverse() else {
                    continue;
                };
                let ds: [f64; 6] = (d * e).into();
                let size = ds.iter().map(|v| v * v).sum::<f64>().sqrt();
                let slack = 1e-12 * size;
                // In its own zone: the shears of its signs, each mechanism
                // loading exactly where the zone says.
                let signs_hold = (0..3).all(|k| signs[k] * ds[3 + k] >= -slack);
                let zone_holds = self
                    .rule
                    .mechanisms
                    .iter()
                    .take(n)
                    .zip(&active)
                    .all(|(m, &a)| {
                        let l = m.loading(&ds);
                        if a { l >= -slack } else { l <= slack }
                    });
                if !(signs_hold && zone_holds) {
                    continue;
                }
                let same = |u: &SpaceUpdate| {
                    (0..6)
                        .map(|k| (u.dsigma[k] - ds[k]).powi(2))
                        .sum::<f64>()
                        .sqrt()
                        <= 1e-9 * size.max(scale)
                };
                if !found.iter().any(same) {
                    let mut loading = [false; 2];
                    loading[..n].copy_from_slice(&active);
                    found.push(SpaceUpdate {
                        dsigma: ds,
                        tangent: std::array::from_fn(|i| std::array::from_fn(|j| d[(i, j)])),
                        loading,
                    });
                }
            }
        }
        match found.len() {
            0 => Err(SpaceMaterialError::NoConsistentZone { deps: *deps }),
            1 => Ok(found[0]),
            count => Err(SpaceMaterialError::Ambiguous { deps: *deps, count }),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::flow3::SpaceMechanism;

    fn unit<const N: usize>(a: [f64; N]) -> [f64; N] {
        let n = a.iter().map(|v| v * v).sum::<f64>().sqrt();
        a.map(|v| v / n)
    }

    /// The `default3d` state at η = 0.70 in its units (one mechanism,
    /// rounded): an isotropic elastic compliance and the fitted rule.
    fn material() -> SpaceMaterial {
        let elastic: [[f64; 6]; 6] = std::array::from_fn(|i| {
            std::array::from_fn(|j| match (i, j) {
                (0, 0) => 1.0 / (3.0 * 0.2),
                _ if i == j => 1.0 / (2.0 * 0.22),
                _ => 0.0,
            })
        });
        SpaceMaterial {
            elastic,
            rule: SpaceRule {
                mechanisms: vec![SpaceMechanism {
                    k: 1.4,
                    n: unit([0.09, 0.93, 0.37]),
                    m: unit([0.39, 0.83, 0.39, 0.08, 0.08, 0.05]),
                    t: [-0.02, 0.01, -0.01],
                }],
                kq: [
                    [0.16, 0.0, -0.001],
                    [0.002, 0.10, -0.003],
                    [-0.007, -0.004, 0.07],
                ],
            },
        }
    }

    #[test]
    fn a_stress_increment_driven_back_by_its_strain_is_itself() {
        let mat = material();
        let mut worst = 0.0_f64;
        for i in 0..200 {
            let t = i as f64;
            let ds: [f64; 6] = std::array::from_fn(|k| ((k as f64 + 1.0) * 1.37 * t + 0.3).sin());
            let de = mat.strain(&ds);
            let up = mat.stress_increment(&de).unwrap();
            let err = (0..6)
                .map(|k| (up.dsigma[k] - ds[k]).powi(2))
                .sum::<f64>()
                .sqrt();
            worst = worst.max(err);
            // The tangent of its zone maps the strain to the stress.
            for r in 0..6 {
                let v: f64 = (0..6).map(|c| up.tangent[r][c] * de[c]).sum();
                assert!((v - up.dsigma[r]).abs() < 1e-9);
            }
            assert_eq!(up.loading[0], mat.rule.mechanisms[0].loading(&ds) > 0.0);
        }
        assert!(worst < 1e-9, "{worst}");
    }

    #[test]
    fn what_cannot_be_driven_is_an_error() {
        let mut mat = material();
        let mut de = [0.0; 6];
        de[1] = f64::NAN;
        assert_eq!(
            mat.stress_increment(&de),
            Err(SpaceMaterialError::NonFinite("strain increment"))
        );
        // A mechanism that softens more than the elastic stiffness can
        // carry: loading along its flow gives no consistent zone or
        // several.
        mat.rule.mechanisms[0].k = -3.0;
        mat.rule.mechanisms[0].m = unit([0.1, 0.9, 0.4, 0.0, 0.0, 0.0]);
        mat.rule.mechanisms[0].n = unit([0.1, 0.9, 0.4]);
        let de = [0.0, 1.0, 0.4, 0.0, 0.0, 0.0];
        assert!(matches!(
            mat.stress_increment(&de),
            Err(SpaceMaterialError::NoConsistentZone { .. } | SpaceMaterialError::Ambiguous { .. })
        ));
    }
}
