//! Every degenerate input returns its documented error or status: never a
//! panic, never NaN.

use calib::synthetic::{SyntheticProbes, isotropic_compliance};
use calib::{
    FitError, FitOptions, FitRow, HingeStatus, ProbeSample, ProbeSet, fit_hinge, fit_linear,
    fit_slope, fit_state,
};
use plasticity::{BasisError, Components, NonCoaxialRule, StressBasis, Sym2};
use proptest::prelude::*;

fn sigma() -> Sym2 {
    Sym2::new(-0.8, -1.2, 0.1)
}

fn rule() -> NonCoaxialRule {
    NonCoaxialRule::new(
        2.0,
        0.6,
        Components::new(0.3, 1.0, 0.0),
        Components::new(0.1, 0.9, 0.4),
    )
    .unwrap()
}

fn generator() -> SyntheticProbes {
    SyntheticProbes::new(sigma(), isotropic_compliance(0.5, 1.2))
}

fn quick() -> FitOptions {
    FitOptions {
        bootstrap: 0,
        ..FitOptions::default()
    }
}

fn full_set() -> ProbeSet {
    generator().generate("s", &rule()).unwrap()
}

#[test]
fn too_few_probes() {
    let mut set = full_set();
    set.samples.truncate(2);
    assert_eq!(
        fit_state(&set, &quick()).unwrap_err(),
        FitError::TooFewProbes {
            fit: "state",
            needed: 3,
            got: 2
        }
    );
    set.samples.clear();
    assert_eq!(
        fit_state(&set, &quick()).unwrap_err(),
        FitError::TooFewProbes {
            fit: "state",
            needed: 3,
            got: 0
        }
    );
    // Unconverged probes do not count.
    let mut set = full_set();
    for s in &mut set.samples[1..] {
        s.converged = false;
    }
    assert!(matches!(
        fit_state(&set, &quick()),
        Err(FitError::TooFewProbes { got: 1, .. })
    ));
}

/// The probes of the study's set that unload mechanism 1.
fn unloading_set(noise: f64) -> ProbeSet {
    let r = rule();
    let basis = StressBasis::of(&sigma()).unwrap();
    let dirs: Vec<Sym2> = generator()
        .directions()
        .unwrap()
        .into_iter()
        .filter(|u| r.loading(&basis.components(u)) < -1e-3)
        .collect();
    assert!(dirs.len() > 40);
    let mut g = generator();
    g.noise = noise;
    // Noise relative to the (zero) in-plane plastic strain would vanish;
    // scale it on the out-of-plane strain the set does have.
    g.generate_along("s", &r, &dirs).unwrap()
}

#[test]
fn all_unloading_probes() {
    assert_eq!(
        fit_state(&unloading_set(0.0), &quick()).unwrap_err(),
        FitError::NoLoadingProbes {
            loading: 0,
            needed: 1
        }
    );
    // With noise, a "mechanism" can be fitted to the noise: the fit reports
    // it with an R² near zero rather than failing.
    match fit_state(&unloading_set(0.05), &quick()) {
        Ok(fit) => {
            let r2 = fit.rule_fit.hinge.r2.unwrap();
            assert!(r2 < 0.3, "R² of a fit to noise: {r2}");
        }
        Err(e) => assert!(matches!(e, FitError::NoLoadingProbes { .. }), "{e}"),
    }
}

