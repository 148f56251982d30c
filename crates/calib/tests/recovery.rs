//! Recovery of known parameters from synthetic probe sets (the checked-in
//! generator `calib::synthetic`), with and without noise, with the
//! unloading probes every direction set holds.

use calib::synthetic::{SyntheticProbes, isotropic_compliance};
use calib::{FitOptions, HingeStatus, ProbeSet, StateFit, Zone, fit_state};
use plasticity::{
    Compliance, Components, FlowError, FlowRule, Mechanism, MechanismKind, MultiMechanism,
    NonCoaxialRule, StressBasis, Sym2,
};

/// A state at η = 0.15 with σxy ≠ 0, so the frame is not the coordinate one.
fn sigma() -> Sym2 {
    Sym2::new(-0.85, -1.15, 0.0).rotated(0.4)
}

fn rule() -> NonCoaxialRule {
    NonCoaxialRule::new(
        3.0,
        0.8,
        Components::new(0.4, 1.0, 0.0),
        Components::new(-0.2, 0.9, 0.35),
    )
    .unwrap()
}

fn probes(noise: f64, seed: u64) -> SyntheticProbes {
    let mut g = SyntheticProbes::new(sigma(), isotropic_compliance(0.5, 1.2));
    g.noise = noise;
    g.seed = seed;
    g
}

fn quick() -> FitOptions {
    FitOptions {
        bootstrap: 0,
        ..FitOptions::default()
    }
}

/// The largest relative error over K1, K2 and the components of M̂1, N̂1.
fn worst_error(fit: &StateFit, truth: &NonCoaxialRule) -> f64 {
    let rel = |a: f64, b: f64| (a - b).abs() / b.abs();
    [
        rel(fit.k1(), truth.k1()),
        rel(fit.k2(), truth.k2()),
        (fit.m1() - truth.m1()).norm(),
        (fit.n1() - truth.n1()).norm(),
    ]
    .into_iter()
    .fold(0.0, f64::max)
}

#[test]
fn noise_free_probes_give_the_generating_parameters() {
    let set = probes(0.0, 0).generate("s", &rule()).unwrap();
    let fit = fit_state(&set, &quick()).unwrap();
    assert!(
        worst_error(&fit, &rule()) < 1e-8,
        "{}",
        worst_error(&fit, &rule())
    );
    assert!((fit.k2_over_k1 - 0.8 / 3.0).abs() < 1e-8);
    assert_eq!(fit.rule_fit.hinge.status, HingeStatus::Converged);
    assert!(fit.rule_fit.hinge.r2.unwrap() > 1.0 - 1e-12);
    assert!(fit.rule_fit.k2_fit.as_ref().unwrap().r2.unwrap() > 1.0 - 1e-12);
    assert!(fit.rule_fit.direction.line_fraction > 1.0 - 1e-12);
    // The set holds unloading probes, and the fit left them unloaded.
    let n = set.samples.len();
    assert!(fit.rule_fit.hinge.n_loading > 20 && fit.rule_fit.hinge.n_loading < n - 20);
    assert_eq!(fit.n_probes, 151);
    assert_eq!(fit.n_converged, 151);
    assert_eq!(fit.used.len(), 151);
}

#[test]
fn error_shrinks_with_the_noise() {
    // The same seed at every level: the noise vectors are proportional, so
    // the error must fall with the level, and stay within a bound ∝ level.
    let levels = [0.05, 0.01, 0.002, 0.0];
    let errors: Vec<f64> = levels
        .iter()
        .map(|&nu| {
            let set = probes(nu, 3).generate("s", &rule()).unwrap();
            worst_error(&fit_state(&set, &quick()).unwrap(), &rule())
        })
        .collect();
    for (&nu, &err) in levels.iter().zip(&errors) {
        assert!(err <= 0.2 * nu + 1e-8, "noise {nu}: error {err}");
    }
    for w in errors.windows(2) {
        assert!(
            w[1] < w[0],
            "errors do not shrink with the noise: {errors:?}"
        );
    }
}

#[test]
fn noisy_elastic_twins_and_stress_scatter_are_tolerated() {
    let mut g = probes(0.01, 11);
    g.elastic_noise = 0.002;
    g.stress_noise = 0.01;
    let set = g.generate("s", &rule()).unwrap();
    let fit = fit_state(&set, &quick()).unwrap();
    assert!(
        worst_error(&fit, &rule()) < 0.02,
        "{}",
        worst_error(&fit, &rule())
    );
    let r2 = fit.elastic.r2.unwrap();
    assert!(r2 < 1.0 && r2 > 0.999, "elastic R² {r2}");
}

