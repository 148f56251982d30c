//! The plastic compliance: a 3×3 matrix acting on Mandel vectors.

use std::ops::{Add, Index, Mul, Sub};

use crate::basis::StressBasis;
use crate::tensor::{Mandel, Sym2};

/// A compliance `C`, the 3×3 matrix with `dε = C·dσ` on Mandel vectors
/// `[A11, A22, √2·A12]`: entry `(i, j)` maps Mandel component `j` of the
/// stress increment to Mandel component `i` of the strain increment.
///
/// The Mandel basis is orthonormal, so this matrix is symmetric exactly when
/// the fourth-order compliance tensor has the major symmetry
/// (`C_ijkl = C_klij`); [`Compliance::asymmetry`] measures how far it is from
/// that. [`Compliance::in_frame`] gives the entries in the `(d̂, ŝ, q̂)` frame
/// of a stress instead.
///
/// ```
/// use plasticity::{Compliance, Mandel, Sym2};
/// // K·N̂⊗M̂ with N̂ = M̂ = the unit pure shear: Mandel [0, 0, 1], xy = 1/√2.
/// let shear = Mandel::new(0.0, 0.0, 1.0).tensor();
/// let c = Compliance::outer(&shear, &shear) * 2.0;
/// assert!((c[(2, 2)] - 2.0).abs() < 1e-15);
/// let de = c.apply(&Sym2::new(0.0, 0.0, 1.0));
/// assert!((de.xy - 2.0).abs() < 1e-15);
/// assert_eq!(c.asymmetry(), Some(0.0));
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Compliance {
    /// Rows of the matrix in Mandel components.
    rows: [[f64; 3]; 3],
}

impl Compliance {
    /// The zero compliance (no plastic strain).
    pub const ZERO: Compliance = Compliance {
        rows: [[0.0; 3]; 3],
    };

    /// From its rows in Mandel components: `rows[i][j]` maps Mandel component
    /// `j` of `dσ` to component `i` of `dε`.
    pub const fn new(rows: [[f64; 3]; 3]) -> Compliance {
        Compliance { rows }
    }

    /// The rows in Mandel components.
    pub const fn rows(&self) -> [[f64; 3]; 3] {
        self.rows
    }

    /// The dyad `N ⊗ M` in Mandel components: `(N⊗M):dσ = N·(M:dσ)`.
    pub fn outer(n: &Sym2, m: &Sym2) -> Compliance {
        Self::outer_mandel(&n.mandel(), &m.mandel())
    }

    /// The dyad `n ⊗ m` of two Mandel vectors.
    pub fn outer_mandel(n: &Mandel, m: &Mandel) -> Compliance {
        Compliance {
            rows: std::array::from_fn(|i| std::array::from_fn(|j| n.0[i] * m.0[j])),
        }
    }

    /// `C:dσ` (tensors in, tensor out; the product is taken on Mandel vectors).
    pub fn apply(&self, dsigma: &Sym2) -> Sym2 {
        Sym2::from_mandel(self.apply_mandel(&dsigma.mandel()))
    }

    /// `C·v` on a Mandel vector.
    pub fn apply_mandel(&self, v: &Mandel) -> Mandel {
        Mandel(std::array::from_fn(|i| {
            self.rows[i][0] * v.0[0] + self.rows[i][1] * v.0[1] + self.rows[i][2] * v.0[2]
        }))
    }

    /// The transpose `Cᵀ`.
    pub fn transpose(&self) -> Compliance {
        Compliance {
            rows: std::array::from_fn(|i| std::array::from_fn(|j| self.rows[j][i])),
        }
    }

    /// The symmetric part `(C + Cᵀ)/2`.
    pub fn symmetric_part(&self) -> Compliance {
        (*self + self.transpose()) * 0.5
    }

    /// The antisymmetric part `(C − Cᵀ)/2`.
    pub fn antisymmetric_part(&self) -> Compliance {
        (*self - self.transpose()) * 0.5
    }

    /// Frobenius norm `sqrt(Σ C_ij²)` (the same in any orthonormal basis).
    pub fn norm(&self) -> f64 {
        self.rows
            .iter()
            .flatten()
            .fold(0.0_f64, |acc, &v| acc.hypot(v))
    }

    /// `|C − Cᵀ| / (2·|C|)` (Frobenius norms) — 0 for a symmetric compliance,
    /// 1 for an antisymmetric one — or `None` for the zero compliance.
    pub fn asymmetry(&self) -> Option<f64> {
        let n = self.norm();
        (n > 0.0 && n.is_finite()).then(|| self.antisymmetric_part().norm() / n)
    }