#[test]
fn collinear_and_coplanar_directions() {
    let basis = StressBasis::of(&sigma()).unwrap();
    let u = basis.tensor(&Components::new(0.2, 0.9, 0.3));
    // All along one direction, with varying magnitude and sense.
    let dirs: Vec<Sym2> = (0..30).map(|i| u * (f64::from(i % 7) + 0.5)).collect();
    let set = generator().generate_along("s", &rule(), &dirs).unwrap();
    assert_eq!(
        fit_state(&set, &quick()).unwrap_err(),
        FitError::RankDeficient {
            fit: "hinge",
            rank: 1,
            needed: 3
        }
    );
    // Both senses of an in-plane direction: still one line.
    let v = basis.tensor(&Components::new(0.2, 0.9, 0.0));
    let dirs: Vec<Sym2> = (0..30).map(|i| v * (f64::from(i % 7) - 2.5)).collect();
    let set = generator().generate_along("s", &rule(), &dirs).unwrap();
    assert_eq!(
        fit_state(&set, &quick()).unwrap_err(),
        FitError::RankDeficient {
            fit: "hinge",
            rank: 1,
            needed: 3
        }
    );
    // In-plane probes only (the ring φ = 0): M̂1's q̂ component is not
    // determined.
    let mut g = generator();
    g.rings = 1;
    let dirs: Vec<Sym2> = g.directions().unwrap()[..25].to_vec();
    let set = g.generate_along("s", &rule(), &dirs).unwrap();
    assert_eq!(
        fit_state(&set, &quick()).unwrap_err(),
        FitError::RankDeficient {
            fit: "hinge",
            rank: 2,
            needed: 3
        }
    );
    // The constant compliance refuses the same directions.
    let ds: Vec<Sym2> = set.samples.iter().map(|s| s.dsigma).collect();
    let de: Vec<Sym2> = set.samples.iter().map(|s| s.deps).collect();
    assert!(matches!(
        fit_linear(&ds, &de),
        Err(FitError::RankDeficient {
            fit: "linear",
            rank: 2,
            needed: 3
        })
    ));
}

#[test]
fn non_finite_values_are_named() {
    for (field, index) in [("dsigma", 5), ("deps", 17), ("deps_e", 150)] {
        let mut set = full_set();
        let s = &mut set.samples[index];
        match field {
            "dsigma" => s.dsigma.xy = f64::NAN,
            "deps" => s.deps.yy = f64::INFINITY,
            _ => s.deps_e.xx = f64::NEG_INFINITY,
        }
        assert_eq!(
            fit_state(&set, &quick()).unwrap_err(),
            FitError::NonFinite { index, field }
        );
    }
    let mut set = full_set();
    set.sigma.xx = f64::NAN;
    assert_eq!(
        fit_state(&set, &quick()).unwrap_err(),
        FitError::Basis(BasisError::NonFinite)
    );
}

#[test]
fn isotropic_state_has_no_frame() {
    let mut set = full_set();
    set.sigma = Sym2::isotropic(-1.0);
    assert!(matches!(
        fit_state(&set, &quick()),
        Err(FitError::Basis(BasisError::Isotropic { .. }))
    ));
}

#[test]
fn invalid_options_and_scale() {
    let set = full_set();
    let bad = FitOptions {
        confidence: 0.0,
        ..FitOptions::default()
    };
    assert!(matches!(
        fit_state(&set, &bad),
        Err(FitError::InvalidOption {
            name: "confidence",
            ..
        })
    ));
    let fit = fit_state(&set, &quick()).unwrap();
    for kbar in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        assert!(matches!(
            FitRow::new(&fit, kbar),
            Err(FitError::InvalidOption { name: "kbar", .. })
        ));
    }
}

