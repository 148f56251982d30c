//! The stress-probe direction set (noncoax `docs/conventions.md`), on the frame `(d̂, ŝ, q̂)`.
//!
//! Directions lie on rings of constant elevation `φ` above the in-plane
//! (coaxial) plane spanned by `d̂` and `ŝ`; on each ring the azimuth `θ` is
//! measured from `d̂` towards `ŝ`:
//! `u = cos φ·(cos θ·d̂ + sin θ·ŝ) + sin φ·q̂`.
//! The standard set has six rings `φ = 0°, 15°, …, 75°` of 25 azimuths
//! `θ = j·360°/25` and the pole `φ = 90°`: 151 directions covering the half
//! sphere `dσ_q ≥ 0`.

use crate::basis::{Components, StressBasis};
use crate::tensor::Sym2;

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
}
