//! The hinge regression ends at the minimum of its objective: on a kink
//! where one lies there, never at an iterate that a neighbouring loading
//! zone improves on, and at the exhaustive search's global minimum on the
//! probe sets of the study. (The brute-force comparisons over every zone of
//! small problems are the unit tests of `calib::hinge`.)

use calib::synthetic::{SyntheticProbes, isotropic_compliance};
use calib::{
    FitOptions, HingeFit, HingeStatus, ProbeSet, fit_flow_direction, fit_hinge,
    fit_hinge_exhaustive, fit_hinge_from, fit_state,
};
use plasticity::{Components, NonCoaxialRule, Sym2};

fn rule() -> NonCoaxialRule {
    NonCoaxialRule::new(
        2.0,
        0.6,
        Components::new(0.3, 1.0, 0.0),
        Components::new(0.1, 0.9, 0.4),
    )
    .unwrap()
}

fn noisy(noise: f64, seed: u64) -> ProbeSet {
    let mut g = SyntheticProbes::new(Sym2::new(-0.8, -1.2, 0.1), isotropic_compliance(0.5, 1.2));
    g.noise = noise;
    g.seed = seed;
    g.generate("s", &rule()).unwrap()
}

/// The regression's data as `fit_state` builds them.
fn data(set: &ProbeSet) -> (Vec<Components>, Vec<f64>) {
    let sel = set.selection(false).unwrap();
    let n1 = fit_flow_direction(&sel.deps_p).unwrap().n1;
    let x = sel
        .dsigma
        .iter()
        .map(|s| Components::new(s.d, s.s, s.q.abs()))
        .collect();
    (x, sel.deps_p.iter().map(|e| n1.dot(e)).collect())
}

fn objective(x: &[Components], y: &[f64], g: &Components) -> f64 {
    x.iter()
        .zip(y)
        .map(|(xi, yi)| (yi - g.dot(xi).max(0.0)).powi(2))
        .sum()
}

/// Three probes fitted exactly by `g = (1, 1)`, and a fourth with `y = −1`
/// exactly on that `g`'s boundary `g·x = 0`. The minimum `S = 1` is on the
/// kink: with the fourth probe in the zone its least squares pushes it out,
/// without it the least squares puts it on the boundary again.
fn kink(in_plane: bool) -> (Vec<Components>, Vec<f64>) {
    let q = if in_plane { 0.0 } else { 1.0 };
    let mut x = vec![
        Components::new(1.0, 0.0, 0.0),
        Components::new(0.0, 1.0, 0.0),
        Components::new(-1.0, 1.0, 0.0),
    ];
    let mut y = vec![1.0, 1.0, -1.0];
    if !in_plane {
        x.push(Components::new(0.0, 0.0, q));
        y.push(1.0);
    }
    (x, y)
}

#[test]
fn a_minimum_on_a_kink_is_found_and_called_boundary() {
    for in_plane in [true, false] {
        let (x, y) = kink(in_plane);
        let g = Components::new(1.0, 1.0, if in_plane { 0.0 } else { 1.0 });
        let fits: [HingeFit; 2] = [
            fit_hinge(&x, &y, in_plane, 50, None).unwrap(),
            fit_hinge_exhaustive(&x, &y, in_plane).unwrap(),
        ];
        for fit in fits {
            assert_eq!(fit.status, HingeStatus::Boundary, "in-plane {in_plane}");
            assert!((fit.g - g).norm() < 1e-12, "{:?}", fit.g);
            assert!((fit.objective - 1.0).abs() < 1e-12);
            assert!(!fit.loading[2]);
            // Either side of the kink is higher.
            for t in [1e-3, -1e-3] {
                let moved = g + Components::new(-t, t, 0.0);
                assert!(objective(&x, &y, &moved) > fit.objective);
            }
        }
    }
}