#[test]
fn building_blocks_refuse_bad_input() {
    assert_eq!(
        fit_linear(&[Sym2::ZERO; 3], &[Sym2::ZERO; 2]).unwrap_err(),
        FitError::LengthMismatch { dsigma: 3, deps: 2 }
    );
    let ds = [Sym2::new(1.0, 0.0, 0.0), Sym2::new(0.0, 1.0, 0.0)];
    assert_eq!(
        fit_linear(&ds, &ds).unwrap_err(),
        FitError::TooFewProbes {
            fit: "linear",
            needed: 3,
            got: 2
        }
    );
    assert_eq!(
        fit_slope("k2", &[0.0, 0.0], &[1.0, 2.0]).unwrap_err(),
        FitError::RankDeficient {
            fit: "k2",
            rank: 0,
            needed: 1
        }
    );
    assert_eq!(
        fit_slope("k2", &[1.0, f64::NAN], &[1.0, 2.0]).unwrap_err(),
        FitError::NonFinite {
            index: 1,
            field: "x"
        }
    );
    // A zero response: the compliance is zero and R² undefined, not NaN.
    let ds = [
        Sym2::new(1.0, 0.0, 0.0),
        Sym2::new(0.0, 1.0, 0.0),
        Sym2::new(0.0, 0.0, 1.0),
    ];
    let fit = fit_linear(&ds, &[Sym2::ZERO; 3]).unwrap();
    assert_eq!(
        (
            fit.r2,
            fit.asymmetry,
            fit.relative_rms,
            fit.max_relative_deviation
        ),
        (None, None, None, None)
    );
    assert_eq!(fit.compliance.norm(), 0.0);
    // The hinge with all-negative y has no loading probe.
    let x: Vec<Components> = (0..10)
        .map(|i| {
            let t = f64::from(i);
            Components::new(t.cos(), t.sin(), 0.1 * t)
        })
        .collect();
    assert!(matches!(
        fit_hinge(&x, &[-1.0; 10], false, 50, None),
        Err(FitError::NoLoadingProbes { needed: 3, .. })
    ));
    // The hinge refuses what it cannot fit, naming it, by either search.
    let y: Vec<f64> = (0..10).map(|i| f64::from(i) - 3.0).collect();
    for exhaustive in [false, true] {
        let fit = |x: &[Components], y: &[f64], it: usize| {
            if exhaustive {
                calib::fit_hinge_exhaustive(x, y, false)
            } else {
                fit_hinge(x, y, false, it, None)
            }
        };
        assert_eq!(
            fit(&x, &y[..9], 50).unwrap_err(),
            FitError::LengthMismatch {
                dsigma: 10,
                deps: 9
            }
        );
        let mut bad_y = y.clone();
        bad_y[4] = f64::NAN;
        assert_eq!(
            fit(&x, &bad_y, 50).unwrap_err(),
            FitError::NonFinite {
                index: 4,
                field: "y"
            }
        );
        let mut bad_x = x.clone();
        bad_x[7] = Components::new(0.0, f64::INFINITY, 0.0);
        assert_eq!(
            fit(&bad_x, &y, 50).unwrap_err(),
            FitError::NonFinite {
                index: 7,
                field: "x"
            }
        );
    }
    assert!(matches!(
        fit_hinge(&x, &y, false, 0, None),
        Err(FitError::InvalidOption {
            name: "max_iterations",
            ..
        })
    ));
}

#[test]
fn the_hinge_reports_its_own_residuals() {
    let mut g = generator();
    g.noise = 0.1;
    let set = g.generate("s", &rule()).unwrap();
    let (x, y) = hinge_data(&set);
    for fit in [
        fit_hinge(&x, &y, false, 100, None).unwrap(),
        calib::fit_hinge_exhaustive(&x, &y, false).unwrap(),
    ] {
        // r_i = y_i − max(0, g·x_i): the objective is their sum of squares,
        // the rms their root mean square.
        assert_eq!((fit.n, fit.residuals.len()), (y.len(), y.len()));
        for ((r, xi), yi) in fit.residuals.iter().zip(&x).zip(&y) {
            assert!((r - (yi - fit.g.dot(xi).max(0.0))).abs() < 1e-10);
        }
        let ss: f64 = fit.residuals.iter().map(|r| r * r).sum();
        assert!((fit.objective - ss).abs() < 1e-12 * ss);
        assert!((fit.rms_residual - (ss / y.len() as f64).sqrt()).abs() < 1e-12);
        assert!(fit.rms_residual > 0.0, "noisy data leave residuals");
        assert_eq!(
            fit.n_loading,
            x.iter().filter(|xi| fit.g.dot(xi) > 0.0).count()
        );
    }
}

#[test]
fn an_iteration_cap_is_a_status_not_an_error() {
    // Noisy probes whose zone needs more than one refit from every start.
    let mut g = generator();
    g.noise = 0.2;
    g.seed = 4;
    let set = g.generate("s", &rule()).unwrap();
    let (x, y) = hinge_data(&set);
    let capped = fit_hinge(&x, &y, false, 1, None).unwrap();
    assert_eq!(capped.status, HingeStatus::MaxIterations);
    assert_eq!(capped.iterations, 1);
    assert!(capped.k1.is_finite() && capped.r2.unwrap().is_finite());
    let free = fit_hinge(&x, &y, false, 100, None).unwrap();
    assert!(free.status.is_minimum(), "{:?}", free.status);
    assert!(free.iterations > 1);
    assert!(free.objective <= capped.objective);
}

