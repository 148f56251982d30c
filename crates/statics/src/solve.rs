//! The sparse solves (the condensation on the cell strain, the LU of the
//! incremental solve and the factorisation its low-rank updates reuse). The
//! only module of the crate that uses faer.

use crate::StaticError;
use crate::network::{Network, NetworkOptions};
use dem_core::{Mat2, State};
use faer::linalg::solvers::Solve;
use faer::sparse::{SparseColMat, SymbolicSparseColMat};
use faer::{Mat, Side};
use plasticity::flow::Compliance;
use serde::{Deserialize, Serialize};

/// Elastic moduli of a state in units of `k̄`: `σ = K·tr(ε)·δ + 2G·dev ε`
/// for an isotropic response, read off the Mandel stiffness `D` as
/// `K = d̂·D·d̂/2`, `G_dev = ŝ·D·ŝ/2` with `ŝ = [1, −1, 0]/√2`, and
/// `G_xy = D_33/2`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Moduli {
    /// Bulk modulus `K/k̄`.
    pub bulk: f64,
    /// Shear modulus of `xx − yy` shear, `G_dev/k̄`.
    pub shear_dev: f64,
    /// Shear modulus of `xy` shear, `G_xy/k̄`.
    pub shear_xy: f64,
}

/// The elastic tensor of a state and how it was found.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ElasticTensor {
    /// Mandel stiffness `D` (`dσ = D·dε`), rows.
    pub stiffness: [[f64; 3]; 3],
    /// Mandel compliance `C = D⁻¹` (`dε = C·dσ`).
    pub compliance: Compliance,
    /// `‖C − Cᵀ‖/‖C‖` (Frobenius): zero for a potential; the terms of the
    /// carried forces make it small but not zero.
    pub symmetry_defect: f64,
    /// Moduli in units of `k̄`.
    pub moduli: Moduli,
    /// The stiffness scale `k̄` the moduli are divided by.
    pub kbar: f64,
    /// Estimate of the 1-norm condition number of the discs' tangent `K_uu`
    /// (of its symmetric part where that solved it).
    pub condition: f64,
    /// Hill's criterion: the second-order work `u·K_uu·u` of the discs'
    /// tangent is positive for every `u` (its symmetric part is positive
    /// definite). Sufficient for the stability of the network, not
    /// necessary; `false` flags a state with a soft mode that the carried
    /// forces turn soft enough to lose it.
    #[serde(default = "yes")]
    pub second_order_work_positive: bool,
    /// Largest relative residual `‖K_uu·x − b‖/‖b‖` of the three solves.
    pub residual: f64,
    /// Unknowns of the solve.
    pub unknowns: usize,
    /// Contacts of the network.
    pub contacts: usize,
    /// Rattlers left out.
    pub rattlers: usize,
}

/// The elastic tensor of `state` in the cell `h`, with the full tangent
/// (the limit of the dynamic elastic twin); `kbar` scales the moduli.
pub fn elastic_tensor(state: &State, h: &Mat2, kbar: f64) -> Result<ElasticTensor, StaticError> {
    elastic_tensor_with(state, h, kbar, NetworkOptions::default())
}

/// [`elastic_tensor`] with the choices of the linearisation spelled out.
pub fn elastic_tensor_with(
    state: &State,
    h: &Mat2,
    kbar: f64,
    opts: NetworkOptions,
) -> Result<ElasticTensor, StaticError> {
    let net = Network::build(state, h, opts)?;
    condense(&net, kbar)
}

fn yes() -> bool {
    true
}

