//! The building blocks of the calibration: the principal direction of the
//! in-plane plastic strains, the slope through the origin and the
//! constant-compliance fit (the hinge regression of the loading mechanism
//! has a module of its own, `hinge`).
//!
//! **R².** Every report gives `R² = 1 − SSR/SST` with `SST` the sum of
//! squares about the mean of the fitted quantity (summed over components for
//! vector data), the stricter of the two conventions for a fit through the
//! origin. It is `None` where `SST = 0` (nothing to explain), never NaN.

use plasticity::{Compliance, Components, Sym2};
use serde::{Deserialize, Serialize};

use crate::FitError;
use crate::lstsq::{self, solve};

/// `1 − ssr/sst`, or `None` where `sst` is zero.
pub(crate) fn r_squared(ssr: f64, sst: f64) -> Option<f64> {
    let r2 = 1.0 - ssr / sst;
    (sst > 0.0 && r2.is_finite()).then_some(r2)
}

/// Sum of squares of `y` about its mean.
pub(crate) fn centred_ss(y: &[f64]) -> f64 {
    if y.is_empty() {
        return 0.0;
    }
    let mean = y.iter().sum::<f64>() / y.len() as f64;
    y.iter().map(|v| (v - mean).powi(2)).sum()
}

pub(crate) fn check_finite(values: &[f64], field: &'static str) -> Result<(), FitError> {
    match values.iter().position(|v| !v.is_finite()) {
        Some(index) => Err(FitError::NonFinite { index, field }),
        None => Ok(()),
    }
}

/// The flow direction `N̂1`: the total-least-squares line through the origin
/// of the in-plane plastic strains `(dε_d, dε_s)`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct DirectionFit {
    /// `N̂1` in the frame `(d̂, ŝ, q̂)`: unit, in-plane (`q = 0`), signed so
    /// that the projections `N̂1:dε_p` of the probes sum to a positive value
    /// (a loading mechanism produces strain along `+N̂1` only, so this is the
    /// sense in which loading gives positive strain).
    pub n1: Components,
    /// Singular values `σ1 ≥ σ2` of the `n × 2` matrix of in-plane plastic
    /// strains: `σ1²` is the sum of squared projections on the line, `σ2²`
    /// the sum of squared distances from it.
    pub singular_values: [f64; 2],
    /// `σ1²/(σ1² + σ2²)`: the share of the in-plane plastic strain (squared)
    /// that lies along the line, 1 when every strain is parallel to `N̂1`.
    pub line_fraction: f64,
    /// RMS distance of the strains from the line, `σ2/√n`.
    pub rms_distance: f64,
    /// False where the projections sum to exactly zero, so that the sense of
    /// `N̂1` is not determined by the data (it is then the SVD's).
    pub signed: bool,
    /// Number of probes.
    pub n: usize,
}

/// Fits [`DirectionFit`] to in-plane plastic strains (frame components; the
/// `q` components are ignored).
///
/// Errors: [`FitError::NonFinite`] for a non-finite strain (index into
/// `strains`, field `deps_p`); [`FitError::NoLoadingProbes`] where every
/// in-plane plastic strain is zero (no probe loaded the mechanism).
pub fn fit_flow_direction(strains: &[Components]) -> Result<DirectionFit, FitError> {
    if let Some(index) = strains
        .iter()
        .position(|e| !(e.d.is_finite() && e.s.is_finite()))
    {
        return Err(FitError::NonFinite {
            index,
            field: "deps_p",
        });
    }
    let points: Vec<[f64; 2]> = strains.iter().map(|e| [e.d, e.s]).collect();
    let axis = lstsq::principal_axis("n1", &points)?.ok_or(FitError::NoLoadingProbes {
        loading: 0,
        needed: 1,
    })?;
    let [mut a, mut b] = axis.direction;
    let sum: f64 = points.iter().map(|p| a * p[0] + b * p[1]).sum();
    if sum < 0.0 {
        (a, b) = (-a, -b);
    }
    let [s1, s2] = axis.singular_values;
    let total = s1 * s1 + s2 * s2;
    Ok(DirectionFit {
        n1: Components::new(a + 0.0, b + 0.0, 0.0),
        singular_values: axis.singular_values,
        line_fraction: if total > 0.0 { s1 * s1 / total } else { 1.0 },
        rms_distance: s2 / (points.len() as f64).sqrt(),
        signed: sum != 0.0,
        n: points.len(),
    })
}

