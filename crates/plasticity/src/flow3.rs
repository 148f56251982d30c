//! The multi-mechanism flow rule in three dimensions, on the principal
//! frame of a stress ([`StressBasis3`]):
//!
//! `dε_p = Σᵢ Kᵢ·N̂ᵢ·<M̂ᵢ:dσ̃> + K_q·dσ_q`
//!
//! - each coaxial mechanism `i` has a flow direction `N̂ᵢ` in the coaxial
//!   subspace `(d̂, ŝ, ŵ)` (with the shears `tᵢ` that come with it at a
//!   state short of the frame's symmetry) and a loading direction `M̂ᵢ` with three coaxial
//!   components and one per principal plane, which act on the increment
//!   with its shears taken by magnitude, `dσ̃ = (dσ_d, dσ_s, dσ_w, |dσ_q₂₃|,
//!   |dσ_q₁₃|, |dσ_q₁₂|)`;
//! - the non-coaxial part is linear: `K_q`, a 3×3 matrix over the shears of
//!   the three principal planes (its diagonal the modulus of each plane,
//!   its off-diagonal terms the coupling between planes).
//!
//! **Why magnitudes.** A coaxial state is unchanged by the reflection of a
//! principal direction, which turns the sign of the shears of the two
//! planes holding it. The coaxial plastic strain must then be the same for
//! an increment and its reflection, which `|dσ_qₖ|` keeps (a term linear in
//! `dσ_qₖ` would not); the non-coaxial strain must turn with the shears,
//! which the linear `K_q·dσ_q` does. The same symmetry asks `K_q` to be
//! diagonal: a coupling `∂dε_qⱼ/∂dσ_qₖ`, `j ≠ k`, changes sign under the
//! reflection that turns one of the two shears and not the other. A fit
//! that finds off-diagonal terms beyond their intervals therefore measures
//! how far a state is from that symmetry. (In the plane the same argument
//! gives the rule of [`crate::NonCoaxialRule`], evaluated on `|dσ_q|`.)

use crate::basis3::{Components3, StressBasis3};
use crate::tensor3::Sym3;

/// One coaxial mechanism of a [`SpaceRule`].
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct SpaceMechanism {
    /// Its plastic modulus `K ≥ 0`.
    pub k: f64,
    /// Flow direction `N̂` on `(d̂, ŝ, ŵ)`, a unit vector.
    pub n: [f64; 3],
    /// Loading direction `M̂` on `(d̂, ŝ, ŵ, |q̂₂₃|, |q̂₁₃|, |q̂₁₂|)`, a unit
    /// vector.
    pub m: [f64; 6],
    /// The plastic shears of the principal planes that come with a unit of
    /// flow along `N̂`: zero at a state with the symmetry of its principal
    /// frame, so a measure of how far a state is from it (its fabric's
    /// axes not quite the stress's).
    #[cfg_attr(feature = "serde", serde(default))]
    pub t: [f64; 3],
}

/// The rule `dε_p = Σᵢ Kᵢ·N̂ᵢ·<M̂ᵢ:dσ̃> + K_q·dσ_q` (see the module's page).
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct SpaceRule {
    /// The coaxial mechanisms.
    pub mechanisms: Vec<SpaceMechanism>,
    /// `K_q`: row `j`, column `k` maps the shear of plane `k` to the
    /// plastic shear of plane `j`, planes in the order `(2,3), (1,3),
    /// (1,2)`.
    pub kq: [[f64; 3]; 3],
}

/// The components `(d, s, w, q₂₃, q₁₃, q₁₂)` of `c`.
pub fn frame_array(c: &Components3) -> [f64; 6] {
    [c.d, c.s, c.w, c.q[0], c.q[1], c.q[2]]
}

/// The components of the frame array `a`.
pub fn frame_components(a: &[f64; 6]) -> Components3 {
    Components3 {
        d: a[0],
        s: a[1],
        w: a[2],
        q: [a[3], a[4], a[5]],
    }
}

/// `dσ̃`: the increment's frame components with its shears by magnitude.
pub fn loading_measure(dsigma: &[f64; 6]) -> [f64; 6] {
    [
        dsigma[0],
        dsigma[1],
        dsigma[2],
        dsigma[3].abs(),
        dsigma[4].abs(),
        dsigma[5].abs(),
    ]
}

