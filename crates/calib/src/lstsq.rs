//! Dense least squares with faer: the only module of the workspace that
//! uses faer.
//!
//! Every fit of the crate reduces to one of two problems, both solved with
//! the thin singular value decomposition of the design matrix (faer's
//! `thin_svd`):
//!
//! - [`solve`]: `min_X |A·X − B|` for a tall `n × N` design `A` and `K`
//!   right-hand sides. The numerical rank is the number of singular values
//!   above [`RANK_TOLERANCE`]`·σ_max`; a rank below `N` is refused with
//!   [`FitError::RankDeficient`] (the fit's parameters are not determined by
//!   the probes), never answered with a minimum-norm guess. The condition
//!   number `σ_max/σ_min` is reported with the solution.
//!   [`solve_rows`] is the same for a width known only at run time (the
//!   hinge regression's problems restricted to a subspace).
//! - [`principal_axis`]: the total-least-squares line through the origin of a
//!   cloud of 2-vectors, the first right singular vector of the `n × 2` data
//!   matrix.
//!
//! Callers pass finite data (the crate checks every probe before it gets
//! here); shapes are fixed by const generics, so no shape can be misused.

use faer::Mat;

use crate::FitError;

/// Singular values at or below this fraction of the largest one count as
/// zero when the rank of a design is decided.
///
/// The designs of the crate have columns of one physical scale (stress
/// increment components of one probe radius), so a relative tolerance is
/// meaningful. Probe directions that are exactly collinear or coplanar give
/// ratios of order `1e-16`; `1e-10` leaves ample room for measured stress
/// increments that deviate slightly from their targets.
pub const RANK_TOLERANCE: f64 = 1e-10;

/// The solution of a least-squares problem.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Solution<const N: usize, const K: usize> {
    /// `X` (N × K): column `k` solves right-hand side `k`.
    pub x: [[f64; K]; N],
    /// The condition number `σ_max/σ_min` of the design (finite: the design
    /// has full rank).
    pub condition: f64,
}

/// `min_X |A·X − B|` for the design `a` (rows are observations) and the
/// right-hand sides `b` (one row per observation), named `fit` in errors.
pub(crate) fn solve<const N: usize, const K: usize>(
    fit: &'static str,
    a: &[[f64; N]],
    b: &[[f64; K]],
) -> Result<Solution<N, K>, FitError> {
    assert_eq!(
        a.len(),
        b.len(),
        "design and right-hand side differ in length"
    );
    let (cols, condition) = svd_solve(fit, a.len(), N, K, |i, j| a[i][j], |i, k| b[i][k])?;
    Ok(Solution {
        x: std::array::from_fn(|j| std::array::from_fn(|k| cols[k][j])),
        condition,
    })
}

/// [`solve`] for a design whose width is known only at run time (`a` holds
/// `n` rows of `width` values each) and one right-hand side: the solution
/// and the condition number.
pub(crate) fn solve_rows(
    fit: &'static str,
    a: &[f64],
    width: usize,
    b: &[f64],
) -> Result<(Vec<f64>, f64), FitError> {
    assert_eq!(
        a.len(),
        b.len() * width,
        "design and right-hand side differ"
    );
    let (mut cols, condition) =
        svd_solve(fit, b.len(), width, 1, |i, j| a[i * width + j], |i, _| b[i])?;
    Ok((cols.swap_remove(0), condition))
}

/// The least-squares solution `X = V·S⁻¹·Uᵀ·B` of the `n × width` design
/// `a(i, j)` for `k` right-hand sides `b(i, k)`, one column of `X` per
/// right-hand side, and the condition number; the rank rules of [`solve`].
fn svd_solve(
    fit: &'static str,
    n: usize,
    width: usize,
    k: usize,
    a: impl Fn(usize, usize) -> f64,
    b: impl Fn(usize, usize) -> f64,
) -> Result<(Vec<Vec<f64>>, f64), FitError> {
    if n < width {
        return Err(FitError::TooFewProbes {
            fit,
            needed: width,
            got: n,
        });
    }
    let design = Mat::from_fn(n, width, a);
    let svd = design
        .thin_svd()
        .map_err(|_| FitError::NoConvergence { fit })?;
    let (u, s, v) = (svd.U(), svd.S(), svd.V());
    let sv: Vec<f64> = (0..width).map(|j| s[j]).collect();
    let smax = sv.iter().fold(0.0_f64, |m, &x| m.max(x));
    let rank = sv
        .iter()
        .filter(|&&x| smax > 0.0 && x > RANK_TOLERANCE * smax)
        .count();
    if rank < width {
        return Err(FitError::RankDeficient {
            fit,
            rank,
            needed: width,
        });
    }
    let smin = sv.iter().fold(f64::INFINITY, |m, &x| m.min(x));
    let cols = (0..k)
        .map(|c| {
            let w: Vec<f64> = (0..width)
                .map(|j| (0..n).map(|i| u[(i, j)] * b(i, c)).sum::<f64>() / sv[j])
                .collect();
            (0..width)
                .map(|i| (0..width).map(|j| v[(i, j)] * w[j]).sum())
                .collect()
        })
        .collect();
    Ok((cols, smax / smin))
}

/// The total-least-squares line through the origin of 2-vectors.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Axis {
    /// Unit direction of the line (sign arbitrary).
    pub direction: [f64; 2],
    /// Singular values `σ1 ≥ σ2` of the data matrix: `σ1²` is the sum of
    /// squared projections on the line, `σ2²` the sum of squared distances.
    pub singular_values: [f64; 2],
}

