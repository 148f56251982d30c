//! The stress-probe direction sets (noncoax `docs/conventions.md`): in the
//! plane on the frame `(d̂, ŝ, q̂)` ([`probe_directions`]), in space on the
//! principal frame `(d̂, ŝ, ŵ, q̂₂₃, q̂₁₃, q̂₁₂)` ([`space_directions`]).
//!
//! In the plane, directions lie on rings of constant elevation `φ` above the in-plane
//! (coaxial) plane spanned by `d̂` and `ŝ`; on each ring the azimuth `θ` is
//! measured from `d̂` towards `ŝ`:
//! `u = cos φ·(cos θ·d̂ + sin θ·ŝ) + sin φ·q̂`.
//! The standard set has six rings `φ = 0°, 15°, …, 75°` of 25 azimuths
//! `θ = j·360°/25` and the pole `φ = 90°`: 151 directions covering the half
//! sphere `dσ_q ≥ 0`.
//!
//! In space, see [`SpaceDesign`].

use crate::basis::{Components, StressBasis};
use crate::basis3::{Components3, Plane, StressBasis3};
use crate::tensor::Sym2;
use crate::tensor3::Sym3;

/// One probe direction.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct ProbeDirection {
    /// Position in the set.
    pub index: usize,
    /// Ring number (0 for the in-plane ring; the pole has its own number).
    pub ring: usize,
    /// Elevation `φ` in degrees (negative below the plane in a full sphere).
    pub elevation_deg: f64,
    /// Azimuth `θ` in degrees.
    pub azimuth_deg: f64,
    /// The unit direction in the frame `(d̂, ŝ, q̂)`.
    pub unit: Components,
}

impl ProbeDirection {
    /// The stress increment of size `size` along this direction at a state
    /// with frame `basis`.
    pub fn increment(&self, basis: &StressBasis, size: f64) -> Sym2 {
        basis.tensor(&self.unit) * size
    }
}

/// The direction set: `rings` rings at elevations `k·90°/rings` for
/// `k = 0 … rings−1` (also negative ones for a full sphere), `per_ring`
/// azimuths each, and the pole(s) if `pole`.
pub fn probe_directions(
    rings: usize,
    per_ring: usize,
    pole: bool,
    full_sphere: bool,
) -> Vec<ProbeDirection> {
    let mut elevations: Vec<f64> = (0..rings).map(|k| k as f64 * 90.0 / rings as f64).collect();
    if full_sphere {
        let below: Vec<f64> = elevations.iter().skip(1).map(|e| -e).collect();
        elevations.extend(below);
    }
    let mut out = Vec::new();
    for (ring, &phi) in elevations.iter().enumerate() {
        for j in 0..per_ring {
            let theta = j as f64 * 360.0 / per_ring as f64;
            out.push(direction(out.len(), ring, phi, theta));
        }
    }
    if pole {
        out.push(direction(out.len(), elevations.len(), 90.0, 0.0));
        if full_sphere {
            out.push(direction(out.len(), elevations.len() + 1, -90.0, 0.0));
        }
    }
    out
}

fn direction(index: usize, ring: usize, phi_deg: f64, theta_deg: f64) -> ProbeDirection {
    let (sp, cp) = phi_deg.to_radians().sin_cos();
    let (st, ct) = theta_deg.to_radians().sin_cos();
    // The pole has cos φ = 6e-17 in floating point: make it exactly q̂.
    let cp = if phi_deg.abs() == 90.0 { 0.0 } else { cp };
    let sp = if phi_deg.abs() == 90.0 {
        phi_deg.signum()
    } else {
        sp
    };
    ProbeDirection {
        index,
        ring,
        elevation_deg: phi_deg,
        azimuth_deg: theta_deg,
        unit: Components::new(cp * ct, cp * st, sp),
    }
}