/// Solve the network for unit cell strains and condense.
fn condense(net: &Network, kbar: f64) -> Result<ElasticTensor, StaticError> {
    let n = net.n_dof;
    let fact = |e: &dyn std::fmt::Debug| StaticError::Factorization(format!("{e:?}"));
    let k = compressed(n, net.k_uu.iter().copied());
    // Stability: positive second-order work, u·K·u > 0 for every u, is the
    // positive definiteness of the symmetric part.
    let ks = compressed(
        n,
        net.k_uu
            .iter()
            .flat_map(|&(r, c, v)| [(r, c, 0.5 * v), (c, r, 0.5 * v)]),
    );
    // Hill's criterion: positive second-order work, u·K·u > 0 for every u,
    // is the positive definiteness of the symmetric part. It is sufficient
    // for stability, not necessary (the tangent is not symmetric), so a
    // state that fails it is still solved, by LU, and flagged.
    let llt = ks.sp_cholesky(Side::Lower).ok();
    // The antisymmetric part (the terms of the carried forces) is small
    // next to the springs, of the order of the overlap over the disc size,
    // so the Cholesky factors of the symmetric part solve the whole system
    // by iterative refinement, each pass gaining that factor; a sparse LU
    // of the whole tangent takes over should it not converge.
    let b = Mat::<f64>::from_fn(n, 3, |i, j| -net.k_ue[i][j]);
    let residual_of = |x: &Mat<f64>| {
        let mut r = b.clone();
        for &(i, c, v) in &net.k_uu {
            for j in 0..3 {
                r[(i, j)] -= v * x[(c, j)];
            }
        }
        let mut worst: f64 = 0.0;
        for j in 0..3 {
            let (rn, bn) = (r.col(j).norm_l2(), b.col(j).norm_l2());
            let rel = if bn > 0.0 { rn / bn } else { rn };
            worst = if rel.is_nan() || worst.is_nan() {
                f64::NAN
            } else {
                worst.max(rel)
            };
        }
        (r, worst)
    };
    let mut x = b.clone();
    let mut residual = f64::NAN;
    if let Some(llt) = &llt {
        llt.solve_in_place(x.as_mut());
        let mut r;
        (r, residual) = residual_of(&x);
        let mut passes = 0;
        while residual > 1e-13 && passes < 30 {
            llt.solve_in_place(r.as_mut());
            x += &r;
            let last = residual;
            (r, residual) = residual_of(&x);
            passes += 1;
            if residual.is_nan() || residual >= 0.5 * last {
                break;
            }
        }
    }
    let mut lu = None;
    if residual.is_nan() || residual > 1e-10 {
        let f = k.sp_lu().map_err(|e| fact(&e))?;
        x = b.clone();
        f.solve_in_place(x.as_mut());
        residual = residual_of(&x).1;
        lu = Some(f);
    }
    if residual.is_nan() || residual > 1e-8 {
        return Err(StaticError::Singular { residual });
    }
    let mut d = net.s_e;
    for (m, row) in d.iter_mut().enumerate() {
        for (e, v) in row.iter_mut().enumerate() {
            *v += (0..n).map(|i| net.s_u[m][i] * x[(i, e)]).sum::<f64>();
        }
    }
    let det = det3(&d);
    let dsym = |i: usize, j: usize| 0.5 * (d[i][j] + d[j][i]);
    let minors = [
        dsym(0, 0),
        dsym(0, 0) * dsym(1, 1) - dsym(0, 1) * dsym(0, 1),
        det3(&[
            [dsym(0, 0), dsym(0, 1), dsym(0, 2)],
            [dsym(0, 1), dsym(1, 1), dsym(1, 2)],
            [dsym(0, 2), dsym(1, 2), dsym(2, 2)],
        ]),
    ];
    // Not positive, or NaN.
    let positive = |x: f64| x > 0.0;
    if !positive(det) || !minors.iter().all(|&m| positive(m)) {
        return Err(StaticError::CondensedSingular { det });
    }
    let c = inverse3(&d, det);
    let compliance = Compliance::new(c);
    let norm = compliance.norm();
    let defect = (compliance - compliance.transpose()).norm() / norm;
    let moduli = Moduli {
        bulk: (d[0][0] + d[0][1] + d[1][0] + d[1][1]) / 4.0 / kbar,
        shear_dev: (d[0][0] - d[0][1] - d[1][0] + d[1][1]) / 4.0 / kbar,
        shear_xy: d[2][2] / 2.0 / kbar,
    };
    Ok(ElasticTensor {
        stiffness: d,
        compliance,
        symmetry_defect: defect,
        moduli,
        kbar,
        condition: match (&llt, &lu) {
            (_, Some(f)) => condition_estimate(
                &k,
                |m| f.solve_in_place(m.as_mut()),
                |m| f.solve_transpose_in_place(m.as_mut()),
                n,
            ),
            (Some(f), None) => condition_estimate(
                &ks,
                |m| f.solve_in_place(m.as_mut()),
                |m| f.solve_in_place(m.as_mut()),
                n,
            ),
            (None, None) => f64::NAN,
        },
        second_order_work_positive: llt.is_some(),
        residual,
        unknowns: n,
        contacts: net.contacts,
        rattlers: net.rattlers,
    })
}

