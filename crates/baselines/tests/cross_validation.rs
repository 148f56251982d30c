//! The out-of-sample score: every used probe is predicted once, by a model
//! calibrated without it, and the in-sample and out-of-sample scores of
//! `baselines.json` are told apart.

use baselines::{
    BaselineError, CoaxialRule, HashiguchiRule, Model, Predictor, compare, cross_validate, score,
};
use calib::synthetic::{SyntheticProbes, isotropic_compliance};
use calib::{FitError, FitOptions, ProbeSample, ProbeSet};
use plasticity::{Components, FlowRule, NonCoaxialRule, StressBasis, Sym2};

fn sigma() -> Sym2 {
    Sym2::new(-0.75, -1.25, 0.0).rotated(-0.3)
}

fn rule() -> NonCoaxialRule {
    NonCoaxialRule::new(
        2.5,
        0.7,
        Components::new(0.35, 1.0, 0.0),
        Components::new(-0.1, 0.9, 0.4),
    )
    .unwrap()
}

fn set_of<R: FlowRule>(rule: &R, noise: f64) -> ProbeSet {
    let mut g = SyntheticProbes::new(sigma(), isotropic_compliance(0.4, 1.1));
    g.noise = noise;
    g.seed = 3;
    g.generate("s", rule).unwrap()
}

fn quick() -> FitOptions {
    FitOptions {
        bootstrap: 0,
        ..FitOptions::default()
    }
}

/// A "model" that remembers the plastic strain of every probe it was
/// calibrated on and predicts nothing for any other: perfect in sample,
/// and an error of exactly 1 (all of the strain) out of sample unless a
/// held-out probe leaks into its calibration.
struct Memory(Vec<ProbeSample>);

impl Predictor for Memory {
    fn predict(
        &self,
        _sigma: &Sym2,
        _basis: &StressBasis,
        sample: &ProbeSample,
    ) -> Result<Sym2, BaselineError> {
        Ok(self
            .0
            .iter()
            .find(|s| s.dsigma == sample.dsigma)
            .map_or(Sym2::ZERO, ProbeSample::deps_p))
    }
}

#[test]
fn no_probe_is_predicted_by_a_model_that_saw_it() {
    let set = set_of(&rule(), 0.1);
    let memory = Memory(set.samples.clone());
    let inside = score(&memory, &set).unwrap();
    assert_eq!(inside.rms_all, Some(0.0));
    let cv = cross_validate(&set, 5, false, |s| Ok(Memory(s.samples.clone()))).unwrap();
    assert_eq!(cv.folds, 5);
    assert_eq!(cv.failed_folds, 0);
    // Every used probe once (151 directions, no null probe here).
    assert_eq!(cv.score.n_all, 151);
    assert_eq!((cv.score.n_in, cv.score.n_out), (inside.n_in, inside.n_out));
    assert!((cv.score.rms_all.unwrap() - 1.0).abs() < 1e-15);
}

#[test]
fn folds_spread_over_the_directions_and_unconverged_probes_stay_out() {
    let mut set = set_of(&rule(), 0.0);
    for k in [4, 40, 90] {
        set.samples[k].converged = false;
    }
    // Each fold's calibration sees exactly the used probes of the other
    // folds: 148 used probes in 4 folds of 37.
    let cv = cross_validate(&set, 4, false, |s| {
        let used = s.selection(false)?.len();
        assert_eq!(used, 148 - 37);
        Ok(Memory(s.samples.clone()))
    })
    .unwrap();
    assert_eq!(cv.score.n_all, 148);
    // A fold whose calibration fails is counted and its probes left out.
    let first = set.samples[0].dsigma;
    let cv = cross_validate(&set, 4, false, |s| {
        if s.samples.iter().any(|p| p.dsigma == first) {
            Ok(Memory(s.samples.clone()))
        } else {
            Err(FitError::NoLoadingProbes {
                loading: 0,
                needed: 3,
            }
            .into())
        }
    })
    .unwrap();
    assert_eq!((cv.failed_folds, cv.score.n_all), (1, 148 - 37));
    assert!(matches!(
        cross_validate(&set, 1, false, |s| Ok(Memory(s.samples.clone()))),
        Err(BaselineError::Fit(FitError::InvalidOption {
            name: "cv_folds",
            ..
        }))
    ));
}

#[test]
fn the_rules_predict_unseen_probes_of_their_own_model() {
    // Noise-free probes: a rule calibrated on four fifths of its own probes
    // predicts the rest exactly.
    let set = set_of(&rule(), 0.0);
    let cv = cross_validate(&set, 5, false, |s| {
        Ok(calib::fit_rule(s, calib::RuleForm::NON_COAXIAL, &quick())?.rule)
    })
    .unwrap();
    assert!(cv.score.rms_all.unwrap() < 1e-8, "{:?}", cv.score);
    let h = HashiguchiRule::new(
        2.5,
        0.7,
        Components::new(0.35, 1.0, 0.0),
        Components::new(-0.1, 0.9, 0.0),
    )
    .unwrap();
    let set = set_of(&h, 0.0);
    let cv = cross_validate(&set, 5, false, |s| {
        Ok(HashiguchiRule::calibrate_with(s, &quick())?.model)
    })
    .unwrap();
    assert!(cv.score.rms_all.unwrap() < 1e-8);
    // The coaxial rule cannot predict the out-of-plane strain it never
    // fits, in sample or out.
    let cv = cross_validate(&set, 5, false, |s| {
        Ok(CoaxialRule::calibrate_with(s, &quick())?.model)
    })
    .unwrap();
    assert!(cv.score.rms_out_of_plane.unwrap() > 0.1);
}

#[test]
fn baselines_json_holds_both_scores() {
    let set = set_of(&rule(), 0.2);
    let rows = compare(&set, 1.0, &quick()).unwrap();
    assert_eq!(rows.len(), 4);
    for r in &rows {
        let cv = r.cross_validated.expect("cross-validated by default");
        assert_eq!(cv.folds, 5);
        assert_eq!(cv.score.n_all, r.score.n_all);
        // Out of sample, a fitted rule does worse than on its own probes.
        if r.model != Model::DoubleShearing {
            assert!(
                cv.score.rms_all.unwrap() > r.score.rms_all.unwrap(),
                "{:?}",
                r.model
            );
        }
    }
    let json = serde_json::to_value(&rows[0]).unwrap();
    assert!(json["rms_all"].is_number(), "in-sample score flattened");
    assert!(json["cross_validated"]["rms_all"].is_number());
    assert_eq!(json["cross_validated"]["folds"], 5);
    // Without folds, no out-of-sample score; older rows read without it.
    let none = FitOptions {
        cv_folds: 0,
        ..quick()
    };
    let rows = compare(&set, 1.0, &none).unwrap();
    assert!(rows.iter().all(|r| r.cross_validated.is_none()));
    let mut old = serde_json::to_value(&rows[1]).unwrap();
    old.as_object_mut().unwrap().remove("cross_validated");
    let back: baselines::BaselineRow = serde_json::from_value(old).unwrap();
    assert_eq!(back, rows[1]);
}
