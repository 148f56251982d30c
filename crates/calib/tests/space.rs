//! The 3D calibration recovers the rule that made its probes: one coaxial
//! mechanism with shear parts in its loading direction and in its flow, and
//! a full non-coaxial modulus, from the directions of the default 3D design; two
//! mechanisms where two made them; and it refuses what it cannot fit.

use calib::FitError;
use calib::space::{
    NonCoaxialForm, SpaceForm, SpaceSample, bootstrap_space, fit_space_rule, parameter_names,
    parameters,
};
use plasticity::{SpaceDesign, SpaceMechanism, SpaceRule, space_directions};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn unit<const N: usize>(a: [f64; N]) -> [f64; N] {
    let n = a.iter().map(|v| v * v).sum::<f64>().sqrt();
    a.map(|v| v / n)
}

fn rule() -> SpaceRule {
    SpaceRule {
        mechanisms: vec![SpaceMechanism {
            k: 3.0,
            n: unit([0.3, 0.9, 0.15]),
            m: unit([0.2, 0.9, 0.25, 0.15, 0.1, 0.05]),
            t: [0.04, -0.03, 0.02],
        }],
        kq: [[1.2, 0.05, 0.0], [0.0, 0.8, -0.04], [0.03, 0.0, 0.5]],
    }
}

/// The probes of the default design made by `rule`, each strain component
/// perturbed by a Gaussian of standard deviation `noise` times the probe
/// size (ChaCha8, seeded).
fn probes(rule: &SpaceRule, noise: f64) -> Vec<SpaceSample> {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let mut gauss = move || {
        let (u, v): (f64, f64) = (rng.random_range(1e-12..1.0), rng.random_range(0.0..1.0));
        (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
    };
    let set = space_directions(&SpaceDesign {
        coaxial_spacing_deg: 30.0,
        shear_spacing_deg: 45.0,
    });
    set.iter()
        .map(|d| {
            let u = d.unit;
            let ds = [u.d, u.s, u.w, u.q[0], u.q[1], u.q[2]].map(|v| 0.01 * v);
            let mut e = rule.on_frame(&ds);
            for v in e.iter_mut() {
                *v += noise * 0.01 * gauss();
            }
            SpaceSample {
                dsigma: ds,
                deps_p: e,
            }
        })
        .collect()
}

fn distance<const N: usize>(a: &[f64; N], b: &[f64; N]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y) * (x - y))
        .sum::<f64>()
        .sqrt()
}

#[test]
fn the_rule_is_recovered_exactly_from_its_own_probes() {
    let truth = rule();
    let f = fit_space_rule(&probes(&truth, 0.0), SpaceForm::RULE, 100, None).unwrap();
    let (m, t) = (&f.rule.mechanisms[0], &truth.mechanisms[0]);
    assert!((m.k / t.k - 1.0).abs() < 1e-9, "{m:?}");
    assert!(
        distance(&m.n, &t.n) < 1e-9 && distance(&m.m, &t.m) < 1e-9,
        "{m:?}"
    );
    assert!(distance(&m.t, &t.t) < 1e-9, "{m:?}");
    for j in 0..3 {
        for k in 0..3 {
            assert!(
                (f.rule.kq[j][k] - truth.kq[j][k]).abs() < 1e-9,
                "{:?}",
                f.rule.kq
            );
        }
    }
    assert_eq!(f.n, 73);
}

