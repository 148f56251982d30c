//! Seed ensembles: one scene studied on several packings (seeds), and the
//! packing-to-packing scatter of every fitted parameter and state measure.
//!
//! ```text
//! RUN/ensemble.toml        the scene as run, its `seeds` the ensemble's
//! RUN/seeds/<seed>/        one ordinary run folder per seed (the scene with
//!                          `seed` replaced), resumable on its own
//! RUN/ensemble.json        per state: mean, standard deviation and standard
//!                          error over seeds of every parameter and measure,
//!                          beside each seed's value; the fits that failed
//! RUN/report.md            the ensemble's report (RUN/tables/, RUN/figures/)
//! RUN/timings.json         wall time of the ensemble's stages
//! RUN/slurm/               the job array over every seed's probes
//! ```
//!
//! This module combines the seeds' run folders ([`aggregate`]); the
//! study runs the stages over them as over the members of any run set
//! (`study::set`). Each member is the run folder a study of that seed
//! alone would make, with the same bytes, so an ensemble resumes (and grows
//! by seeds) like a study.

use crate::stats::{self, DirectionStat, SeedValue, SeedVector, Stat};
use anyhow::{Context, Result};
use calib::{FitFailure, FitRow, Parameter};
use loading::StateRecord;
use run_folder::RunDir;
use run_folder::read_json;
use serde::{Deserialize, Serialize};
use std::path::PathBuf;