/// The principal axis of `points`, or `None` where all points are zero.
pub(crate) fn principal_axis(
    fit: &'static str,
    points: &[[f64; 2]],
) -> Result<Option<Axis>, FitError> {
    let n = points.len();
    if n == 0 || points.iter().all(|p| p[0] == 0.0 && p[1] == 0.0) {
        return Ok(None);
    }
    let data = Mat::from_fn(n, 2, |i, j| points[i][j]);
    let (direction, singular_values) = if n >= 2 {
        let svd = data
            .thin_svd()
            .map_err(|_| FitError::NoConvergence { fit })?;
        let (s, v) = (svd.S(), svd.V());
        ([v[(0, 0)], v[(1, 0)]], [s[0], s[1]])
    } else {
        // One point: its own direction (a 1 × 2 thin SVD would not give V's
        // second column, and the line is the point's).
        let p = points[0];
        let r = p[0].hypot(p[1]);
        ([p[0] / r, p[1] / r], [r, 0.0])
    };
    let r = direction[0].hypot(direction[1]);
    Ok(Some(Axis {
        direction: [direction[0] / r, direction[1] / r],
        singular_values,
    }))
}

/// A principal axis in `N` dimensions: the unit direction (sign arbitrary)
/// and the singular values of the data matrix, largest first.
pub(crate) type AxisN<const N: usize> = ([f64; N], [f64; N]);

/// The principal axis of `points` in `N` dimensions, or `None` where all
/// points are zero.
pub(crate) fn principal_axis_n<const N: usize>(
    fit: &'static str,
    points: &[[f64; N]],
) -> Result<Option<AxisN<N>>, FitError> {
    let n = points.len();
    if n == 0 || points.iter().all(|p| p.iter().all(|&v| v == 0.0)) {
        return Ok(None);
    }
    // Zero rows pad a set of fewer points than dimensions: they change
    // neither the right singular vectors nor the singular values.
    let rows = n.max(N);
    let data = Mat::from_fn(rows, N, |i, j| if i < n { points[i][j] } else { 0.0 });
    let svd = data
        .thin_svd()
        .map_err(|_| FitError::NoConvergence { fit })?;
    let (s, v) = (svd.S(), svd.V());
    let mut direction: [f64; N] = std::array::from_fn(|i| v[(i, 0)]);
    let r = direction.iter().map(|x| x * x).sum::<f64>().sqrt();
    direction = direction.map(|x| x / r);
    Ok(Some((direction, std::array::from_fn(|j| s[j]))))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solves_an_overdetermined_system_exactly() {
        let x_true = [[1.0, -2.0], [0.5, 3.0], [-1.5, 0.25]];
        let a: Vec<[f64; 3]> = (0..10)
            .map(|i| {
                let t = f64::from(i);
                [t.sin(), (2.0 * t).cos(), 1.0 + 0.1 * t]
            })
            .collect();
        let b: Vec<[f64; 2]> = a
            .iter()
            .map(|r| std::array::from_fn(|k| (0..3).map(|j| r[j] * x_true[j][k]).sum()))
            .collect();
        let s = solve("test", &a, &b).unwrap();
        for (got, want) in s.x.iter().flatten().zip(x_true.iter().flatten()) {
            assert!((got - want).abs() < 1e-12, "{got} vs {want}");
        }
        assert!(s.condition >= 1.0 && s.condition.is_finite());
    }

    #[test]
    fn collinear_design_is_rank_deficient() {
        let a: Vec<[f64; 2]> = (1..6).map(|i| [f64::from(i), 2.0 * f64::from(i)]).collect();
        let b: Vec<[f64; 1]> = (1..6).map(|i| [f64::from(i)]).collect();
        assert_eq!(
            solve("test", &a, &b),
            Err(FitError::RankDeficient {
                fit: "test",
                rank: 1,
                needed: 2
            })
        );
        let zero = vec![[0.0, 0.0]; 4];
        assert!(matches!(
            solve("test", &zero, &b[..4]),
            Err(FitError::RankDeficient { rank: 0, .. })
        ));
        assert_eq!(
            solve::<2, 1>("test", &a[..1], &b[..1]),
            Err(FitError::TooFewProbes {
                fit: "test",
                needed: 2,
                got: 1
            })
        );
    }

    #[test]
    fn principal_axis_of_a_noisy_line() {
        let pts: Vec<[f64; 2]> = (0..20)
            .map(|i| {
                let t = f64::from(i) - 7.0;
                let e = 1e-3 * (f64::from(i) * 1.3).sin();
                [0.6 * t - 0.8 * e, 0.8 * t + 0.6 * e]
            })
            .collect();
        let ax = principal_axis("test", &pts).unwrap().unwrap();
        let dot = (ax.direction[0] * 0.6 + ax.direction[1] * 0.8).abs();
        assert!((dot - 1.0).abs() < 1e-5);
        assert!(ax.singular_values[1] < 1e-2 * ax.singular_values[0]);
        assert_eq!(principal_axis("test", &[[0.0, 0.0]; 3]).unwrap(), None);
        let one = principal_axis("test", &[[3.0, 4.0]]).unwrap().unwrap();
        assert_eq!(one.direction, [0.6, 0.8]);
    }
}