    /// True when every entry is finite.
    pub fn is_finite(&self) -> bool {
        self.rows.iter().flatten().all(|v| v.is_finite())
    }

    /// The entries in the `(d̂, ŝ, q̂)` frame of `basis`: `Bᵀ·C·B` with the
    /// columns of `B` the Mandel vectors `d̂, ŝ, q̂`, so that row/column 0, 1,
    /// 2 are the `d`, `s`, `q` components (as in [`crate::Components`]).
    pub fn in_frame(&self, basis: &StressBasis) -> [[f64; 3]; 3] {
        let b = [basis.d, basis.s, basis.q];
        let cb: [Mandel; 3] = std::array::from_fn(|j| self.apply_mandel(&b[j]));
        std::array::from_fn(|i| std::array::from_fn(|j| b[i].dot(&cb[j])))
    }

    /// The compliance whose entries in the `(d̂, ŝ, q̂)` frame of `basis` are
    /// `frame` (the inverse of [`Compliance::in_frame`]): `B·frame·Bᵀ`.
    pub fn from_frame(basis: &StressBasis, frame: &[[f64; 3]; 3]) -> Compliance {
        let b = [basis.d, basis.s, basis.q];
        let mut c = Compliance::ZERO;
        for (i, row) in frame.iter().enumerate() {
            for (j, &v) in row.iter().enumerate() {
                c = c + Compliance::outer_mandel(&b[i], &b[j]) * v;
            }
        }
        c
    }

    /// As an nalgebra matrix (Mandel components).
    pub fn to_matrix(&self) -> nalgebra::Matrix3<f64> {
        nalgebra::Matrix3::from_fn(|i, j| self.rows[i][j])
    }

    /// From an nalgebra matrix in Mandel components.
    pub fn from_matrix(m: &nalgebra::Matrix3<f64>) -> Compliance {
        Compliance {
            rows: std::array::from_fn(|i| std::array::from_fn(|j| m[(i, j)])),
        }
    }
}

impl Compliance {
    /// The inverse, the stiffness `D = C⁻¹` with `dσ = D·dε`, or `None` where
    /// `C` is singular or not finite.
    pub fn inverse(&self) -> Option<Stiffness> {
        let m = self.to_matrix().try_inverse()?;
        let d = Stiffness::from_matrix(&m);
        d.is_finite().then_some(d)
    }

    /// The condition number `σ_max/σ_min` of the matrix (singular values),
    /// infinite for a singular compliance.
    pub fn condition(&self) -> f64 {
        let sv = self.to_matrix().singular_values();
        let (hi, lo) = (sv.max(), sv.min());
        if lo > 0.0 { hi / lo } else { f64::INFINITY }
    }
}

/// A stiffness `D`, the 3×3 matrix with `dσ = D·dε` on Mandel vectors
/// `[A11, A22, √2·A12]`: the inverse of a [`Compliance`]. The tangent of a
/// strain-driven update ([`crate::ElastoPlastic::stress_increment`]) is one.
///
/// ```
/// use plasticity::{Compliance, Sym2};
/// let c = Compliance::new([[2.0, -0.5, 0.0], [-0.5, 2.0, 0.0], [0.0, 0.0, 3.0]]);
/// let d = c.inverse().unwrap();
/// let dsigma = Sym2::new(1e-3, -2e-3, 5e-4);
/// assert!((d.apply(&c.apply(&dsigma)) - dsigma).norm() < 1e-18);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Stiffness {
    /// Rows of the matrix in Mandel components.
    rows: [[f64; 3]; 3],
}

impl Stiffness {
    /// From its rows in Mandel components: `rows[i][j]` maps Mandel component
    /// `j` of `dε` to component `i` of `dσ`.
    pub const fn new(rows: [[f64; 3]; 3]) -> Stiffness {
        Stiffness { rows }
    }

    /// The rows in Mandel components.
    pub const fn rows(&self) -> [[f64; 3]; 3] {
        self.rows
    }

    /// `D:dε` (tensors in, tensor out; the product is taken on Mandel vectors).
    pub fn apply(&self, deps: &Sym2) -> Sym2 {
        Sym2::from_mandel(self.apply_mandel(&deps.mandel()))
    }

    /// `D·v` on a Mandel vector.
    pub fn apply_mandel(&self, v: &Mandel) -> Mandel {
        Compliance::new(self.rows).apply_mandel(v)
    }

    /// The inverse, the compliance `C = D⁻¹`, or `None` where `D` is singular.
    pub fn inverse(&self) -> Option<Compliance> {
        let m = self.to_matrix().try_inverse()?;
        let c = Compliance::from_matrix(&m);
        c.is_finite().then_some(c)
    }

