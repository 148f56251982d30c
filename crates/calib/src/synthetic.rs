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
//! let set = probes.generate("eta=0.15", &rule)?; // the study's 151 directions
//! assert_eq!(set.samples.len(), 151);
//! let fit = fit_state(&set, &FitOptions { bootstrap: 0, ..FitOptions::default() })?;
//! assert!((fit.k1() - 3.0).abs() < 1e-9 && (fit.k2() - 0.8).abs() < 1e-9);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use plasticity::{
    BasisError, Compliance, FlowError, FlowRule, Mandel, StressBasis, Sym2, probe_directions,
};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::probe::{ProbeSample, ProbeSet};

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
    /// The study's default probes at `sigma`: `Δσ = 1e-2·p` (or `1e-2·|σ|` where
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

    /// The unit stress increments of this generator's direction set: the
    /// study's set of [`plasticity::probe_directions`] (with the pole, and
    /// the lower half with `full_sphere`), in its order, as tensors at the
    /// state's frame.
    pub fn directions(&self) -> Result<Vec<Sym2>, BasisError> {
        let basis = StressBasis::of(&self.sigma)?;
        Ok(
            probe_directions(self.rings, self.per_ring, true, self.full_sphere)
                .iter()
                .map(|d| d.increment(&basis, 1.0))
                .collect(),
        )
    }

    /// The probe set of `rule` over this generator's direction set.
    pub fn generate<R: FlowRule + ?Sized>(
        &self,
        state: &str,
        rule: &R,
    ) -> Result<ProbeSet, FlowError> {
        self.generate_along(state, rule, &self.directions()?)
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
        let sigma = Sym2::new(-0.8, -1.2, 0.1);
        let basis = StressBasis::of(&sigma).unwrap();
        let mut g = SyntheticProbes::new(sigma, isotropic_compliance(1.0, 1.0));
        let half = g.directions().unwrap();
        assert_eq!(half.len(), 151);
        g.full_sphere = true;
        let full = g.directions().unwrap();
        assert_eq!(full.len(), 277);
        for u in &full {
            assert!((u.norm() - 1.0).abs() < 1e-14);
        }
        // Rings of 25 at φ = 0°, 15°, …, 75°, then the pole q̂.
        for (k, ring) in half[..150].chunks(25).enumerate() {
            let phi = (15.0 * k as f64).to_radians();
            for u in ring {
                assert!((basis.components(u).q - phi.sin()).abs() < 1e-14);
            }
        }
        assert!((half[150] - basis.q.tensor()).norm() < 1e-15);
        assert!(full.iter().any(|u| basis.components(u).q < -0.9));
        let set = g
            .generate("s", &plasticity::MultiMechanism::default())
            .unwrap();
        assert!((set.samples[3].dsigma - full[3] * g.radius).norm() < 1e-18);
        assert!((g.radius - 1e-2).abs() < 1e-15, "Δσ = 1e-2·p");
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