/// Solve `(K + α·I)·X = B` for the columns `b` of `B` by a sparse LU, `K`
/// the `n × n` matrix of the `(row, col, value)` entries `k` (duplicates
/// add up); `None` where the factorization fails or a column's relative
/// residual exceeds `tol` (a singular pivot that the LU passed through).
pub(crate) fn lu_solve(
    n: usize,
    k: &[(usize, usize, f64)],
    alpha: f64,
    b: &[Vec<f64>],
    tol: f64,
) -> Option<Vec<Vec<f64>>> {
    let x = Factored::new(n, k, alpha)?.solve(b);
    (residual(n, k, alpha, b, &x) <= tol).then_some(x)
}

/// The sparse LU of a network's tangent `K_uu + α·I`, kept to solve it
/// for any number of right-hand sides.
pub(crate) struct Factored {
    n: usize,
    lu: faer::sparse::linalg::solvers::Lu<usize, f64>,
}

impl Factored {
    /// Factorise the `n × n` matrix `k` (triplets) plus `alpha` on its
    /// diagonal; `None` where the LU fails.
    pub(crate) fn new(n: usize, k: &[(usize, usize, f64)], alpha: f64) -> Option<Factored> {
        let m = compressed(n, k.iter().copied().chain((0..n).map(|i| (i, i, alpha))));
        Some(Factored {
            n,
            lu: m.sp_lu().ok()?,
        })
    }

    /// The solutions for the columns `b` (each of `n`).
    pub(crate) fn solve(&self, b: &[Vec<f64>]) -> Vec<Vec<f64>> {
        let (n, cols) = (self.n, b.len());
        if cols == 0 {
            return Vec::new();
        }
        let mut x = Mat::<f64>::from_fn(n, cols, |i, j| b[j][i]);
        self.lu.solve_in_place(x.as_mut());
        (0..cols)
            .map(|j| (0..n).map(|i| x[(i, j)]).collect())
            .collect()
    }
}

/// The largest relative residual `‖(K + α·I)·x_j − b_j‖/‖b_j‖` of the
/// columns (infinite where one is NaN).
pub(crate) fn residual(
    n: usize,
    k: &[(usize, usize, f64)],
    alpha: f64,
    b: &[Vec<f64>],
    x: &[Vec<f64>],
) -> f64 {
    let l2 = |v: &[f64]| v.iter().map(|a| a * a).sum::<f64>().sqrt();
    let mut worst: f64 = 0.0;
    for (bj, xj) in b.iter().zip(x) {
        let mut r = bj.clone();
        for &(i, c, v) in k {
            r[i] -= v * xj[c];
        }
        for i in 0..n {
            r[i] -= alpha * xj[i];
        }
        let bn = l2(bj);
        if bn > 0.0 {
            let rel = l2(&r) / bn;
            // `f64::max` would drop a NaN.
            if rel.is_nan() {
                return f64::INFINITY;
            }
            worst = worst.max(rel);
        }
    }
    worst
}