#[test]
fn every_status_is_reached_and_named() {
    let (x, y) = data(&noisy(0.0, 0));
    let clean = fit_hinge(&x, &y, false, 100, None).unwrap();
    assert_eq!(clean.status, HingeStatus::Converged);
    assert_eq!(
        fit_hinge_exhaustive(&x, &y, false).unwrap().status,
        HingeStatus::Converged
    );
    let (x, y) = kink(false);
    assert_eq!(
        fit_hinge(&x, &y, false, 50, None).unwrap().status,
        HingeStatus::Boundary
    );
    let (x, y) = data(&noisy(0.2, 4));
    let capped = fit_hinge(&x, &y, false, 1, None).unwrap();
    assert_eq!(capped.status, HingeStatus::MaxIterations);
    assert!(!capped.status.is_minimum());
    let names: Vec<String> = [
        HingeStatus::Converged,
        HingeStatus::Boundary,
        HingeStatus::MaxIterations,
    ]
    .iter()
    .map(|s| {
        serde_json::to_value(s)
            .unwrap()
            .as_str()
            .unwrap()
            .to_owned()
    })
    .collect();
    assert_eq!(names, ["converged", "boundary", "max_iterations"]);
    // The names older files used for unchecked ends read as `boundary`.
    for old in ["\"cycling\"", "\"stalled\""] {
        let s: HingeStatus = serde_json::from_str(old).unwrap();
        assert_eq!(s, HingeStatus::Boundary);
    }
}

/// Issue 16: the regression stopped ("cycling") as soon as a shortened step
/// stayed in the zone it started from, although carrying on lowered the
/// objective. On noisy sets where zones flip probes in and out, the descent
/// now ends at a verified minimum, and that minimum is the global one of
/// the exhaustive search.
#[test]
fn issue_16_the_descent_does_not_stop_above_the_minimum() {
    let mut boundary = 0;
    for seed in 0..20 {
        let (x, y) = data(&noisy(0.2, seed));
        let local = fit_hinge(&x, &y, false, 100, None).unwrap();
        let global = fit_hinge_exhaustive(&x, &y, false).unwrap();
        assert!(local.status.is_minimum(), "seed {seed}: {:?}", local.status);
        assert!(
            global.objective <= local.objective * (1.0 + 1e-12),
            "seed {seed}"
        );
        assert!(
            (local.objective - global.objective).abs() <= 1e-12 * global.objective,
            "seed {seed}: {} above {}",
            local.objective,
            global.objective
        );
        boundary += usize::from(global.status == HingeStatus::Boundary);
        // The bootstrap's descent, started at the minimum, stays on it.
        let warm = fit_hinge(&x, &y, false, 100, Some(global.g)).unwrap();
        assert!((warm.objective - global.objective).abs() <= 1e-12 * global.objective);
    }
    assert!(boundary > 0, "no minimum on a kink in these sets");
}

#[test]
fn the_state_fit_is_the_global_minimum_and_no_start_beats_it() {
    // At a noise of the size of the signal the objective has local minima:
    // the descent from a start can end in one, never below the exhaustive
    // search's minimum, which is the fit of the state.
    let mut above = 0;
    for seed in 0..10 {
        let set = noisy(1.0, seed);
        let (x, y) = data(&set);
        let global = fit_hinge_exhaustive(&x, &y, false).unwrap();
        let fit = fit_state(
            &set,
            &FitOptions {
                bootstrap: 0,
                ..FitOptions::default()
            },
        )
        .unwrap();
        assert_eq!(fit.rule_fit.hinge.objective, global.objective);
        for k in 0..12 {
            let t = k as f64 * std::f64::consts::TAU / 12.0;
            let start = Components::new(t.cos(), t.sin(), 0.5);
            if let Ok(run) = fit_hinge_from(&x, &y, false, 100, start) {
                assert!(run.status.is_minimum());
                assert!(
                    run.objective >= global.objective * (1.0 - 1e-12),
                    "seed {seed}"
                );
                above += usize::from(run.objective > global.objective * (1.0 + 1e-9));
            }
        }
    }
    assert!(
        above > 0,
        "every start found the global minimum: no local minimum tested"
    );
}
