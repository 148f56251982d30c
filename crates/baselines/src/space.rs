//! The models of a 3D state side by side, each calibrated on the same
//! probes and scored by the same error as in the plane: the relative RMS
//! error of the predicted plastic strains, `sqrt(Σ|dε_p,pred − dε_p,meas|² /
//! Σ|dε_p,meas|²)`, in sample and out of sample (a `k`-fold
//! cross-validation over the directions, probe `j` of the table in fold
//! `j mod k`).
//!
//! The four forms ([`SPACE_MODELS`]): the rule with one coaxial mechanism
//! and with two (which of them a state needs is the one of lower
//! out-of-sample error), classical coaxial plasticity and Tsutsumi &
//! Hashiguchi's form. Double shearing relates the principal plastic strains
//! of a plane to its principal stress axes: it is a plane theory, and
//! noncoax leaves it out in 3D rather than choose one of its 3D
//! generalisations for it.

use calib::FitError;
use calib::space::{SpaceForm, SpaceSample, cross_validate_with, fit_space_rule};
use plasticity::SpaceRule;
use serde::{Deserialize, Serialize};

/// The models compared at a 3D state, by name.
pub const SPACE_MODELS: [(&str, SpaceForm); 4] = [
    ("non_coaxial", SpaceForm::RULE),
    ("non_coaxial_two_mechanisms", SpaceForm::TWO_MECHANISMS),
    ("coaxial", SpaceForm::COAXIAL),
    ("hashiguchi", SpaceForm::HASHIGUCHI),
];

/// A probe counts as a shear probe where its shear increments exceed this
/// fraction of its size (the coaxial sphere has none).
pub const SHEAR_TOLERANCE: f64 = 0.05;

/// The error of a model on a group of probes, as [`crate::Score`] in the
/// plane: over all probes, the coaxial directions and the shear ones.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SpaceScore {
    /// Over all probes.
    pub rms_all: Option<f64>,
    /// Over the coaxial directions.
    pub rms_coaxial: Option<f64>,
    /// Over the directions with shear increments.
    pub rms_shear: Option<f64>,
    /// Probes scored.
    pub n_all: usize,
}

#[derive(Default)]
struct Sums([(f64, f64, usize); 2]);

impl Sums {
    fn add(&mut self, rule: &SpaceRule, s: &SpaceSample) {
        let pred = rule.on_frame(&s.dsigma);
        let size = s.dsigma.iter().map(|v| v * v).sum::<f64>().sqrt();
        let shear = s.dsigma[3..].iter().map(|v| v * v).sum::<f64>().sqrt();
        let g = &mut self.0[usize::from(shear > SHEAR_TOLERANCE * size)];
        g.0 += (0..6).map(|k| (pred[k] - s.deps_p[k]).powi(2)).sum::<f64>();
        g.1 += s.deps_p.iter().map(|v| v * v).sum::<f64>();
        g.2 += 1;
    }

    fn score(&self) -> SpaceScore {
        let rel = |e: f64, m: f64, n: usize| {
            let r = (e / m).sqrt();
            (n > 0 && m > 0.0 && r.is_finite()).then_some(r)
        };
        let [(ec, mc, nc), (es, ms, ns)] = self.0;
        SpaceScore {
            rms_all: rel(ec + es, mc + ms, nc + ns),
            rms_coaxial: rel(ec, mc, nc),
            rms_shear: rel(es, ms, ns),
            n_all: nc + ns,
        }
    }
}

/// The in-sample error of `rule` on `samples`.
pub fn score_space(rule: &SpaceRule, samples: &[SpaceSample]) -> SpaceScore {
    let mut sums = Sums::default();
    for s in samples {
        sums.add(rule, s);
    }
    sums.score()
}

/// The out-of-sample error of `form` on `samples` over `folds` folds (at
/// least 2), or the first fold's fit error.
pub fn cross_validate_space(
    samples: &[SpaceSample],
    form: SpaceForm,
    folds: usize,
    max_iterations: usize,
) -> Result<SpaceScore, FitError> {
    let mut sums = Sums::default();
    cross_validate_with(samples, form, folds, max_iterations, |rule, s| {
        sums.add(rule, s)
    })?;
    Ok(sums.score())
}