/// Solve the symmetric positive definite system `K·X = B` by a sparse
/// Cholesky factorization: `K` the `n × n` matrix of the triplets `k`
/// (both triangles, duplicates added up), `B` and `X` by rows of `M`
/// columns. The solution and the largest relative residual
/// `‖K·x_j − b_j‖/‖b_j‖` of its columns (NaN where one is NaN); `None`
/// where `K` is not positive definite.
pub(crate) fn cholesky_solve<const M: usize>(
    n: usize,
    k: &[(usize, usize, f64)],
    b: &[[f64; M]],
) -> Option<(Vec<[f64; M]>, f64)> {
    let m = compressed(n, k.iter().copied());
    let llt = m.sp_cholesky(Side::Lower).ok()?;
    let bm = Mat::<f64>::from_fn(n, M, |i, j| b[i][j]);
    let mut x = bm.clone();
    llt.solve_in_place(x.as_mut());
    let mut worst: f64 = 0.0;
    for j in 0..M {
        let mut r = bm.col(j).to_owned();
        for &(i, c, v) in k {
            r[i] -= v * x[(c, j)];
        }
        let bn = bm.col(j).norm_l2();
        let rel = if bn > 0.0 {
            r.norm_l2() / bn
        } else {
            r.norm_l2()
        };
        worst = if rel.is_nan() || worst.is_nan() {
            f64::NAN
        } else {
            worst.max(rel)
        };
    }
    Some((
        (0..n).map(|i| std::array::from_fn(|j| x[(i, j)])).collect(),
        worst,
    ))
}

/// The inverse of a small dense matrix by LU with partial pivoting (not
/// finite where it is singular).
pub(crate) fn dense_inverse<const M: usize>(a: &[[f64; M]; M]) -> [[f64; M]; M] {
    let m = Mat::<f64>::from_fn(M, M, |i, j| a[i][j]);
    let mut inv = Mat::<f64>::identity(M, M);
    m.partial_piv_lu().solve_in_place(inv.as_mut());
    std::array::from_fn(|i| std::array::from_fn(|j| inv[(i, j)]))
}

/// Solve the dense square system `c·x = b` (row-major `c`) for the
/// columns `b`, overwritten by the `x`, by LU with partial pivoting;
/// `false` where an answer is not finite (`c` singular).
pub(crate) fn dense_solve(size: usize, c: &[f64], b: &mut [Vec<f64>]) -> bool {
    let m = Mat::<f64>::from_fn(size, size, |i, j| c[i * size + j]);
    let lu = m.partial_piv_lu();
    let mut x = Mat::<f64>::from_fn(size, b.len(), |i, j| b[j][i]);
    lu.solve_in_place(x.as_mut());
    for (j, col) in b.iter_mut().enumerate() {
        for (i, v) in col.iter_mut().enumerate() {
            *v = x[(i, j)];
        }
    }
    b.iter().flatten().all(|v| v.is_finite())
}

/// A square sparse matrix from `(row, col, value)` entries, duplicates
/// added up: sorted by column then row, so that the result does not depend
/// on the order of the entries.
fn compressed(
    n: usize,
    entries: impl Iterator<Item = (usize, usize, f64)>,
) -> SparseColMat<usize, f64> {
    let mut e: Vec<(usize, usize, f64)> = entries.collect();
    e.sort_unstable_by_key(|&(r, c, _)| (c, r));
    let mut col_ptr = vec![0usize; n + 1];
    let mut row_idx: Vec<usize> = Vec::with_capacity(e.len());
    let mut val: Vec<f64> = Vec::with_capacity(e.len());
    let mut last = (usize::MAX, usize::MAX);
    for (r, c, v) in e {
        if (r, c) == last {
            *val.last_mut().expect("a previous entry") += v;
        } else {
            row_idx.push(r);
            val.push(v);
            col_ptr[c + 1] += 1;
            last = (r, c);
        }
    }
    for j in 0..n {
        col_ptr[j + 1] += col_ptr[j];
    }
    let symbolic = SymbolicSparseColMat::new_checked(n, n, col_ptr, None, row_idx);
    SparseColMat::new(symbolic, val)
}

pub(crate) fn det3(m: &[[f64; 3]; 3]) -> f64 {
    m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
        - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
        + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
}

fn inverse3(m: &[[f64; 3]; 3], det: f64) -> [[f64; 3]; 3] {
    let mut inv = [[0.0; 3]; 3];
    for (i, row) in inv.iter_mut().enumerate() {
        for (j, v) in row.iter_mut().enumerate() {
            // Cofactor of (j, i).
            let (r0, r1) = ([1, 0, 0][j], [2, 2, 1][j]);
            let (c0, c1) = ([1, 0, 0][i], [2, 2, 1][i]);
            let minor = m[r0][c0] * m[r1][c1] - m[r0][c1] * m[r1][c0];
            let sign = if (i + j) % 2 == 0 { 1.0 } else { -1.0 };
            *v = sign * minor / det;
        }
    }
    inv
}