/// The probe directions of a 3D state, in six dimensions: the unit sphere
/// of the coaxial subspace `(d̂, ŝ, ŵ)` and, for each principal plane, the
/// directions that lean from that sphere towards the plane's shear `q̂ₖ`.
///
/// - **The coaxial sphere** at a spacing `Δ` ([`coaxial_sphere`]): rings of
///   constant Lode elevation `ψ = j·90°/R` above the circle of `d̂` and `ŝ`
///   (`R = round(90°/Δ)`, `|j| < R`), each of `round(360°·cos ψ/Δ)`
///   azimuths `θ` from `d̂` towards `ŝ` (at least one), and the poles `±ŵ`:
///   `c = cos ψ·(cos θ·d̂ + sin θ·ŝ) + sin ψ·ŵ`. At `Δ = 90°` it is the six
///   axes `±d̂, ±ŝ, ±ŵ`; at `Δ = 30°`, 46 directions.
/// - **Towards each shear**, rings of elevation `φ = j·90°/R'` above the
///   coaxial sphere (`R' = round(90°/Δ_q)`, `0 < j < R'`), each over the
///   coaxial sphere of spacing `Δ_q/cos φ` (so that neighbours stay about
///   `Δ_q` apart), `u = cos φ·c + sin φ·q̂ₖ`, and the pole `q̂ₖ` itself.
///
/// **The symmetry that halves it.** A coaxial state is unchanged by the
/// reflection of any principal direction, `nᵢ → −nᵢ`, which turns the sign
/// of the shears of the two planes holding `nᵢ`. The coaxial plastic strain
/// of an increment is therefore that of its reflection, and the
/// non-coaxial strain turns with it: an increment with `dσ:q̂ₖ < 0` tells
/// nothing that one with `dσ:q̂ₖ > 0` does not. The shear directions are
/// taken with `dσ:q̂ₖ > 0` only, as the plane's set is a half sphere.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct SpaceDesign {
    /// Spacing `Δ` of the coaxial sphere, in degrees.
    pub coaxial_spacing_deg: f64,
    /// Spacing `Δ_q` of the rings towards each shear, in degrees (90: the
    /// poles `q̂ₖ` only).
    pub shear_spacing_deg: f64,
}

/// One probe direction of a 3D state.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct SpaceDirection {
    /// Position in the set.
    pub index: usize,
    /// The plane whose shear it leans towards (`None`: a coaxial
    /// direction).
    pub plane: Option<Plane>,
    /// Elevation `φ` towards that shear, in degrees (0 for a coaxial
    /// direction, 90 for the pole `q̂ₖ`).
    pub elevation_deg: f64,
    /// The unit direction on the principal frame.
    pub unit: Components3,
}

impl SpaceDirection {
    /// The stress increment of size `size` along this direction at a state
    /// with principal frame `basis`.
    pub fn increment(&self, basis: &StressBasis3, size: f64) -> Sym3 {
        let t = basis.tensor(&self.unit);
        Sym3::from_mandel(t.mandel() * size)
    }

    /// Its group in a probe table: `coaxial`, or the plane's shear it
    /// leans towards (`q23`, `q13`, `q12`).
    pub fn group(&self) -> &'static str {
        match self.plane {
            None => "coaxial",
            Some(Plane::P23) => "q23",
            Some(Plane::P13) => "q13",
            Some(Plane::P12) => "q12",
        }
    }
}

/// The unit directions `(c_d, c_s, c_w)` of the coaxial sphere of spacing
/// `spacing_deg` (see [`SpaceDesign`]), the circle `ψ = 0` first (from
/// `d̂`), then the rings in increasing `ψ`, then `+ŵ` and `−ŵ`.
pub fn coaxial_sphere(spacing_deg: f64) -> Vec<[f64; 3]> {
    let rings = ((90.0 / spacing_deg).round() as i64).max(1);
    let mut lodes: Vec<i64> = vec![0];
    for j in 1..rings {
        lodes.extend([-j, j]);
    }
    lodes[1..].sort_unstable();
    let mut out = Vec::new();
    for j in lodes {
        let psi = j as f64 * 90.0 / rings as f64;
        let (sp, cp) = psi.to_radians().sin_cos();
        let n = ((360.0 * cp / spacing_deg).round() as usize).max(1);
        for i in 0..n {
            let (st, ct) = (i as f64 * 360.0 / n as f64).to_radians().sin_cos();
            out.push([cp * ct, cp * st, sp]);
        }
    }
    out.push([0.0, 0.0, 1.0]);
    out.push([0.0, 0.0, -1.0]);
    out
}