/// One model at one 3D state (a row of `RUN/baselines.json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SpaceBaselineRow {
    /// State.
    pub state: String,
    /// Its stress ratio.
    pub eta: f64,
    /// The model's name ([`SPACE_MODELS`]).
    pub model: String,
    /// Its form.
    pub form: SpaceForm,
    /// The rule fitted to every probe, with its parameters in the units of
    /// the probes.
    pub rule: Option<SpaceRule>,
    /// In-sample error.
    pub score: Option<SpaceScore>,
    /// Out-of-sample error.
    pub cross_validated: Option<SpaceScore>,
    /// Why the model could not be fitted or cross-validated.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub error: Option<String>,
}

/// Every model of [`SPACE_MODELS`] fitted to `samples` of state `state` and
/// scored, in sample and over `folds` folds (0: not cross-validated). A
/// model that cannot be fitted is a row with its error.
pub fn compare_space(
    state: &str,
    eta: f64,
    samples: &[SpaceSample],
    folds: usize,
    max_iterations: usize,
) -> Vec<SpaceBaselineRow> {
    SPACE_MODELS
        .iter()
        .map(|(name, form)| {
            let mut row = SpaceBaselineRow {
                state: state.to_owned(),
                eta,
                model: (*name).to_owned(),
                form: *form,
                rule: None,
                score: None,
                cross_validated: None,
                error: None,
            };
            match fit_space_rule(samples, *form, max_iterations, None) {
                Ok(f) => {
                    row.score = Some(score_space(&f.rule, samples));
                    row.rule = Some(f.rule);
                }
                Err(e) => row.error = Some(e.to_string()),
            }
            if folds > 0 && row.error.is_none() {
                match cross_validate_space(samples, *form, folds, max_iterations) {
                    Ok(s) => row.cross_validated = Some(s),
                    Err(e) => row.error = Some(format!("cross-validation: {e}")),
                }
            }
            row
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use plasticity::{SpaceDesign, SpaceMechanism, space_directions};

    fn unit<const N: usize>(a: [f64; N]) -> [f64; N] {
        let n = a.iter().map(|v| v * v).sum::<f64>().sqrt();
        a.map(|v| v / n)
    }

    fn samples(rule: &SpaceRule) -> Vec<SpaceSample> {
        space_directions(&SpaceDesign {
            coaxial_spacing_deg: 30.0,
            shear_spacing_deg: 45.0,
        })
        .iter()
        .map(|d| {
            let u = d.unit;
            let ds = [u.d, u.s, u.w, u.q[0], u.q[1], u.q[2]];
            SpaceSample {
                dsigma: ds,
                deps_p: rule.on_frame(&ds),
            }
        })
        .collect()
    }

    #[test]
    fn the_models_are_ranked_by_what_made_the_probes() {
        let rule = SpaceRule {
            mechanisms: vec![SpaceMechanism {
                k: 2.0,
                n: unit([0.2, 1.0, 0.1]),
                m: unit([0.3, 1.0, 0.2, 0.3, 0.3, 0.3]),
                t: [0.0; 3],
            }],
            kq: [[1.0, 0.0, 0.0], [0.0, 0.6, 0.0], [0.0, 0.0, 0.3]],
        };
        let rows = compare_space("s", 0.7, &samples(&rule), 5, 100);
        let cv = |m: &str| {
            rows.iter()
                .find(|r| r.model == m)
                .unwrap()
                .cross_validated
                .unwrap()
                .rms_all
                .unwrap()
        };
        assert!(cv("non_coaxial") < 1e-8, "{rows:?}");
        // Without shear parts in its loading direction, or with one modulus
        // for three different planes, a model misses; without any
        // non-coaxial modulus it misses most.
        assert!(
            cv("hashiguchi") > 0.05 && cv("coaxial") > cv("hashiguchi"),
            "{rows:?}"
        );
        let shear = |m: &str| {
            rows.iter()
                .find(|r| r.model == m)
                .unwrap()
                .score
                .unwrap()
                .rms_shear
                .unwrap()
        };
        assert!((shear("coaxial") - 1.0).abs() < 0.5);
    }
}