/// Hager's estimate of `‖K‖₁·‖K⁻¹‖₁` from a few solves with the factors
/// of `K` (`solve`, and `solve_t` with its transpose).
fn condition_estimate(
    k: &SparseColMat<usize, f64>,
    solve: impl Fn(&mut Mat<f64>),
    solve_t: impl Fn(&mut Mat<f64>),
    n: usize,
) -> f64 {
    let mut norm_k: f64 = 0.0;
    for j in 0..n {
        let s: f64 = k.val_of_col(j).iter().map(|v| v.abs()).sum();
        norm_k = norm_k.max(s);
    }
    let mut x = Mat::<f64>::from_fn(n, 1, |_, _| 1.0 / n as f64);
    let mut estimate = 0.0;
    for _ in 0..5 {
        let mut y = x.clone();
        solve(&mut y);
        estimate = (0..n).map(|i| y[(i, 0)].abs()).sum::<f64>();
        let mut z = Mat::<f64>::from_fn(n, 1, |i, _| if y[(i, 0)] >= 0.0 { 1.0 } else { -1.0 });
        solve_t(&mut z);
        let (j, zmax) = (0..n)
            .map(|i| (i, z[(i, 0)].abs()))
            .fold((0, 0.0), |acc, v| if v.1 > acc.1 { v } else { acc });
        let ztx: f64 = (0..n).map(|i| z[(i, 0)] * x[(i, 0)]).sum();
        if zmax <= ztx {
            break;
        }
        x = Mat::<f64>::from_fn(n, 1, |i, _| if i == j { 1.0 } else { 0.0 });
    }
    norm_k * estimate
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::builders::triangular;
    use crate::network::NetworkOptions;

    /// A square matrix as its size and `(row, col, value)` entries.
    type Entries = (usize, Vec<(usize, usize, f64)>);

    /// `‖A‖₁` (the largest column sum) of the inverse of the `n × n` matrix
    /// of `entries`, column by column: `A⁻¹·e_j` for every `j`, not
    /// Hager's few solves.
    fn inverse_norm1(n: usize, entries: &[(usize, usize, f64)]) -> f64 {
        let b: Vec<Vec<f64>> = (0..n)
            .map(|j| (0..n).map(|i| f64::from(u8::from(i == j))).collect())
            .collect();
        let x = lu_solve(n, entries, 0.0, &b, 1e-12).unwrap();
        x.iter()
            .map(|c| c.iter().map(|v| v.abs()).sum::<f64>())
            .fold(0.0, f64::max)
    }

    /// Hager's estimate against the condition number computed column by
    /// column: on a diagonal matrix (where it is exact by construction,
    /// after one step to the largest column of the inverse) and on a
    /// non-symmetric tridiagonal one whose transposed solves differ from
    /// its solves.
    #[test]
    fn the_condition_estimate_is_the_one_norm_condition_number() {
        let cases: Vec<Entries> = vec![
            (4, vec![(0, 0, 8.0), (1, 1, 0.5), (2, 2, 2.0), (3, 3, 4.0)]),
            (
                6,
                (0..6)
                    .flat_map(|i| {
                        let mut e = vec![(i, i, 3.0 + i as f64)];
                        if i + 1 < 6 {
                            e.push((i, i + 1, -2.5));
                            e.push((i + 1, i, 0.4 * (i as f64 + 1.0)));
                        }
                        e
                    })
                    .collect(),
            ),
        ];
        for (n, entries) in cases {
            let k = compressed(n, entries.iter().copied());
            let norm_k = (0..n)
                .map(|j| {
                    entries
                        .iter()
                        .filter(|e| e.1 == j)
                        .map(|e| e.2.abs())
                        .sum::<f64>()
                })
                .fold(0.0, f64::max);
            let exact = norm_k * inverse_norm1(n, &entries);
            let f = k.sp_lu().unwrap();
            let estimate = condition_estimate(
                &k,
                |m| f.solve_in_place(m.as_mut()),
                |m| f.solve_transpose_in_place(m.as_mut()),
                n,
            );
            assert!(
                (estimate - exact).abs() < 1e-12 * exact,
                "n = {n}: estimate {estimate} against {exact}"
            );
        }
    }

    /// The relative residual by hand: `K = [[2, 1], [0, 3]]` (with `α = 0.5`
    /// on the diagonal) and `x = [1, 1]` give `(K + α·I)·x = [3.5, 3.5]`;
    /// against `b = [3.5, 4.5]` the residual is `1/‖b‖`. A column of `b`
    /// that is zero is left out; a NaN is infinite.
    #[test]
    fn the_residual_is_relative_to_the_right_hand_side() {
        let k = [(0, 0, 2.0), (0, 1, 1.0), (1, 1, 3.0)];
        let b = vec![vec![3.5, 4.5], vec![0.0, 0.0]];
        let x = vec![vec![1.0, 1.0], vec![5.0, 5.0]];
        let want = 1.0 / (3.5f64 * 3.5 + 4.5 * 4.5).sqrt();
        assert!((residual(2, &k, 0.5, &b, &x) - want).abs() < 1e-16);
        let nan = vec![vec![f64::NAN, 1.0]];
        assert_eq!(residual(2, &k, 0.5, &b[..1], &nan), f64::INFINITY);
    }

    /// The condensed stiffness is refused unless its symmetric part is
    /// positive definite, even where its determinant is positive: two
    /// directions giving way (minors −, +, +) or the second and third
    /// (+, −, +) are caught by the leading minors, not by the determinant.
    #[test]
    fn a_condensed_stiffness_with_two_directions_giving_way_is_refused() {
        let a = triangular(1.98, 1.98, 0.5);
        let mut net = Network::build(&a.state, &a.cell.h, NetworkOptions::default()).unwrap();
        // No coupling to the discs: the condensed stiffness is `S_e`.
        net.k_ue.iter_mut().for_each(|r| *r = [0.0; 3]);
        net.s_u
            .iter_mut()
            .for_each(|r| r.iter_mut().for_each(|v| *v = 0.0));
        let condensed = |s_e: [[f64; 3]; 3]| {
            let mut n = net.clone();
            n.s_e = s_e;
            condense(&n, 1.0)
        };
        let ok = condensed([[2.0, 0.5, 0.0], [0.5, 3.0, 0.0], [0.0, 0.0, 1.0]]).unwrap();
        assert_eq!(ok.stiffness[0], [2.0, 0.5, 0.0]);
        for s_e in [
            [[-1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, 1.0]],
            [[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, -1.0]],
            // Positive diagonal, determinant > 0, a negative 2×2 minor
            // (`d00·d11 − d01²`, not `d00 + d11 − d01²`).
            [[1.0, 2.0, 0.0], [2.0, 1.0, 0.0], [0.0, 0.0, -1.0]],
            [[0.5, 0.6, 0.0], [0.6, 0.5, 0.0], [0.0, 0.0, -1.0]],
            // Not symmetric: a determinant > 0 with one negative eigenvalue
            // of the symmetric part, which a rank-one addition would lift.
            [[0.6, -0.9, -0.5], [0.7, 0.2, 0.0], [-0.3, -0.7, -0.1]],
        ] {
            assert!(det3(&s_e) > 0.0);
            match condensed(s_e) {
                Err(StaticError::CondensedSingular { det }) => assert_eq!(det, det3(&s_e)),
                other => panic!("{s_e:?}: {other:?}"),
            }
        }
        // A zero determinant (a direction of no stiffness) is refused too.
        let flat = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 0.0]];
        assert!(matches!(
            condensed(flat),
            Err(StaticError::CondensedSingular { det }) if det == 0.0
        ));
        // A positive-definite symmetric part with an antisymmetric part
        // whose own minors would be negative is accepted: only the
        // symmetric part counts.
        let skew = [[1.0, 3.0, 0.0], [-3.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
        assert!(condensed(skew).is_ok());
    }
}