/// The direction set of `design`: the coaxial sphere, then for each plane
/// in the order `(2,3), (1,3), (1,2)` its rings in increasing elevation and
/// its pole.
pub fn space_directions(design: &SpaceDesign) -> Vec<SpaceDirection> {
    let mut out = Vec::new();
    for c in coaxial_sphere(design.coaxial_spacing_deg) {
        out.push(SpaceDirection {
            index: out.len(),
            plane: None,
            elevation_deg: 0.0,
            unit: Components3 {
                d: c[0],
                s: c[1],
                w: c[2],
                q: [0.0; 3],
            },
        });
    }
    let rings = ((90.0 / design.shear_spacing_deg).round() as usize).max(1);
    for (k, plane) in Plane::ALL.into_iter().enumerate() {
        for j in 1..rings {
            let phi = j as f64 * 90.0 / rings as f64;
            let (sp, cp) = phi.to_radians().sin_cos();
            for c in coaxial_sphere(design.shear_spacing_deg / cp) {
                let mut q = [0.0; 3];
                q[k] = sp;
                out.push(SpaceDirection {
                    index: out.len(),
                    plane: Some(plane),
                    elevation_deg: phi,
                    unit: Components3 {
                        d: cp * c[0],
                        s: cp * c[1],
                        w: cp * c[2],
                        q,
                    },
                });
            }
        }
        let mut q = [0.0; 3];
        q[k] = 1.0;
        out.push(SpaceDirection {
            index: out.len(),
            plane: Some(plane),
            elevation_deg: 90.0,
            unit: Components3 {
                q,
                ..Components3::default()
            },
        });
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_standard_set_has_151_unit_directions_on_the_upper_half() {
        let set = probe_directions(6, 25, true, false);
        assert_eq!(set.len(), 151);
        for d in &set {
            assert!((d.unit.norm() - 1.0).abs() < 1e-15);
            assert!(d.unit.q >= 0.0);
        }
        assert_eq!(set[150].unit, Components::new(0.0, 0.0, 1.0));
        // θ = 0 on the in-plane ring is pure isotropic loading along d̂.
        assert_eq!(set[0].unit, Components::new(1.0, 0.0, 0.0));
        assert_eq!(set.iter().filter(|d| d.unit.q == 0.0).count(), 25);
    }

    #[test]
    fn the_full_sphere_mirrors_the_half() {
        let set = probe_directions(6, 25, true, true);
        assert_eq!(set.len(), 11 * 25 + 2);
        for d in set.iter().filter(|d| d.elevation_deg > 0.0) {
            let m = set
                .iter()
                .find(|e| e.elevation_deg == -d.elevation_deg && e.azimuth_deg == d.azimuth_deg)
                .expect("mirror direction");
            assert_eq!(m.unit.d, d.unit.d);
            assert_eq!(m.unit.s, d.unit.s);
            assert_eq!(m.unit.q, -d.unit.q);
        }
    }

    fn norm(u: &Components3) -> f64 {
        (u.d * u.d + u.s * u.s + u.w * u.w + u.q.iter().map(|v| v * v).sum::<f64>()).sqrt()
    }

    #[test]
    fn the_coarsest_space_set_is_the_axes_of_the_frame() {
        let set = space_directions(&SpaceDesign {
            coaxial_spacing_deg: 90.0,
            shear_spacing_deg: 90.0,
        });
        assert_eq!(set.len(), 9);
        let axes: Vec<[f64; 6]> = set
            .iter()
            .map(|d| {
                let u = d.unit;
                [u.d, u.s, u.w, u.q[0], u.q[1], u.q[2]].map(|v| (v * 1e12).round() / 1e12 + 0.0)
            })
            .collect();
        for k in 0..6 {
            let mut e = [0.0; 6];
            e[k] = 1.0;
            assert!(axes.contains(&e), "axis {k} missing from {axes:?}");
        }
    }

    #[test]
    fn space_sets_are_unit_spread_and_on_the_positive_shears() {
        for (dc, dq, n) in [(30.0, 45.0, 73), (15.0, 22.5, 601)] {
            let set = space_directions(&SpaceDesign {
                coaxial_spacing_deg: dc,
                shear_spacing_deg: dq,
            });
            assert_eq!(set.len(), n, "{dc}, {dq}");
            for (i, d) in set.iter().enumerate() {
                assert_eq!(d.index, i);
                assert!((norm(&d.unit) - 1.0).abs() < 1e-14);
                match d.plane {
                    None => assert_eq!(d.unit.q, [0.0; 3]),
                    Some(p) => {
                        let k = Plane::ALL.iter().position(|&x| x == p).unwrap();
                        assert!(d.unit.q[k] > 0.0);
                        assert_eq!(d.unit.q.iter().filter(|&&v| v != 0.0).count(), 1);
                    }
                }
            }
            // Every coaxial direction has a neighbour within about the
            // spacing, and none is repeated.
            let coaxial: Vec<&SpaceDirection> = set.iter().filter(|d| d.plane.is_none()).collect();
            for a in &coaxial {
                let mut nearest = f64::INFINITY;
                for b in &coaxial {
                    if a.index != b.index {
                        let c = a.unit.d * b.unit.d + a.unit.s * b.unit.s + a.unit.w * b.unit.w;
                        nearest = nearest.min(c.clamp(-1.0, 1.0).acos().to_degrees());
                    }
                }
                assert!(
                    nearest > 0.3 * dc && nearest < 1.2 * dc,
                    "{nearest} at {dc}"
                );
            }
        }
    }
}