/// What the ensemble reads of one seed's run folder.
#[derive(Debug, Clone, PartialEq)]
pub struct SeedData {
    /// The seed.
    pub seed: u64,
    /// Its stored states (`states.json`).
    pub states: Vec<StateRecord>,
    /// Its fits (`fits.json`; none where the run was not fitted).
    pub fits: Vec<FitRow>,
    /// The states its fit could not fit (`fit-errors.json`).
    pub failures: Vec<FitFailure>,
}
impl SeedData {
    /// Read a member's run folder.
    pub fn load(seed: u64, run: &RunDir) -> Result<SeedData> {
        let opt = |file: &str| -> Result<Option<PathBuf>> {
            let p = run.root().join(file);
            Ok(p.exists().then_some(p))
        };
        Ok(SeedData {
            seed,
            states: loading::stored_states(run).with_context(|| format!("seed {seed}"))?,
            fits: match opt("fits.json")? {
                Some(p) => read_json(&p)?,
                None => Vec::new(),
            },
            failures: match opt("fit-errors.json")? {
                Some(p) => read_json(&p)?,
                None => Vec::new(),
            },
        })
    }
}
/// One stored state over the seeds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EnsembleState {
    /// The state (`eta030`, …).
    pub state: String,
    /// Seeds that stored it.
    pub seeds: Vec<u64>,
    /// Seeds with a fit of it.
    pub fitted: Vec<u64>,
    /// Seeds whose fit of it failed (left out of the fitted statistics).
    pub failed: Vec<u64>,
    /// State measures from `states.json`: `eta`, `p`, `q`, `porosity`,
    /// `coordination`, `coordination_no_rattlers`, `anisotropy`,
    /// `axial_strain`, and the contacts' `sliding_fraction`,
    /// `near_limit_fraction`, `mobilisation`.
    pub measures: Vec<Stat>,
    /// Fitted parameters from `fits.json`: `k1_kbar`, `k2_kbar`,
    /// `k2_over_k1`, the components `m1_d`, `m1_s`, `m1_q`, `n1_d`, `n1_s`,
    /// the angles `m1_angle_deg` (in-plane, from d̂ towards ŝ, circular),
    /// `m1_elevation_deg` (towards q̂), `n1_angle_deg` (circular), the
    /// bootstrap's relative half-width of K1 `k1_ci_half_width`, and the
    /// fits' `r2_in_plane`, `r2_out_of_plane`.
    pub fit: Vec<Stat>,
    /// `M̂1` and `N̂1` as mean directions.
    pub directions: Vec<DirectionStat>,
}
impl EnsembleState {
    /// The fitted or measured quantity `name`.
    pub fn get(&self, name: &str) -> Option<&Stat> {
        self.fit
            .iter()
            .chain(&self.measures)
            .find(|s| s.name == name)
    }
}
/// A state of one seed that could not be fitted.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SeedFailure {
    /// The seed.
    pub seed: u64,
    /// The state.
    pub state: String,
    /// Its stress ratio.
    pub eta: f64,
    /// Why (from the seed's `fit-errors.json`).
    pub error: String,
}
/// A parameter's relative scatter between packings, mean over the fitted
/// states (the "scatter" of `noncoax tradeoff`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Scatter {
    /// The parameter.
    pub name: String,
    /// Mean over the states of `std/|mean|` (for the directions: of the
    /// spread in degrees).
    pub mean_over_states: Option<f64>,
    /// States it is the mean of.
    pub states: usize,
}
/// `RUN/ensemble.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EnsembleResult {
    /// The scene's name.
    pub scene: String,
    /// Discs per packing.
    pub discs: usize,
    /// The seeds.
    pub seeds: Vec<u64>,
    /// Per stored state.
    pub states: Vec<EnsembleState>,
    /// Every state of a seed whose fit failed.
    pub failures: Vec<SeedFailure>,
    /// The scatter between packings of the main parameters.
    pub scatter: Vec<Scatter>,
}
/// The names of the scatter summary: relative for the moduli, degrees for
/// the directions.
pub const SCATTER: [&str; 5] = [
    Parameter::K1.key(),
    Parameter::K2.key(),
    Parameter::K2OverK1.key(),
    "m1",
    "n1",
];
/// Combine the seeds: per state (in the order the seeds stored them), the
/// statistics of every measure over the seeds that stored it and of every
/// fitted parameter over the seeds that fitted it. A fit that failed for a
/// seed is listed in `failures` and left out of the statistics.
pub fn aggregate(scene: &str, discs: usize, seeds: &[SeedData]) -> EnsembleResult {
    let mut names: Vec<String> = Vec::new();
    for s in seeds {
        for r in &s.states {
            if !names.contains(&r.name) {
                names.push(r.name.clone());
            }
        }
    }
    let mut failures = Vec::new();
    for s in seeds {
        for f in &s.failures {
            failures.push(SeedFailure {
                seed: s.seed,
                state: f.state.clone(),
                eta: f.eta,
                error: f.error.clone(),
            });
        }
    }
    let states: Vec<EnsembleState> = names.iter().map(|name| state_stats(name, seeds)).collect();
    let scatter = SCATTER
        .iter()
        .map(|q| {
            let per_state: Vec<f64> = states
                .iter()
                .filter_map(|s| match *q {
                    "m1" | "n1" => s
                        .directions
                        .iter()
                        .find(|d| d.name == *q)
                        .and_then(|d| d.mean?.spread_deg),
                    _ => s.get(q)?.relative_std,
                })
                .collect();
            Scatter {
                name: (*q).to_owned(),
                mean_over_states: stats::mean(&per_state),
                states: per_state.len(),
            }
        })
        .collect();
    EnsembleResult {
        scene: scene.to_owned(),
        discs,
        seeds: seeds.iter().map(|s| s.seed).collect(),
        states,
        failures,
        scatter,
    }
}
fn state_stats(name: &str, seeds: &[SeedData]) -> EnsembleState {
    let records: Vec<(u64, &StateRecord)> = seeds
        .iter()
        .filter_map(|s| Some((s.seed, s.states.iter().find(|r| r.name == name)?)))
        .collect();
    let fits: Vec<(u64, &FitRow)> = seeds
        .iter()
        .filter_map(|s| Some((s.seed, s.fits.iter().find(|f| f.state == name)?)))
        .collect();
    let failed: Vec<u64> = seeds
        .iter()
        .filter(|s| s.failures.iter().any(|f| f.state == name))
        .filter(|s| !fits.iter().any(|(seed, _)| *seed == s.seed))
        .map(|s| s.seed)
        .collect();
    let measure = |q: &str, f: &dyn Fn(&StateRecord) -> Option<f64>| {
        let v = records
            .iter()
            .filter_map(|(seed, r)| {
                Some(SeedValue {
                    seed: *seed,
                    value: f(r)?,
                })
            })
            .collect();
        Stat::of(q, v, false)
    };
    let mob = |r: &StateRecord| r.mobilisation.as_ref().cloned();
    let measures = vec![
        measure("eta", &|r| Some(r.eta)),
        measure("p", &|r| Some(r.p)),
        measure("q", &|r| Some(r.q)),
        measure("porosity", &|r| Some(r.porosity)),
        measure("coordination", &|r| Some(r.coordination)),
        measure("coordination_no_rattlers", &|r| {
            Some(r.coordination_no_rattlers)
        }),
        measure("anisotropy", &|r| Some(r.anisotropy)),
        measure("axial_strain", &|r| Some(r.axial_strain)),
        measure("sliding_fraction", &|r| mob(r).map(|m| m.sliding_fraction)),
        measure("near_limit_fraction", &|r| {
            mob(r).map(|m| m.near_limit_fraction)
        }),
        measure("mobilisation", &|r| mob(r).map(|m| m.mean)),
    ];
    let param = |q: &str, circular: bool, f: &dyn Fn(&FitRow) -> Option<f64>| {
        let v = fits
            .iter()
            .filter_map(|(seed, r)| {
                Some(SeedValue {
                    seed: *seed,
                    value: f(r)?,
                })
            })
            .collect();
        Stat::of(q, v, circular)
    };
    let fit = if fits.is_empty() {
        Vec::new()
    } else {
        let mut stats: Vec<Stat> = Parameter::ALL
            .into_iter()
            .map(|p| param(p.key(), false, &|f| Some(p.value(f))))
            .collect();
        stats.extend([
            param("m1_angle_deg", true, &|f| {
                Some(f.m1[1].atan2(f.m1[0]).to_degrees())
            }),
            param("m1_elevation_deg", false, &|f| {
                Some(f.m1[2].clamp(-1.0, 1.0).asin().to_degrees())
            }),
            param("n1_angle_deg", true, &|f| {
                Some(f.n1[1].atan2(f.n1[0]).to_degrees())
            }),
            param("k1_ci_half_width", false, &|f| {
                let [lo, hi] = f.k1_kbar_ci?;
                (f.k1_kbar != 0.0).then(|| (hi - lo) / (2.0 * f.k1_kbar.abs()))
            }),
            param("r2_in_plane", false, &|f| f.r2_in_plane),
            param("r2_out_of_plane", false, &|f| f.r2_out_of_plane),
        ]);
        stats
    };
    let direction = |q: &str, f: &dyn Fn(&FitRow) -> [f64; 3]| {
        let values: Vec<SeedVector> = fits
            .iter()
            .map(|(seed, r)| SeedVector {
                seed: *seed,
                value: f(r),
            })
            .collect();
        let v: Vec<[f64; 3]> = values.iter().map(|s| s.value).collect();
        DirectionStat {
            name: q.to_owned(),
            n: v.len(),
            mean: stats::mean_direction(&v),
            values,
        }
    };
    let directions = if fits.is_empty() {
        Vec::new()
    } else {
        vec![direction("m1", &|f| f.m1), direction("n1", &|f| f.n1)]
    };
    EnsembleState {
        state: name.to_owned(),
        seeds: records.iter().map(|(s, _)| *s).collect(),
        fitted: fits.iter().map(|(s, _)| *s).collect(),
        failed,
        measures,
        fit,
        directions,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn record(name: &str, eta: f64, porosity: f64) -> StateRecord {
        StateRecord {
            name: name.into(),
            eta,
            p: 1.0,
            q: eta,
            sigma: [-1.0 - eta, -1.0 + eta, 0.0],
            porosity,
            coordination: 4.0,
            coordination_no_rattlers: 4.2,
            anisotropy: 0.1,
            unbalanced: 1e-5,
            steps: 100,
            converged: true,
            step: 1000,
            axial_strain: 0.01,
            kbar: 1.0,
            mobilisation: None,
        }
    }

    fn fit(state: &str, k1: f64, m1_angle_deg: f64) -> FitRow {
        let a = m1_angle_deg.to_radians();
        FitRow {
            state: state.into(),
            eta: Some(0.3),
            k1_kbar: k1,
            k1_kbar_ci: Some([0.9 * k1, 1.1 * k1]),
            k2_kbar: 0.1 * k1,
            k2_kbar_ci: None,
            k2_over_k1: 0.1,
            k2_over_k1_ci: None,
            m1: [a.cos(), a.sin(), 0.0],
            m1_ci: None,
            n1: [0.0, 1.0, 0.0],
            n1_ci: None,
            r2_in_plane: Some(0.9),
            r2_out_of_plane: None,
            n_probes: 9,
            n_converged: 9,
            elastic_r2: None,
            elastic_asymmetry: None,
            n_used: 9,
            n_loading: 5,
            hinge_status: calib::HingeStatus::Converged,
            hinge_iterations: 1,
            n1_line_fraction: 1.0,
            linear_r2: None,
            linear_relative_rms: None,
            bootstrap_resamples: 0,
            bootstrap_failed: 0,
            k2_bins: Vec::new(),
        }
    }

    fn seed(seed: u64, k1: Option<f64>, porosity: f64) -> SeedData {
        let failures = if k1.is_none() {
            vec![FitFailure {
                state: "eta030".into(),
                eta: 0.3,
                error: "degenerate probe set".into(),
            }]
        } else {
            Vec::new()
        };
        SeedData {
            seed,
            states: vec![
                record("iso", 0.0, porosity),
                record("eta030", 0.3, porosity),
            ],
            fits: k1.map(|k| fit("eta030", k, 60.0)).into_iter().collect(),
            failures,
        }
    }

    #[test]
    fn a_failed_fit_is_reported_and_left_out_of_the_mean() {
        let seeds = [
            seed(1, Some(1.0), 0.15),
            seed(2, None, 0.16),
            seed(3, Some(3.0), 0.17),
        ];
        let r = aggregate("quick", 400, &seeds);
        assert_eq!(r.seeds, [1, 2, 3]);
        assert_eq!(
            r.failures,
            [SeedFailure {
                seed: 2,
                state: "eta030".into(),
                eta: 0.3,
                error: "degenerate probe set".into()
            }]
        );
        let st = r.states.iter().find(|s| s.state == "eta030").unwrap();
        assert_eq!(
            (st.fitted.as_slice(), st.failed.as_slice()),
            (&[1, 3][..], &[2][..])
        );
        let k1 = st.get("k1_kbar").unwrap();
        assert_eq!(k1.n, 2);
        assert_eq!(k1.mean, Some(2.0));
        assert_eq!(k1.values.iter().map(|v| v.seed).collect::<Vec<_>>(), [1, 3]);
        assert!((k1.std.unwrap() - 2f64.sqrt()).abs() < 1e-12);
        assert!((k1.stderr.unwrap() - 1.0).abs() < 1e-12);
        assert!((k1.relative_std.unwrap() - 2f64.sqrt() / 2.0).abs() < 1e-12);
        // The failed seed's state measures still count: its state exists.
        let por = st.get("porosity").unwrap();
        assert_eq!(por.n, 3);
        assert!((por.mean.unwrap() - 0.16).abs() < 1e-12);
        // The unprobed state has measures but no fits, and is no failure.
        let iso = r.states.iter().find(|s| s.state == "iso").unwrap();
        assert!(iso.fit.is_empty() && iso.failed.is_empty() && iso.directions.is_empty());
        // The scatter summary is over the one fitted state.
        let sc = r.scatter.iter().find(|s| s.name == "k1_kbar").unwrap();
        assert_eq!(sc.states, 1);
        assert_eq!(sc.mean_over_states, k1.relative_std);
    }

    #[test]
    fn one_seed_has_means_and_no_spread() {
        let r = aggregate("quick", 400, &[seed(5, Some(2.5), 0.15)]);
        let st = r.states.iter().find(|s| s.state == "eta030").unwrap();
        let k1 = st.get("k1_kbar").unwrap();
        assert_eq!((k1.n, k1.mean), (1, Some(2.5)));
        assert_eq!((k1.std, k1.stderr, k1.relative_std), (None, None, None));
        let m1 = &st.directions[0];
        assert_eq!(m1.mean.unwrap().spread_deg, None);
        let sc = r.scatter.iter().find(|s| s.name == "k1_kbar").unwrap();
        assert_eq!((sc.mean_over_states, sc.states), (None, 0));
        // Undefined values are null in the JSON and read back as none.
        let text = serde_json::to_string(&r).unwrap();
        assert!(text.contains("\"std\":null"), "{text}");
        let back: EnsembleResult = serde_json::from_str(&text).unwrap();
        assert_eq!(back, r);
    }

    #[test]
    fn directions_and_angles_average_as_directions() {
        let mut a = seed(1, Some(1.0), 0.15);
        let mut b = seed(2, Some(1.0), 0.15);
        a.fits = vec![fit("eta030", 1.0, 170.0)];
        b.fits = vec![fit("eta030", 1.0, -170.0)];
        let r = aggregate("quick", 400, &[a, b]);
        let st = r.states.iter().find(|s| s.state == "eta030").unwrap();
        let angle = st.get("m1_angle_deg").unwrap();
        assert!(angle.circular);
        assert!(stats::wrap_deg(angle.mean.unwrap() - 180.0).abs() < 1e-9);
        assert!((angle.std.unwrap() - 200f64.sqrt()).abs() < 1e-9);
        let m1 = st.directions.iter().find(|d| d.name == "m1").unwrap();
        let mean = m1.mean.unwrap();
        assert!((mean.direction[0] + 1.0).abs() < 1e-12);
        assert!((mean.spread_deg.unwrap() - 10.0).abs() < 1e-9);
        assert_eq!(angle.relative_std, None);
    }
}