/// A slope through the origin, `y ≈ k·x`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SlopeFit {
    /// The slope `k`.
    pub slope: f64,
    /// R² (`None` where the `y` do not vary).
    pub r2: Option<f64>,
    /// Residuals `y − k·x` per point.
    pub residuals: Vec<f64>,
    /// RMS of the residuals.
    pub rms_residual: f64,
    /// Number of points.
    pub n: usize,
}

/// The least-squares slope through the origin of `y` against `x` (faer), the
/// fit named `fit` in errors.
///
/// Errors: [`FitError::LengthMismatch`], [`FitError::NonFinite`] (field `x`
/// or `y`), [`FitError::TooFewProbes`] (no point),
/// [`FitError::RankDeficient`] (every `x` is zero).
pub fn fit_slope(fit: &'static str, x: &[f64], y: &[f64]) -> Result<SlopeFit, FitError> {
    if x.len() != y.len() {
        return Err(FitError::LengthMismatch {
            dsigma: x.len(),
            deps: y.len(),
        });
    }
    check_finite(x, "x")?;
    check_finite(y, "y")?;
    let a: Vec<[f64; 1]> = x.iter().map(|&v| [v]).collect();
    let b: Vec<[f64; 1]> = y.iter().map(|&v| [v]).collect();
    let slope = solve(fit, &a, &b)?.x[0][0];
    let residuals: Vec<f64> = x.iter().zip(y).map(|(xi, yi)| yi - slope * xi).collect();
    let ssr: f64 = residuals.iter().map(|r| r * r).sum();
    Ok(SlopeFit {
        slope,
        r2: r_squared(ssr, centred_ss(y)),
        rms_residual: (ssr / x.len() as f64).sqrt(),
        residuals,
        n: x.len(),
    })
}

/// A constant compliance `C` fitted to probes: `dε ≈ C·dσ` on Mandel
/// vectors (the incrementally linear model), and the deviations
/// from it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LinearFit {
    /// The fitted compliance (Mandel components).
    pub compliance: Compliance,
    /// R² over all three Mandel components (`None` where the strains do not
    /// vary).
    pub r2: Option<f64>,
    /// `|C − Cᵀ|/(2·|C|)`, 0 for a symmetric compliance (`None` for `C = 0`).
    pub asymmetry: Option<f64>,
    /// Deviations `dε − C·dσ` per probe (Mandel components): the incremental
    /// non-linearity.
    pub residuals: Vec<[f64; 3]>,
    /// `sqrt(Σ|dε − C·dσ|² / Σ|dε|²)` (`None` where every strain is zero).
    pub relative_rms: Option<f64>,
    /// The largest `|dε − C·dσ|` relative to the RMS of `|dε|` (`None` where
    /// every strain is zero).
    pub max_relative_deviation: Option<f64>,
    /// Condition number of the stress-increment design.
    pub condition: f64,
    /// Number of probes.
    pub n: usize,
}