/// The hinge regression's data of a set as `fit_state` builds them: `x` the
/// stress increments with `|dσ_q|`, `y` the plastic strains along `N̂1`.
fn hinge_data(set: &ProbeSet) -> (Vec<Components>, Vec<f64>) {
    let sel = set.selection(false).unwrap();
    let n1 = calib::fit_flow_direction(&sel.deps_p).unwrap().n1;
    let x = sel
        .dsigma
        .iter()
        .map(|s| Components::new(s.d, s.s, s.q.abs()))
        .collect();
    (x, sel.deps_p.iter().map(|e| n1.dot(e)).collect())
}

#[test]
fn a_minimum_on_a_kink_is_a_status_and_keeps_a_good_fit() {
    // At high noise the minimum often has a probe on the zone's boundary
    // (a kink of the objective, where no zone is self-consistent): the fit
    // says so, and it is as good as a converged fit at that noise.
    let mut statuses = Vec::new();
    for seed in 0..20 {
        let mut g = generator();
        g.noise = 0.2;
        g.seed = seed;
        let set = g.generate("s", &rule()).unwrap();
        let fit = fit_state(&set, &quick()).unwrap();
        assert!((fit.k1() - 2.0).abs() < 0.1 && (fit.m1() - rule().m1()).norm() < 0.05);
        statuses.push(fit.rule_fit.hinge.status);
        if fit.rule_fit.hinge.status == HingeStatus::Boundary {
            let row = serde_json::to_value(FitRow::new(&fit, 1.0).unwrap()).unwrap();
            assert_eq!(row["hinge_status"], "boundary");
        }
    }
    assert!(statuses.contains(&HingeStatus::Boundary), "{statuses:?}");
    assert!(statuses.contains(&HingeStatus::Converged), "{statuses:?}");
}

#[test]
fn bootstrap_of_a_fragile_set_counts_its_failures() {
    // Six probes of which only three load: most resamples lose a loading
    // direction and fail; the failures are counted, not fatal.
    let basis = StressBasis::of(&sigma()).unwrap();
    let r = rule();
    let mut dirs: Vec<Sym2> = generator().directions().unwrap();
    dirs.sort_by(|a, b| {
        r.loading(&basis.components(b))
            .total_cmp(&r.loading(&basis.components(a)))
    });
    let mut few: Vec<Sym2> = vec![dirs[0], dirs[40], dirs[60]];
    few.extend(dirs[dirs.len() - 3..].iter().copied());
    let set = generator().generate_along("s", &r, &few).unwrap();
    let opts = FitOptions {
        bootstrap: 50,
        ..FitOptions::default()
    };
    let fit = fit_state(&set, &opts).unwrap();
    let b = fit.bootstrap.unwrap();
    assert!(b.failed > 0 && b.failed <= 50);
    let row = FitRow::new(&fit, 1.0).unwrap();
    assert_eq!(row.bootstrap_failed, b.failed);
    serde_json::to_string(&row).unwrap();
}

fn sym2() -> impl Strategy<Value = Sym2> {
    let v = prop_oneof![
        Just(0.0),
        -1.0..1.0,
        (-1.0..1.0f64).prop_map(|x| x * 1e-12),
        (-1.0..1.0f64).prop_map(|x| x * 1e12),
    ];
    (v.clone(), v.clone(), v).prop_map(|(a, b, c)| Sym2::new(a, b, c))
}

/// `a` and `b` are the same JSON tree, numbers equal to a few ulps (a JSON
/// float read back may be one ulp off).
fn same_json(a: &serde_json::Value, b: &serde_json::Value) -> bool {
    use serde_json::Value;
    match (a, b) {
        (Value::Number(x), Value::Number(y)) => {
            let (x, y) = (x.as_f64().unwrap(), y.as_f64().unwrap());
            (x - y).abs() <= 4.0 * f64::EPSILON * x.abs().max(y.abs())
        }
        (Value::Array(x), Value::Array(y)) => {
            x.len() == y.len() && x.iter().zip(y).all(|(x, y)| same_json(x, y))
        }
        (Value::Object(x), Value::Object(y)) => {
            x.len() == y.len()
                && x.iter()
                    .all(|(k, v)| y.get(k).is_some_and(|w| same_json(v, w)))
        }
        (x, y) => x == y,
    }
}

