//! The checked-in generator of synthetic probe sets: probes of a known flow
//! rule and a known elastic compliance, with optional noise, so that fits
//! can be checked against the parameters that made the data (and the
//! numbers of a fit test are never copied by hand).
//!
//! ```
//! use calib::synthetic::{SyntheticProbes, isotropic_compliance};
//! use calib::{FitOptions, fit_state};
//! use plasticity::{Components, NonCoaxialRule, Sym2};
//! let rule = NonCoaxialRule::new(
//!     3.0,
//!     0.8,
//!     Components::new(0.4, 1.0, 0.0),
//!     Components::new(-0.2, 0.9, 0.35),
//! )?;
//! let probes = SyntheticProbes::new(Sym2::new(-0.85, -1.15, 0.0), isotropic_compliance(0.5, 1.2));
//! let set = probes.generate("eta=0.15", &rule)?;
//! assert_eq!(set.samples.len(), 151);
//! let fit = fit_state(&set, &FitOptions { bootstrap: 0, ..FitOptions::default() })?;
//! assert!((fit.k1() - 3.0).abs() < 1e-9 && (fit.k2() - 0.8).abs() < 1e-9);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use plasticity::{BasisError, Compliance, FlowError, FlowRule, Mandel, StressBasis, Sym2};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::probe::{ProbeSample, ProbeSet};

/// One probe direction of the SPEC §4 set.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ProbeDirection {
    /// Elevation `φ` above the in-plane plane `(d̂, ŝ)`, radians.
    pub elevation: f64,
    /// Azimuth `θ` from `d̂` towards `ŝ`, radians.
    pub azimuth: f64,
    /// The unit increment `cos φ·(cos θ·d̂ + sin θ·ŝ) + sin φ·q̂` (tensor).
    pub unit: Sym2,
}

/// The probe directions of SPEC §4 in the frame `basis`: `rings` rings at
/// elevations `φ_k = k·90°/rings` (`k = 0 … rings−1`; six rings give 0°, 15°,
/// …, 75°) with `per_ring` azimuths `θ_j = j·360°/per_ring` each, and the
/// pole `φ = 90°` (pure out-of-plane increment): `rings·per_ring + 1`
/// directions. With `full_sphere`, the mirrored rings `φ = −φ_k` (`k ≥ 1`)
/// and the pole `φ = −90°` are added, `(2·rings − 1)·per_ring + 2` in all.
/// The order is ring by ring, upward, then the pole, then (full sphere) the
/// lower rings and pole. `rings = 0` gives the pole(s) only.
pub fn probe_directions(
    basis: &StressBasis,
    rings: usize,
    per_ring: usize,
    full_sphere: bool,
) -> Vec<ProbeDirection> {
    use std::f64::consts::{FRAC_PI_2, TAU};
    let dir = |phi: f64, theta: f64| {
        let (sp, cp) = phi.sin_cos();
        let (st, ct) = theta.sin_cos();
        let m: Mandel = basis.d * (cp * ct) + basis.s * (cp * st) + basis.q * sp;
        ProbeDirection {
            elevation: phi,
            azimuth: theta,
            unit: m.tensor(),
        }
    };
    let ring = |phi: f64| (0..per_ring).map(move |j| dir(phi, j as f64 * TAU / per_ring as f64));
    let step = if rings > 0 {
        FRAC_PI_2 / rings as f64
    } else {
        0.0
    };
    let mut out: Vec<ProbeDirection> = (0..rings).flat_map(|k| ring(k as f64 * step)).collect();
    out.push(dir(FRAC_PI_2, 0.0));
    if full_sphere {
        out.extend((1..rings).flat_map(|k| ring(-(k as f64) * step)));
        out.push(dir(-FRAC_PI_2, 0.0));
    }
    out
}

/// An isotropic elastic compliance on Mandel vectors,
/// `C = c_v·d̂⊗d̂ + c_d·(I − d̂⊗d̂)`: `volumetric` on the isotropic direction,
/// `deviatoric` on the two deviatoric ones.
pub fn isotropic_compliance(volumetric: f64, deviatoric: f64) -> Compliance {
    let d = StressBasis::D_HAT;
    let dd = Compliance::outer_mandel(&d, &d);
    let eye = Compliance::new([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]);
    dd * volumetric + (eye - dd) * deviatoric
}