#[test]
fn with_noise_the_intervals_hold_the_truth_and_the_constrained_forms_differ() {
    let truth = rule();
    let samples = probes(&truth, 0.02);
    let f = fit_space_rule(&samples, SpaceForm::RULE, 100, None).unwrap();
    let b = bootstrap_space(&samples, &f, 100, 7, 0.95, 100);
    assert!(b.fitted >= 95, "{b:?}");
    let names = parameter_names(1);
    assert_eq!(names.len(), parameters(&truth).len());
    // A 95 % interval misses about one parameter in twenty: allow two
    // misses of the twenty-two.
    let mut missed = Vec::new();
    for ((name, v), iv) in names.iter().zip(parameters(&truth)).zip(&b.intervals) {
        let [lo, hi] = iv.unwrap();
        assert!(hi - lo < 0.2, "{name}: [{lo}, {hi}] says nothing");
        if !(lo <= v && v <= hi) {
            missed.push(format!("{name}: {v} not in [{lo}, {hi}]"));
        }
    }
    assert!(missed.len() <= 2, "{missed:?}");
    // A coaxial loading direction: the shear parts are gone; a coaxial
    // rule has no non-coaxial moduli; Hashiguchi's has one for all planes.
    let c = fit_space_rule(&samples, SpaceForm::COAXIAL, 100, None).unwrap();
    assert_eq!(&c.rule.mechanisms[0].m[3..], &[0.0; 3]);
    assert_eq!(c.rule.kq, [[0.0; 3]; 3]);
    let h = fit_space_rule(&samples, SpaceForm::HASHIGUCHI, 100, None).unwrap();
    let k = h.rule.kq[0][0];
    assert!(k > 0.5 && k < 1.2, "{k}");
    assert_eq!(
        (h.rule.kq[1][1], h.rule.kq[2][2], h.rule.kq[0][1]),
        (k, k, 0.0)
    );
}

#[test]
fn two_mechanisms_are_recovered_where_two_made_the_probes() {
    let mut truth = rule();
    truth.mechanisms.push(SpaceMechanism {
        k: 1.5,
        n: unit([0.1, -0.2, 0.95]),
        m: unit([0.1, 0.2, 0.9, 0.0, 0.1, 0.2]),
        t: [0.0, 0.05, 0.0],
    });
    let samples = probes(&truth, 0.0);
    let one = fit_space_rule(&samples, SpaceForm::RULE, 100, None).unwrap();
    let two = fit_space_rule(&samples, SpaceForm::TWO_MECHANISMS, 100, None).unwrap();
    let misfit = |r: &SpaceRule| -> f64 {
        samples
            .iter()
            .map(|s| distance(&r.on_frame(&s.dsigma), &s.deps_p).powi(2))
            .sum::<f64>()
    };
    let scale: f64 = samples
        .iter()
        .map(|s| distance(&s.deps_p, &[0.0; 6]).powi(2))
        .sum();
    assert!(misfit(&one.rule) > 1e-3 * scale, "one mechanism fits two");
    assert!(misfit(&two.rule) < 1e-6 * scale, "{:?}", two.rule);
}

#[test]
fn what_cannot_be_fitted_is_refused_by_name() {
    let truth = rule();
    let samples = probes(&truth, 0.0);
    assert!(matches!(
        fit_space_rule(&samples[..5], SpaceForm::RULE, 100, None),
        Err(FitError::TooFewProbes { got: 5, .. })
    ));
    let mut bad = samples.clone();
    bad[3].deps_p[2] = f64::NAN;
    assert!(matches!(
        fit_space_rule(&bad, SpaceForm::RULE, 100, None),
        Err(FitError::NonFinite { index: 3, .. })
    ));
    // The coaxial directions alone have no shear increments for K_q.
    let coaxial: Vec<SpaceSample> = samples
        .iter()
        .filter(|s| s.dsigma[3..].iter().all(|&v| v == 0.0))
        .copied()
        .collect();
    assert!(matches!(
        fit_space_rule(&coaxial, SpaceForm::RULE, 100, None),
        Err(FitError::RankDeficient { .. })
    ));
    let form = SpaceForm {
        mechanisms: 3,
        shear_loading: true,
        noncoaxial: NonCoaxialForm::Full,
    };
    assert!(matches!(
        fit_space_rule(&samples, form, 100, None),
        Err(FitError::InvalidOption { .. })
    ));
}