    /// Frobenius norm `sqrt(Σ D_ij²)`.
    pub fn norm(&self) -> f64 {
        Compliance::new(self.rows).norm()
    }

    /// True when every entry is finite.
    pub fn is_finite(&self) -> bool {
        self.rows.iter().flatten().all(|v| v.is_finite())
    }

    /// The entries in the `(d̂, ŝ, q̂)` frame of `basis` (as
    /// [`Compliance::in_frame`]).
    pub fn in_frame(&self, basis: &StressBasis) -> [[f64; 3]; 3] {
        Compliance::new(self.rows).in_frame(basis)
    }

    /// The stiffness whose entries in the `(d̂, ŝ, q̂)` frame of `basis` are
    /// `frame` (the inverse of [`Stiffness::in_frame`]).
    pub fn from_frame(basis: &StressBasis, frame: &[[f64; 3]; 3]) -> Stiffness {
        Stiffness::new(Compliance::from_frame(basis, frame).rows())
    }

    /// As an nalgebra matrix (Mandel components).
    pub fn to_matrix(&self) -> nalgebra::Matrix3<f64> {
        Compliance::new(self.rows).to_matrix()
    }

    /// From an nalgebra matrix in Mandel components.
    pub fn from_matrix(m: &nalgebra::Matrix3<f64>) -> Stiffness {
        Stiffness::new(Compliance::from_matrix(m).rows())
    }
}

impl Index<(usize, usize)> for Stiffness {
    type Output = f64;
    /// Entry `(row, column)` in Mandel components.
    fn index(&self, (i, j): (usize, usize)) -> &f64 {
        &self.rows[i][j]
    }
}

impl Sub for Stiffness {
    type Output = Stiffness;
    fn sub(self, o: Stiffness) -> Stiffness {
        Stiffness::new((Compliance::new(self.rows) - Compliance::new(o.rows)).rows())
    }
}

impl Index<(usize, usize)> for Compliance {
    type Output = f64;
    /// Entry `(row, column)` in Mandel components.
    fn index(&self, (i, j): (usize, usize)) -> &f64 {
        &self.rows[i][j]
    }
}

impl Add for Compliance {
    type Output = Compliance;
    fn add(self, o: Compliance) -> Compliance {
        Compliance {
            rows: std::array::from_fn(|i| std::array::from_fn(|j| self.rows[i][j] + o.rows[i][j])),
        }
    }
}

impl Sub for Compliance {
    type Output = Compliance;
    fn sub(self, o: Compliance) -> Compliance {
        Compliance {
            rows: std::array::from_fn(|i| std::array::from_fn(|j| self.rows[i][j] - o.rows[i][j])),
        }
    }
}

impl Mul<f64> for Compliance {
    type Output = Compliance;
    fn mul(self, k: f64) -> Compliance {
        Compliance {
            rows: self.rows.map(|r| r.map(|v| v * k)),
        }
    }
}

impl From<nalgebra::Matrix3<f64>> for Compliance {
    fn from(m: nalgebra::Matrix3<f64>) -> Compliance {
        Compliance::from_matrix(&m)
    }
}

impl From<Compliance> for nalgebra::Matrix3<f64> {
    fn from(c: Compliance) -> nalgebra::Matrix3<f64> {
        c.to_matrix()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parts_add_up_and_asymmetry_is_bounded() {
        let c = Compliance::new([[1.0, 2.0, 0.0], [0.0, 3.0, -1.0], [4.0, 0.5, 2.0]]);
        let back = c.symmetric_part() + c.antisymmetric_part();
        assert_eq!(back, c);
        let a = c.asymmetry().unwrap();
        assert!(a > 0.0 && a < 1.0);
        let anti = Compliance::new([[0.0, 1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, 0.0]]);
        assert_eq!(anti.asymmetry(), Some(1.0));
        assert_eq!(Compliance::ZERO.asymmetry(), None);
        assert_eq!(Compliance::from(c.to_matrix()), c);
        let v = Mandel::new(0.3, -0.2, 0.7);
        let w: nalgebra::Vector3<f64> = c.apply_mandel(&v).into();
        assert!((w - c.to_matrix() * nalgebra::Vector3::from(v)).norm() < 1e-15);
    }

    #[test]
    fn frame_round_trip() {
        let basis = StressBasis::of(&Sym2::new(-0.7, -1.3, 0.2)).unwrap();
        let c = Compliance::new([[1.0, 2.0, 0.0], [0.0, 3.0, -1.0], [4.0, 0.5, 2.0]]);
        let back = Compliance::from_frame(&basis, &c.in_frame(&basis));
        assert!((back - c).norm() < 1e-14);
    }
}