#[test]
fn full_sphere_probes_are_read_with_the_mirror_rule() {
    let mut g = probes(0.0, 0);
    g.full_sphere = true;
    let set = g.generate("s", &rule()).unwrap();
    let basis = StressBasis::of(&sigma()).unwrap();
    assert!(
        set.samples
            .iter()
            .any(|s| basis.components(&s.dsigma).q < -1e-6)
    );
    let fit = fit_state(&set, &quick()).unwrap();
    assert!(
        worst_error(&fit, &rule()) < 1e-8,
        "{}",
        worst_error(&fit, &rule())
    );
}

/// The true loading measure `M̂1:dσ̂` of each probe (with `|dσ_q|`).
fn true_loading(set: &ProbeSet, truth: &NonCoaxialRule) -> Vec<f64> {
    let basis = StressBasis::of(&set.sigma).unwrap();
    set.samples
        .iter()
        .map(|s| {
            let c = basis.components(&s.dsigma);
            truth.loading(&c) / c.norm()
        })
        .collect()
}

#[test]
fn the_loading_zone_is_the_fit_s_own() {
    // Noise-free: the zone is exactly the true one, including probes that
    // load the mechanism only slightly (added just inside and just outside
    // the boundary, where a threshold on the strain would have to guess).
    let truth = rule();
    let basis = StressBasis::of(&sigma()).unwrap();
    let mut dirs: Vec<Sym2> = probes(0.0, 0).directions().unwrap();
    // A direction in the boundary plane M̂1:u = 0, then tilted by ±1e-4.
    let m = basis.tensor(&truth.m1());
    let w = basis.tensor(&Components::new(1.0, 0.0, 0.0));
    let along = (w - m * w.ddot(&m)).direction().unwrap();
    for tilt in [1e-4, -1e-4, 3e-4, -3e-4] {
        dirs.push((along + m * tilt).direction().unwrap());
    }
    let set = probes(0.0, 0).generate_along("s", &truth, &dirs).unwrap();
    let fit = fit_state(&set, &quick()).unwrap();
    let want: Vec<bool> = true_loading(&set, &truth)
        .iter()
        .map(|&l| l > 0.0)
        .collect();
    assert_eq!(fit.rule_fit.hinge.loading, want);

    // With noise, half of the unloading probes show a positive strain along
    // N̂1; the zone found by the fit still agrees with the true one away
    // from the boundary, where reading the sign of the strain does not.
    let set = probes(0.03, 5).generate("s", &truth).unwrap();
    let fit = fit_state(&set, &quick()).unwrap();
    let lam = true_loading(&set, &truth);
    let n1 = fit.n1();
    let mut fit_wrong = 0;
    let mut sign_wrong = 0;
    for (k, s) in set.samples.iter().enumerate() {
        if lam[k].abs() < 0.05 {
            continue;
        }
        let truly = lam[k] > 0.0;
        fit_wrong += usize::from(fit.rule_fit.hinge.loading[k] != truly);
        let y = n1.dot(&basis.components(&s.deps_p()));
        sign_wrong += usize::from((y > 0.0) != truly);
    }
    assert_eq!(fit_wrong, 0);
    assert!(
        sign_wrong > 15,
        "the sign of y misclassifies only {sign_wrong}"
    );
}

#[test]
fn bootstrap_intervals_cover_the_truth() {
    let truth = rule();
    let opts = FitOptions {
        bootstrap: 100,
        ..FitOptions::default()
    };
    let (mut k1, mut k2, mut ratio, mut m1q, mut n1d) = (0, 0, 0, 0, 0);
    let runs = 200;
    let inside = |iv: [f64; 2], v: f64| usize::from(iv[0] <= v && v <= iv[1]);
    for seed in 0..runs {
        let set = probes(0.03, 100 + seed).generate("s", &truth).unwrap();
        let fit = fit_state(&set, &opts).unwrap();
        let b = fit.bootstrap.unwrap();
        assert_eq!(b.failed, 0);
        let iv = b.intervals.unwrap();
        k1 += inside(iv.k1, truth.k1());
        k2 += inside(iv.k2, truth.k2());
        ratio += inside(iv.k2_over_k1, truth.k2() / truth.k1());
        m1q += inside(iv.m1[2], truth.m1().q);
        n1d += inside(iv.n1[0], truth.n1().d);
        // The point estimate lies inside its own interval.
        assert!(iv.k1[0] <= fit.k1() && fit.k1() <= iv.k1[1]);
    }
    // Nominal coverage 95 %. Percentile intervals from a hundred resamples
    // of 151 probes cover a little less (measured: 182 to 188 of these
    // 200). At least 174 of 200: an interval of true coverage 92 % fails
    // this with probability 0.5 %, one of 80 % passes it with 0.6 % (20
    // runs with 15 hits, as before, passed an 80 % interval four times in
    // five).
    for (name, hits) in [
        ("k1", k1),
        ("k2", k2),
        ("k2/k1", ratio),
        ("m1.q", m1q),
        ("n1.d", n1d),
    ] {
        assert!(hits >= 174, "{name}: {hits}/{runs}");
    }
}