/// A generator of synthetic probe sets at one state.
///
/// Each probe of direction `û` has the target increment `Δσ·û`; the achieved
/// increment is the target plus stress noise; the elastic twin gives
/// `dε_e = C_e·dσ` plus elastic noise, the real run
/// `dε = C_e·dσ + rule(σ, dσ)` plus strain noise. Noise is Gaussian,
/// independent per Mandel component, with a standard deviation per
/// component of `level·scale/√3` (so `level` is the RMS noise-to-signal
/// ratio of the tensor norm): `noise` scales with the RMS over the set of
/// `|dε_p|`, `elastic_noise` with that of `|dε_e|`, `stress_noise` with `Δσ`.
/// The noise vectors are drawn whatever the levels, so that sets differing
/// only in levels carry proportional noise. All probes are converged.
#[derive(Debug, Clone, PartialEq)]
pub struct SyntheticProbes {
    /// The state's stress.
    pub sigma: Sym2,
    /// The elastic compliance `C_e` (Mandel).
    pub elastic: Compliance,
    /// The probe radius `Δσ`.
    pub radius: f64,
    /// Rings of the direction set.
    pub rings: usize,
    /// Directions per ring.
    pub per_ring: usize,
    /// Probe the full sphere (also `dσ_q < 0`).
    pub full_sphere: bool,
    /// Noise of the total strain, relative to the RMS plastic strain.
    pub noise: f64,
    /// Noise of the elastic twin, relative to the RMS elastic strain.
    pub elastic_noise: f64,
    /// Deviation of the achieved from the target stress increment,
    /// relative to `Δσ`.
    pub stress_noise: f64,
    /// Seed of the noise generator (ChaCha8).
    pub seed: u64,
}

impl SyntheticProbes {
    /// The SPEC §4 defaults at `sigma`: `Δσ = 1e-2·p` (or `1e-2·|σ|` where
    /// `p ≤ 0`), six rings of 25 directions and the pole, half sphere, no
    /// noise, seed 0.
    pub fn new(sigma: Sym2, elastic: Compliance) -> SyntheticProbes {
        let p = sigma.pressure();
        SyntheticProbes {
            sigma,
            elastic,
            radius: 1e-2 * if p > 0.0 { p } else { sigma.norm() },
            rings: 6,
            per_ring: 25,
            full_sphere: false,
            noise: 0.0,
            elastic_noise: 0.0,
            stress_noise: 0.0,
            seed: 0,
        }
    }

    /// The direction set of this generator.
    pub fn directions(&self) -> Result<Vec<ProbeDirection>, BasisError> {
        let basis = StressBasis::of(&self.sigma)?;
        Ok(probe_directions(
            &basis,
            self.rings,
            self.per_ring,
            self.full_sphere,
        ))
    }

    /// The probe set of `rule` over this generator's direction set.
    pub fn generate<R: FlowRule + ?Sized>(
        &self,
        state: &str,
        rule: &R,
    ) -> Result<ProbeSet, FlowError> {
        let dirs: Vec<Sym2> = self.directions()?.iter().map(|d| d.unit).collect();
        self.generate_along(state, rule, &dirs)
    }

    /// The probe set of `rule` for the given directions, each scaled by
    /// `radius` as it is (not normalised; a zero direction is a null probe).
    pub fn generate_along<R: FlowRule + ?Sized>(
        &self,
        state: &str,
        rule: &R,
        directions: &[Sym2],
    ) -> Result<ProbeSet, FlowError> {
        let mut rng = ChaCha8Rng::seed_from_u64(self.seed);
        let mut gauss = || gaussian3(&mut rng);
        let mut raw = Vec::with_capacity(directions.len());
        for u in directions {
            let (xs, xe, xp) = (gauss(), gauss(), gauss());
            let dsigma = *u * self.radius + xs * (self.stress_noise * self.radius);
            let de_e = self.elastic.apply(&dsigma);
            let de_p = rule.plastic_strain(&self.sigma, &dsigma)?;
            raw.push((dsigma, de_e, de_p, xe, xp));
        }
        let rms = |values: Vec<f64>| {
            let n = values.len().max(1) as f64;
            (values.iter().map(|v| v * v).sum::<f64>() / n).sqrt()
        };
        let scale_p = rms(raw.iter().map(|r| r.2.norm()).collect()) * self.noise;
        let scale_e = rms(raw.iter().map(|r| r.1.norm()).collect()) * self.elastic_noise;
        let samples = raw
            .into_iter()
            .map(|(dsigma, de_e, de_p, xe, xp)| {
                let deps_e = de_e + xe * scale_e;
                let deps = de_e + de_p + xp * scale_p;
                ProbeSample::new(dsigma, deps, deps_e, true)
            })
            .collect();
        Ok(ProbeSet::new(state, self.sigma, samples))
    }
}

