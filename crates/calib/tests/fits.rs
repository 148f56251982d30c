//! The building blocks of the calibration against values computed by hand:
//! data built with residuals orthogonal to the design, so that the least
//! squares and every statistic of the fit are known in closed form.

use calib::{FitError, fit_flow_direction, fit_linear, fit_slope};
use plasticity::{Compliance, Components, Mandel, Sym2};

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-12 * b.abs().max(1.0)
}

/// Points `a_i·u + b_i·v` (`u ⊥ v` unit, `Σ a_i·b_i = 0`): their principal
/// axis is `u`, with `σ1² = Σa²` and `σ2² = Σb²`.
fn strains(a: &[f64], b: &[f64], theta: f64) -> Vec<Components> {
    let (c, s) = (theta.cos(), theta.sin());
    a.iter()
        .zip(b)
        // A q component, which the in-plane fit ignores.
        .map(|(a, b)| Components::new(a * c - b * s, a * s + b * c, 7.0 * a))
        .collect()
}

#[test]
fn the_flow_direction_is_the_principal_axis_with_its_statistics() {
    let a = [3.0, -1.0, 2.0, 1.5];
    let b = [0.2, -0.4, 0.1, -0.8];
    assert!(a.iter().zip(&b).map(|(a, b)| a * b).sum::<f64>().abs() < 1e-15);
    let theta = 0.7;
    let fit = fit_flow_direction(&strains(&a, &b, theta)).unwrap();
    let (s1, s2) = (16.25f64, 0.85f64);
    assert!(close(fit.n1.d, theta.cos()) && close(fit.n1.s, theta.sin()));
    assert_eq!(fit.n1.q, 0.0);
    assert!(close(fit.singular_values[0], s1.sqrt()));
    assert!(close(fit.singular_values[1], s2.sqrt()));
    assert!(close(fit.line_fraction, s1 / (s1 + s2)));
    assert!(close(fit.rms_distance, (s2 / 4.0).sqrt()));
    assert!(fit.signed);
    assert_eq!(fit.n, 4);
    // The sense is that of the larger projections: Σ a = 5.5 > 0 above;
    // with every strain reversed, N̂1 is reversed.
    let neg: Vec<f64> = a.iter().map(|v| -v).collect();
    let flipped = fit_flow_direction(&strains(&neg, &b, theta)).unwrap();
    assert!(close(flipped.n1.d, -theta.cos()) && close(flipped.n1.s, -theta.sin()));
    assert!(flipped.signed);
    // Projections that sum to zero leave the sense to the decomposition.
    let even = fit_flow_direction(&strains(&[1.0, -1.0], &[0.0, 0.0], theta)).unwrap();
    assert!(!even.signed);
    assert!(close(even.n1.d.abs(), theta.cos()));
    assert!(close(even.line_fraction, 1.0));
    // Every strain on the line: all of it along N̂1, no distance.
    let on_line = fit_flow_direction(&strains(&a, &[0.0; 4], theta)).unwrap();
    assert_eq!(on_line.rms_distance, 0.0);
    assert!(close(on_line.line_fraction, 1.0));
}

#[test]
fn the_flow_direction_refuses_what_it_cannot_fit() {
    let mut e = strains(&[3.0, -1.0, 2.0], &[0.2, -0.4, 0.1], 0.3);
    assert_eq!(
        fit_flow_direction(&[Components::new(0.0, 0.0, 1.0); 3]).unwrap_err(),
        FitError::NoLoadingProbes {
            loading: 0,
            needed: 1
        }
    );
    e[2].s = f64::NAN;
    assert_eq!(
        fit_flow_direction(&e).unwrap_err(),
        FitError::NonFinite {
            index: 2,
            field: "deps_p"
        }
    );
}