fn k1_width(noise: f64, per_ring: usize) -> f64 {
    let mut g = probes(noise, 7);
    g.per_ring = per_ring;
    let set = g.generate("s", &rule()).unwrap();
    let iv = fit_state(&set, &FitOptions::default())
        .unwrap()
        .bootstrap
        .unwrap()
        .intervals
        .unwrap();
    iv.k1[1] - iv.k1[0]
}

#[test]
fn bootstrap_intervals_shrink_with_less_noise_and_more_probes() {
    let wide = k1_width(0.05, 25);
    assert!(k1_width(0.01, 25) < 0.3 * wide);
    assert!(k1_width(0.05, 100) < 0.75 * wide);
    assert!(k1_width(0.0, 25) < 1e-9);
}

#[test]
fn bootstrap_is_reproducible_from_its_seed() {
    let set = probes(0.02, 1).generate("s", &rule()).unwrap();
    let a = fit_state(&set, &FitOptions::default()).unwrap();
    let b = fit_state(&set, &FitOptions::default()).unwrap();
    assert_eq!(a.bootstrap, b.bootstrap);
    let other = FitOptions {
        seed: 99,
        ..FitOptions::default()
    };
    let c = fit_state(&set, &other).unwrap();
    assert_ne!(
        a.bootstrap.unwrap().intervals,
        c.bootstrap.unwrap().intervals
    );
}

#[test]
fn elastic_fit_reproduces_the_elastic_compliance() {
    // An anisotropic, symmetric compliance (as a fabric would give).
    let ce = Compliance::new([[0.9, -0.3, 0.1], [-0.3, 1.4, -0.05], [0.1, -0.05, 1.1]]);
    let mut g = probes(0.0, 0);
    g.elastic = ce;
    let set = g.generate("s", &rule()).unwrap();
    let fit = fit_state(&set, &quick()).unwrap();
    assert!((fit.elastic.compliance - ce).norm() < 1e-12 * ce.norm());
    assert!(fit.elastic.r2.unwrap() > 1.0 - 1e-12);
    assert!(fit.elastic.asymmetry.unwrap() < 1e-12);
    assert!(fit.elastic.relative_rms.unwrap() < 1e-12);
}

#[test]
fn linear_fit_measures_incremental_non_linearity() {
    // The piecewise-linear rule is not incrementally linear: the constant
    // compliance leaves clear deviations...
    let set = probes(0.0, 0).generate("s", &rule()).unwrap();
    let fit = fit_state(&set, &quick()).unwrap();
    let r2 = fit.linear.r2.unwrap();
    assert!(r2 < 0.95, "linear R² {r2}");
    assert!(fit.linear.relative_rms.unwrap() > 0.1);
    assert_eq!(fit.linear.residuals.len(), 151);
    // ... while a rule whose mechanisms act in both senses is linear.
    let basis = StressBasis::of(&sigma()).unwrap();
    let t = |c: Components| basis.tensor(&c);
    let linear = MultiMechanism::new(vec![
        Mechanism::new(
            2.0,
            t(Components::new(0.3, 1.0, 0.0)),
            t(Components::new(0.1, 1.0, 0.2)),
            MechanismKind::Linear,
        )
        .unwrap(),
        Mechanism::new(
            0.5,
            basis.q.tensor(),
            basis.q.tensor(),
            MechanismKind::Linear,
        )
        .unwrap(),
    ]);
    let set = probes(0.0, 0).generate("s", &linear).unwrap();
    let fit = calib::fit_linear(
        &set.samples.iter().map(|s| s.dsigma).collect::<Vec<_>>(),
        &set.samples.iter().map(|s| s.deps_p()).collect::<Vec<_>>(),
    )
    .unwrap();
    assert!(fit.r2.unwrap() > 1.0 - 1e-12);
    let want = linear.compliance(&sigma(), &basis.d.tensor()).unwrap();
    assert!((fit.compliance - want).norm() < 1e-10 * want.norm());
    assert!(
        fit.asymmetry.unwrap() > 0.01,
        "K·N̂⊗M̂ with N̂ ≠ M̂ is not symmetric"
    );
}

/// The non-coaxial rule with an out-of-plane modulus that grows with the
/// loading of mechanism 1: `K2·(1 + b·<M̂1:dσ̂>)`.
struct LoadDependentK2 {
    base: NonCoaxialRule,
    b: f64,
}