impl SpaceMechanism {
    /// `M̂:dσ̃` of the frame increment `dsigma`.
    pub fn loading(&self, dsigma: &[f64; 6]) -> f64 {
        let x = loading_measure(dsigma);
        (0..6).map(|k| self.m[k] * x[k]).sum()
    }
}

impl SpaceRule {
    /// A rule without mechanisms or non-coaxial moduli (no plastic strain).
    pub fn rigid() -> SpaceRule {
        SpaceRule {
            mechanisms: Vec::new(),
            kq: [[0.0; 3]; 3],
        }
    }

    /// The plastic strain of the frame increment `dsigma`, on the frame.
    pub fn on_frame(&self, dsigma: &[f64; 6]) -> [f64; 6] {
        let mut out = [0.0; 6];
        for m in &self.mechanisms {
            let l = m.k * m.loading(dsigma).max(0.0);
            for k in 0..3 {
                out[k] += l * m.n[k];
                out[3 + k] += l * m.t[k];
            }
        }
        for j in 0..3 {
            out[3 + j] += (0..3).map(|k| self.kq[j][k] * dsigma[3 + k]).sum::<f64>();
        }
        out
    }

    /// The plastic strain of the increment `dsigma` at a state of frame
    /// `basis`, as a tensor.
    pub fn plastic_strain(&self, basis: &StressBasis3, dsigma: &Sym3) -> Sym3 {
        let c = frame_array(&basis.components(dsigma));
        basis.tensor(&frame_components(&self.on_frame(&c)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rule() -> SpaceRule {
        let n = [0.2f64, 0.9, 0.1];
        let nn = n.iter().map(|v| v * v).sum::<f64>().sqrt();
        let m = [0.3f64, 0.8, 0.2, 0.3, 0.2, 0.1];
        let mm = m.iter().map(|v| v * v).sum::<f64>().sqrt();
        SpaceRule {
            mechanisms: vec![SpaceMechanism {
                k: 2.0,
                n: n.map(|v| v / nn),
                m: m.map(|v| v / mm),
                t: [0.0; 3],
            }],
            kq: [[0.7, 0.0, 0.0], [0.0, 0.5, 0.0], [0.0, 0.0, 0.3]],
        }
    }

    #[test]
    fn a_reflection_keeps_the_coaxial_strain_and_turns_the_shears() {
        let r = rule();
        let ds = [0.1, 0.5, -0.2, 0.3, 0.2, -0.4];
        let e = r.on_frame(&ds);
        // n1 → −n1 turns the shears of the planes (1,3) and (1,2).
        let reflected = [ds[0], ds[1], ds[2], ds[3], -ds[4], -ds[5]];
        let f = r.on_frame(&reflected);
        assert_eq!(&e[..4], &f[..4]);
        // (With no shears of its flow, `t = 0`, the symmetric state's.)
        assert_eq!((e[4], e[5]), (-f[4], -f[5]));
    }

    #[test]
    fn unloading_leaves_only_the_non_coaxial_part() {
        let r = rule();
        let ds = [-0.3, -0.8, -0.2, 0.1, 0.0, 0.0];
        let e = r.on_frame(&ds);
        assert!(r.mechanisms[0].loading(&ds) < 0.0);
        assert_eq!(&e[..3], &[0.0; 3]);
        assert!((e[3] - 0.07).abs() < 1e-15);
    }

    #[test]
    fn the_tensor_form_is_the_frame_form_on_the_basis() {
        let sigma = Sym3::new(-2.0, -1.0, -3.0, 0.1, -0.2, 0.3);
        let basis = StressBasis3::of(&sigma).unwrap();
        let r = rule();
        let ds = Sym3::new(0.01, -0.02, 0.03, 0.004, 0.005, -0.006);
        let e = r.plastic_strain(&basis, &ds);
        let on = r.on_frame(&frame_array(&basis.components(&ds)));
        let back = frame_array(&basis.components(&e));
        for k in 0..6 {
            assert!((on[k] - back[k]).abs() < 1e-15, "{on:?} {back:?}");
        }
    }
}