/// Arbitrary probe tables (zeros, tiny and huge values, any length) never
/// make the fit panic or produce a non-finite value: a fit is finite with
/// unit directions, its row is accepted and reads back from its JSON as it
/// was written (a NaN would have become `null`, which does not read back
/// into a number), and a failure is a documented error, not a non-finite
/// result. The generated tables reach both outcomes.
#[test]
fn arbitrary_probes_never_panic() {
    use proptest::test_runner::{Config, TestRunner};
    use std::cell::Cell;
    // Half the tables are noise; the other half are probes of a real rule,
    // a few to a score of them, the table scaled to tiny, ordinary or huge
    // values, some unconverged: those mostly fit.
    let full = full_set().samples;
    let n = full.len();
    let scale = prop_oneof![Just(1e-12), Just(1e12), 0.1..10.0f64];
    let picks = prop::collection::vec((0..n, prop::bool::weighted(0.9)), 0..20);
    let synthetic = (scale, picks).prop_map(move |(x, picks)| {
        picks
            .into_iter()
            .map(|(k, conv)| {
                let s = &full[k];
                (s.dsigma * x, s.deps * x, s.deps_e * x, conv)
            })
            .collect::<Vec<_>>()
    });
    let noise = prop::collection::vec((sym2(), sym2(), sym2(), any::<bool>()), 0..12);
    let strategy = prop_oneof![noise, synthetic];
    let (fitted, refused) = (Cell::new(0), Cell::new(0));
    let mut runner = TestRunner::new(Config {
        cases: 200,
        failure_persistence: None,
        ..Config::default()
    });
    runner
        .run(&strategy, |samples| {
            let set = ProbeSet::new(
                "p",
                sigma(),
                samples
                    .into_iter()
                    .map(|(a, b, c, conv)| ProbeSample::new(a, b, c, conv))
                    .collect(),
            );
            let usable = set
                .samples
                .iter()
                .filter(|s| s.converged && !s.is_null())
                .count();
            let opts = FitOptions {
                bootstrap: 8,
                ..FitOptions::default()
            };
            match fit_state(&set, &opts) {
                Ok(fit) => {
                    fitted.set(fitted.get() + 1);
                    prop_assert!(usable >= 3, "fitted {usable} usable probes");
                    let unit = |c: Components| {
                        c.to_array().iter().all(|v| v.is_finite()) && (c.norm() - 1.0).abs() < 1e-12
                    };
                    prop_assert!(fit.k1().is_finite() && fit.k1() >= 0.0, "K1 {}", fit.k1());
                    prop_assert!(fit.k2().is_finite() && fit.k2_over_k1.is_finite());
                    prop_assert!(
                        unit(fit.m1()) && unit(fit.n1()),
                        "{:?} {:?}",
                        fit.m1(),
                        fit.n1()
                    );
                    let row = match FitRow::new(&fit, 1.0) {
                        Ok(row) => row,
                        Err(e) => return Err(TestCaseError::fail(format!("row refused: {e}"))),
                    };
                    let text = serde_json::to_string(&row).unwrap();
                    let back: FitRow = match serde_json::from_str(&text) {
                        Ok(back) => back,
                        Err(e) => return Err(TestCaseError::fail(format!("{e}: {text}"))),
                    };
                    prop_assert!(
                        same_json(
                            &serde_json::to_value(&back).unwrap(),
                            &serde_json::to_value(&row).unwrap()
                        ),
                        "{text}"
                    );
                }
                Err(e) => {
                    refused.set(refused.get() + 1);
                    prop_assert!(
                        !matches!(e, FitError::NonFiniteResult { .. }),
                        "the fit made a non-finite value: {e}"
                    );
                    if usable < 3 {
                        prop_assert!(
                            matches!(e, FitError::TooFewProbes { .. }),
                            "{usable} usable probes: {e}"
                        );
                    }
                }
            }
            Ok(())
        })
        .unwrap();
    assert!(
        fitted.get() >= 50 && refused.get() >= 50,
        "{} fitted, {} refused",
        fitted.get(),
        refused.get()
    );
}