impl FlowRule for LoadDependentK2 {
    fn plastic_strain(&self, sigma: &Sym2, dsigma: &Sym2) -> Result<Sym2, FlowError> {
        let basis = StressBasis::of(sigma)?;
        let c = basis.components(dsigma);
        let mut e = self.base.plastic_strain_components(&c);
        let lam = (self.base.loading(&c) / c.norm()).max(0.0);
        e.q *= 1.0 + self.b * lam;
        Ok(basis.tensor(&e))
    }
    fn compliance(&self, _: &Sym2, _: &Sym2) -> Result<plasticity::Compliance, FlowError> {
        unimplemented!("not needed by the generator")
    }
}

#[test]
fn k2_per_bin_of_loading() {
    let opts = FitOptions {
        bootstrap: 0,
        k2_bins: 3,
        ..FitOptions::default()
    };
    let set = probes(0.0, 0).generate("s", &rule()).unwrap();
    let fit = fit_state(&set, &opts).unwrap();
    assert_eq!(fit.k2_bins.len(), 4);
    assert_eq!(fit.k2_bins[0].zone, Zone::Unloading);
    assert_eq!(fit.k2_bins.iter().map(|b| b.n).sum::<usize>(), 151);
    for b in &fit.k2_bins {
        if let Some(k) = b.k2 {
            assert!((k - 0.8).abs() < 1e-9, "{b:?}");
        }
    }
    let rising = LoadDependentK2 {
        base: rule(),
        b: 1.0,
    };
    let set = probes(0.0, 0).generate("s", &rising).unwrap();
    let fit = fit_state(&set, &opts).unwrap();
    let k: Vec<f64> = fit.k2_bins.iter().map(|b| b.k2.unwrap()).collect();
    assert!((k[0] - 0.8).abs() < 1e-9, "unloading zone keeps K2: {k:?}");
    for w in k.windows(2) {
        assert!(w[1] > w[0], "K2 must rise with the loading: {k:?}");
    }
    assert!(fit_state(&set, &quick()).unwrap().k2_bins.len() == 4);
    let none = FitOptions {
        k2_bins: 0,
        ..quick()
    };
    assert!(fit_state(&set, &none).unwrap().k2_bins.is_empty());
}

#[test]
fn unconverged_and_null_probes_are_left_out() {
    let mut set = probes(0.0, 0).generate("s", &rule()).unwrap();
    set.samples[3].converged = false;
    set.samples[3].deps = Sym2::new(f64::NAN, 0.0, 0.0);
    set.samples[8].converged = false;
    set.samples.push(calib::ProbeSample::new(
        Sym2::ZERO,
        Sym2::new(1e-9, 0.0, 0.0),
        Sym2::ZERO,
        true,
    ));
    let fit = fit_state(&set, &quick()).unwrap();
    assert_eq!(
        (fit.n_probes, fit.n_converged, fit.used.len()),
        (152, 150, 149)
    );
    assert!(!fit.used.contains(&3) && !fit.used.contains(&8) && !fit.used.contains(&151));
    assert!(worst_error(&fit, &rule()) < 1e-8);
    let all = FitOptions {
        use_unconverged: true,
        ..quick()
    };
    assert_eq!(
        fit_state(&set, &all).unwrap_err(),
        calib::FitError::NonFinite {
            index: 3,
            field: "deps"
        }
    );
}

/// The in-plane ring alone gives the in-plane part of `K1·M̂1` and the pole
/// its out-of-plane part: on noise-free probes of a known rule, the
/// generating `K1·M̂1`; without the pole, `M̂1_q = 0`; with a flag list of
/// the wrong length or a ring of two probes, an error.
#[test]
fn the_in_plane_ring_and_the_pole_give_k1_m1() {
    let g = probes(0.0, 0);
    let set = g.generate("s", &rule()).unwrap();
    let basis = StressBasis::of(&sigma()).unwrap();
    let q: Vec<f64> = set
        .samples
        .iter()
        .map(|s| basis.components(&s.dsigma).q / g.radius)
        .collect();
    let in_ring: Vec<bool> = q.iter().map(|q| q.abs() < 1e-12).collect();
    let pole = q.iter().position(|q| (q - 1.0).abs() < 1e-12);
    assert_eq!(in_ring.iter().filter(|&&r| r).count(), 25);
    assert!(pole.is_some());
    let truth = rule().m1() * rule().k1();
    let got = calib::fit_in_plane_ring(&set, &in_ring, pole, false).unwrap();
    assert!(
        (got - truth).norm() < 1e-8 * truth.norm(),
        "{got:?} against {truth:?}"
    );
    let flat = calib::fit_in_plane_ring(&set, &in_ring, None, false).unwrap();
    assert_eq!(flat.q, 0.0);
    assert!((flat.d - truth.d).abs() < 1e-8 * truth.norm());
    assert!(calib::fit_in_plane_ring(&set, &in_ring[1..], pole, false).is_err());
    let mut two = vec![false; in_ring.len()];
    two[0] = true;
    two[1] = true;
    assert!(calib::fit_in_plane_ring(&set, &two, pole, false).is_err());
}