#[test]
fn the_slope_through_the_origin_and_its_statistics() {
    // y = 1.5·x + r with Σ x·r = 0.
    let x = [1.0, 2.0, 3.0, 4.0];
    let r = [2.0, -1.0, 0.0, 0.0];
    let y: Vec<f64> = x.iter().zip(&r).map(|(x, r)| 1.5 * x + r).collect();
    let fit = fit_slope("k", &x, &y).unwrap();
    assert!(close(fit.slope, 1.5));
    for (got, want) in fit.residuals.iter().zip(&r) {
        assert!((got - want).abs() < 1e-12);
    }
    // SSR = 5; y = 3.5, 2, 4.5, 6 about their mean 4: SST = 8.5.
    assert!(close(fit.r2.unwrap(), 1.0 - 5.0 / 8.5));
    assert!(close(fit.rms_residual, (5.0f64 / 4.0).sqrt()));
    assert_eq!(fit.n, 4);
    // y constant: nothing to explain.
    let flat = fit_slope("k", &[1.0, 1.0], &[2.0, 2.0]).unwrap();
    assert!(close(flat.slope, 2.0));
    assert_eq!(flat.r2, None);
    assert_eq!(
        fit_slope("k", &[1.0, 2.0], &[1.0]).unwrap_err(),
        FitError::LengthMismatch { dsigma: 2, deps: 1 }
    );
    assert_eq!(
        fit_slope("k", &[1.0, 2.0], &[1.0, f64::INFINITY]).unwrap_err(),
        FitError::NonFinite {
            index: 1,
            field: "y"
        }
    );
}

#[test]
fn the_constant_compliance_and_its_deviations() {
    // Pairs ±e_k of stress increments whose strains share a deviation d_k:
    // Σ d·sᵀ = 0, so C is recovered exactly and the deviations are the d_k.
    let c = Compliance::new([[2.0, -0.5, 0.3], [-0.4, 1.5, 0.0], [0.1, 0.2, 2.5]]);
    let d = [[0.1, 0.0, 0.05], [0.0, -0.2, 0.0], [0.03, 0.04, 0.0]];
    let mut ds = Vec::new();
    let mut de = Vec::new();
    let mut dev = Vec::new();
    for k in 0..3 {
        for sign in [1.0, -1.0] {
            let mut s = [0.0; 3];
            s[k] = sign;
            let s = Mandel(s);
            ds.push(Sym2::from_mandel(s));
            de.push(Sym2::from_mandel(c.apply_mandel(&s) + Mandel(d[k])));
            dev.push(d[k]);
        }
    }
    let fit = fit_linear(&ds, &de).unwrap();
    assert!((fit.compliance - c).norm() < 1e-12);
    for (got, want) in fit.residuals.iter().zip(&dev) {
        assert!((0..3).all(|k| (got[k] - want[k]).abs() < 1e-12), "{got:?}");
    }
    let sq = |v: &[f64; 3]| v.iter().map(|x| x * x).sum::<f64>();
    let e: Vec<[f64; 3]> = de.iter().map(|e| e.mandel().0).collect();
    let ssr: f64 = dev.iter().map(sq).sum();
    let ss: f64 = e.iter().map(sq).sum();
    let sst: f64 = (0..3)
        .map(|k| {
            let m = e.iter().map(|v| v[k]).sum::<f64>() / 6.0;
            e.iter().map(|v| (v[k] - m).powi(2)).sum::<f64>()
        })
        .sum();
    assert!(close(fit.r2.unwrap(), 1.0 - ssr / sst));
    assert!(close(fit.relative_rms.unwrap(), (ssr / ss).sqrt()));
    let largest = dev.iter().map(|v| sq(v).sqrt()).fold(0.0, f64::max);
    assert!(close(
        fit.max_relative_deviation.unwrap(),
        largest / (ss / 6.0).sqrt()
    ));
    // |C − Cᵀ|/(2|C|) of the fitted compliance, which is not symmetric.
    assert!(close(
        fit.asymmetry.unwrap(),
        (c - c.transpose()).norm() / (2.0 * c.norm())
    ));
    assert!(fit.asymmetry.unwrap() > 0.05);
    // Unit increments along the axes: a perfectly conditioned design.
    assert!(close(fit.condition, 1.0));
    assert_eq!(fit.n, 6);
}