/// Fits the constant compliance `C` with `deps ≈ C·dsigma` (Mandel vectors)
/// by least squares over all pairs (faer SVD).
///
/// Errors: [`FitError::LengthMismatch`]; [`FitError::NonFinite`] naming the
/// index and `dsigma` or `deps`; [`FitError::TooFewProbes`] below 3 probes;
/// [`FitError::RankDeficient`] where the stress increments do not span the
/// three Mandel dimensions.
///
/// ```
/// use calib::fit_linear;
/// use plasticity::{Compliance, Sym2};
/// let c = Compliance::new([[2.0, -0.5, 0.0], [-0.5, 2.0, 0.0], [0.0, 0.0, 2.5]]);
/// let ds: Vec<Sym2> = (0..8)
///     .map(|i| Sym2::new((i as f64).sin(), (i as f64 * 2.1).cos(), 0.3 * (i as f64 - 3.0)))
///     .collect();
/// let de: Vec<Sym2> = ds.iter().map(|d| c.apply(d)).collect();
/// let fit = fit_linear(&ds, &de)?;
/// assert!((fit.compliance - c).norm() < 1e-12);
/// assert!(fit.r2.unwrap() > 1.0 - 1e-12);
/// assert!(fit.asymmetry.unwrap() < 1e-12);
/// # Ok::<(), calib::FitError>(())
/// ```
pub fn fit_linear(dsigma: &[Sym2], deps: &[Sym2]) -> Result<LinearFit, FitError> {
    if dsigma.len() != deps.len() {
        return Err(FitError::LengthMismatch {
            dsigma: dsigma.len(),
            deps: deps.len(),
        });
    }
    for (index, (s, e)) in dsigma.iter().zip(deps).enumerate() {
        if !s.is_finite() {
            return Err(FitError::NonFinite {
                index,
                field: "dsigma",
            });
        }
        if !e.is_finite() {
            return Err(FitError::NonFinite {
                index,
                field: "deps",
            });
        }
    }
    let a: Vec<[f64; 3]> = dsigma.iter().map(|s| s.mandel().0).collect();
    let b: Vec<[f64; 3]> = deps.iter().map(|e| e.mandel().0).collect();
    let sol = solve("linear", &a, &b)?;
    // dεᵀ = dσᵀ·X, so C = Xᵀ.
    let compliance = Compliance::new(std::array::from_fn(|i| {
        std::array::from_fn(|j| sol.x[j][i])
    }));
    let residuals: Vec<[f64; 3]> = dsigma
        .iter()
        .zip(deps)
        .map(|(s, e)| (e.mandel() - compliance.apply_mandel(&s.mandel())).0)
        .collect();
    let n = dsigma.len();
    let ssr: f64 = residuals.iter().flatten().map(|r| r * r).sum();
    let sst: f64 = (0..3)
        .map(|k| centred_ss(&b.iter().map(|v| v[k]).collect::<Vec<_>>()))
        .sum();
    let ss: f64 = b.iter().flatten().map(|v| v * v).sum();
    let rms = (ss / n as f64).sqrt();
    let max_dev = residuals
        .iter()
        .map(|r| r[0].hypot(r[1]).hypot(r[2]))
        .fold(0.0_f64, f64::max);
    Ok(LinearFit {
        compliance,
        r2: r_squared(ssr, sst),
        asymmetry: compliance.asymmetry(),
        relative_rms: (ss > 0.0).then(|| (ssr / ss).sqrt()),
        max_relative_deviation: (rms > 0.0).then(|| max_dev / rms),
        residuals,
        condition: sol.condition,
        n,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn r_squared_is_none_where_it_is_not_a_number() {
        assert_eq!(r_squared(0.5, 2.0), Some(0.75));
        assert_eq!(r_squared(0.0, 0.0), None);
        assert_eq!(r_squared(1.0, 0.0), None);
        // Something to explain, but so little that SSR/SST overflows.
        assert_eq!(r_squared(1.0, 1e-310), None);
    }

    #[test]
    fn an_unsigned_direction_is_the_principal_axis_as_found() {
        // Projections that cancel exactly: the sense is the decomposition's.
        let points = [[0.6, 0.8], [-0.6, -0.8]];
        let strains: Vec<Components> = points
            .iter()
            .map(|p| Components::new(p[0], p[1], 0.0))
            .collect();
        let fit = fit_flow_direction(&strains).unwrap();
        let axis = lstsq::principal_axis("n1", &points).unwrap().unwrap();
        assert!(!fit.signed);
        assert_eq!([fit.n1.d, fit.n1.s], axis.direction.map(|v| v + 0.0));
    }

    #[test]
    fn a_zero_component_of_the_direction_is_plus_zero() {
        // Along either axis, in either sense: no −0.0 in the output (the
        // sense is set by negating the decomposition's direction).
        for axis in [0, 1] {
            for sign in [1.0, -1.0] {
                let along = |t: f64| {
                    let v = sign * t;
                    if axis == 0 {
                        Components::new(v, 0.0, 0.0)
                    } else {
                        Components::new(0.0, v, 0.0)
                    }
                };
                let fit = fit_flow_direction(&[along(1.0), along(2.0)]).unwrap();
                let [along_axis, other] = if axis == 0 {
                    [fit.n1.d, fit.n1.s]
                } else {
                    [fit.n1.s, fit.n1.d]
                };
                assert_eq!(along_axis, sign);
                assert_eq!(other.to_bits(), 0.0f64.to_bits(), "{axis} {sign}");
            }
        }
    }
}