/// A tensor whose three Mandel components are independent standard normal
/// variables divided by `√3` (so `E|x|² = 1`), by the Box–Muller transform.
fn gaussian3(rng: &mut ChaCha8Rng) -> Sym2 {
    let mut normal = || {
        let u1: f64 = 1.0 - rng.random::<f64>(); // (0, 1]
        let u2: f64 = rng.random::<f64>();
        (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
    };
    let k = 1.0 / 3f64.sqrt();
    Mandel::new(normal() * k, normal() * k, normal() * k).tensor()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spec_direction_set() {
        let basis = StressBasis::of(&Sym2::new(-0.8, -1.2, 0.0)).unwrap();
        let half = probe_directions(&basis, 6, 25, false);
        assert_eq!(half.len(), 151);
        let full = probe_directions(&basis, 6, 25, true);
        assert_eq!(full.len(), 277);
        for d in &full {
            assert!((d.unit.norm() - 1.0).abs() < 1e-14);
            let c = basis.components(&d.unit);
            assert!((c.q - d.elevation.sin()).abs() < 1e-14);
        }
        let elevations: Vec<f64> = half
            .iter()
            .step_by(25)
            .map(|d| d.elevation.to_degrees())
            .collect();
        for (got, want) in elevations
            .iter()
            .zip([0.0, 15.0, 30.0, 45.0, 60.0, 75.0, 90.0])
        {
            assert!((got - want).abs() < 1e-12);
        }
        // The pole is the pure out-of-plane direction q̂.
        assert!((half[150].unit - basis.q.tensor()).norm() < 1e-15);
        assert!(half.iter().all(|d| basis.components(&d.unit).q >= -1e-15));
    }

    #[test]
    fn isotropic_compliance_acts_on_parts() {
        let c = isotropic_compliance(0.5, 2.0);
        let iso = c.apply(&Sym2::isotropic(1.0));
        assert!((iso - Sym2::isotropic(0.5)).norm() < 1e-15);
        let dev = c.apply(&Sym2::new(1.0, -1.0, 0.3));
        assert!((dev - Sym2::new(2.0, -2.0, 0.6)).norm() < 1e-15);
        assert_eq!(c.asymmetry(), Some(0.0));
    }

    #[test]
    fn noise_level_is_the_rms_noise_to_signal_ratio() {
        let rule = plasticity::NonCoaxialRule::new(
            2.0,
            0.5,
            plasticity::Components::new(0.3, 1.0, 0.0),
            plasticity::Components::new(0.1, 0.9, 0.4),
        )
        .unwrap();
        let mut g =
            SyntheticProbes::new(Sym2::new(-0.8, -1.2, 0.0), isotropic_compliance(0.5, 1.2));
        g.per_ring = 200;
        let clean = g.generate("s", &rule).unwrap();
        g.noise = 0.1;
        let noisy = g.generate("s", &rule).unwrap();
        let ms = |f: &dyn Fn(usize) -> f64| {
            (0..clean.samples.len()).map(|i| f(i).powi(2)).sum::<f64>() / clean.samples.len() as f64
        };
        let noise = ms(&|i| (noisy.samples[i].deps - clean.samples[i].deps).norm());
        let signal = ms(&|i| clean.samples[i].deps_p().norm());
        let ratio = (noise / signal).sqrt();
        assert!((ratio - 0.1).abs() < 0.01, "{ratio}");
        assert_eq!(noisy.samples[7].deps_e, clean.samples[7].deps_e);
        assert_eq!(noisy.samples[7].dsigma, clean.samples[7].dsigma);
    }

    #[test]
    fn gaussian_has_unit_mean_square() {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let n = 20000;
        let ms: f64 = (0..n)
            .map(|_| gaussian3(&mut rng).norm().powi(2))
            .sum::<f64>()
            / n as f64;
        assert!((ms - 1.0).abs() < 0.03, "{ms}");
    }
}
