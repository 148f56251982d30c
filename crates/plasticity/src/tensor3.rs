//! Symmetric 3×3 tensors (`Sym3`) and their Mandel vectors (`Mandel6`), the
//! third dimension's counterparts of [`Sym2`](crate::Sym2) and
//! [`Mandel`](crate::Mandel).
//!
//! Conventions, as in 2D: tension positive; the Mandel vector of a tensor is
//! `[A11, A22, A33, √2·A23, √2·A13, √2·A12]`, so that `A:B` is the dot
//! product of the Mandel vectors and the Frobenius norm their length. The
//! stress measures are `p = −tr(σ)/3`, `s = σ + p·δ`, `q = sqrt(3/2·s:s)`
//! (`σ1 − σ3` in triaxial compression) and `η = q/p`.

use crate::tensor::SQRT_2;

/// A symmetric 3×3 tensor by its six components.
///
/// ```
/// use plasticity::Sym3;
/// // Triaxial compression: σ1 = 3 along z, σ2 = σ3 = 1 (compression
/// // magnitudes), tension positive.
/// let sigma = Sym3::new(-1.0, -1.0, -3.0, 0.0, 0.0, 0.0);
/// assert_eq!(sigma.pressure(), 5.0 / 3.0);
/// assert!((sigma.q() - 2.0).abs() < 1e-15);
/// assert_eq!(Sym3::from_mandel(sigma.mandel()), sigma);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Sym3 {
    /// `A11`.
    pub xx: f64,
    /// `A22`.
    pub yy: f64,
    /// `A33`.
    pub zz: f64,
    /// `A23`.
    pub yz: f64,
    /// `A13`.
    pub xz: f64,
    /// `A12`.
    pub xy: f64,
}

/// The Mandel vector `[A11, A22, A33, √2·A23, √2·A13, √2·A12]` of a
/// [`Sym3`].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Mandel6(pub [f64; 6]);

impl Sym3 {
    /// The zero tensor.
    pub const ZERO: Sym3 = Sym3::new(0.0, 0.0, 0.0, 0.0, 0.0, 0.0);

    /// The tensor of its components `xx, yy, zz, yz, xz, xy`.
    pub const fn new(xx: f64, yy: f64, zz: f64, yz: f64, xz: f64, xy: f64) -> Sym3 {
        Sym3 {
            xx,
            yy,
            zz,
            yz,
            xz,
            xy,
        }
    }

    /// `c·δ`.
    pub const fn isotropic(c: f64) -> Sym3 {
        Sym3::new(c, c, c, 0.0, 0.0, 0.0)
    }

    /// The tensor of a Mandel vector.
    pub fn from_mandel(m: Mandel6) -> Sym3 {
        let [a, b, c, d, e, f] = m.0;
        Sym3::new(a, b, c, d / SQRT_2, e / SQRT_2, f / SQRT_2)
    }

    /// Its Mandel vector.
    pub fn mandel(&self) -> Mandel6 {
        Mandel6([
            self.xx,
            self.yy,
            self.zz,
            SQRT_2 * self.yz,
            SQRT_2 * self.xz,
            SQRT_2 * self.xy,
        ])
    }

    /// The symmetric part of `a ⊗ b`.
    pub fn sym_outer(a: [f64; 3], b: [f64; 3]) -> Sym3 {
        Sym3::new(
            a[0] * b[0],
            a[1] * b[1],
            a[2] * b[2],
            0.5 * (a[1] * b[2] + a[2] * b[1]),
            0.5 * (a[0] * b[2] + a[2] * b[0]),
            0.5 * (a[0] * b[1] + a[1] * b[0]),
        )
    }

    /// The rows of its matrix.
    pub fn to_rows(&self) -> [[f64; 3]; 3] {
        [
            [self.xx, self.xy, self.xz],
            [self.xy, self.yy, self.yz],
            [self.xz, self.yz, self.zz],
        ]
    }

    /// The tensor of a matrix's symmetric part.
    pub fn sym_of_rows(m: &[[f64; 3]; 3]) -> Sym3 {
        Sym3::new(
            m[0][0],
            m[1][1],
            m[2][2],
            0.5 * (m[1][2] + m[2][1]),
            0.5 * (m[0][2] + m[2][0]),
            0.5 * (m[0][1] + m[1][0]),
        )
    }

    /// The matrix product `A·B` (not symmetric in general).
    pub fn matmul(&self, other: &Sym3) -> [[f64; 3]; 3] {
        let (a, b) = (self.to_rows(), other.to_rows());
        std::array::from_fn(|i| std::array::from_fn(|j| (0..3).map(|k| a[i][k] * b[k][j]).sum()))
    }

    /// `Q·A·Qᵀ` for a rotation `Q` (rows).
    pub fn rotated(&self, q: &[[f64; 3]; 3]) -> Sym3 {
        let a = self.to_rows();
        let qa: [[f64; 3]; 3] = std::array::from_fn(|i| {
            std::array::from_fn(|j| (0..3).map(|k| q[i][k] * a[k][j]).sum())
        });
        let out: [[f64; 3]; 3] = std::array::from_fn(|i| {
            std::array::from_fn(|j| (0..3).map(|k| qa[i][k] * q[j][k]).sum())
        });
        Sym3::sym_of_rows(&out)
    }

    /// Whether every component is finite.
    pub fn is_finite(&self) -> bool {
        self.mandel().0.iter().all(|v| v.is_finite())
    }

    /// `tr A`.
    pub fn trace(&self) -> f64 {
        self.xx + self.yy + self.zz
    }

    /// `p = −tr(σ)/3`, compression positive.
    pub fn pressure(&self) -> f64 {
        -self.trace() / 3.0
    }

    /// `s = A − tr(A)/3·δ`.
    pub fn deviator(&self) -> Sym3 {
        let m = self.trace() / 3.0;
        Sym3::new(
            self.xx - m,
            self.yy - m,
            self.zz - m,
            self.yz,
            self.xz,
            self.xy,
        )
    }

    /// `q = sqrt(3/2·s:s)`.
    pub fn q(&self) -> f64 {
        let s = self.deviator();
        (1.5 * s.ddot(&s)).sqrt()
    }

    /// `η = q/p`, `None` where `p ≤ 0`.
    pub fn eta(&self) -> Option<f64> {
        let p = self.pressure();
        (p > 0.0).then(|| self.q() / p)
    }

    /// `A:B`.
    pub fn ddot(&self, other: &Sym3) -> f64 {
        self.mandel().dot(&other.mandel())
    }

    /// The Frobenius norm `sqrt(A:A)`.
    pub fn norm(&self) -> f64 {
        self.mandel().norm()
    }
}

impl Mandel6 {
    /// `a·b`.
    pub fn dot(&self, other: &Mandel6) -> f64 {
        self.0.iter().zip(&other.0).map(|(a, b)| a * b).sum()
    }

    /// Its length.
    pub fn norm(&self) -> f64 {
        self.dot(self).sqrt()
    }
}

macro_rules! linear {
    ($t:ty, $($f:ident),+) => {
        impl std::ops::Add for $t {
            type Output = $t;
            fn add(self, o: $t) -> $t {
                let mut out = self;
                $(out.$f += o.$f;)+
                out
            }
        }
        impl std::ops::Sub for $t {
            type Output = $t;
            fn sub(self, o: $t) -> $t {
                let mut out = self;
                $(out.$f -= o.$f;)+
                out
            }
        }
        impl std::ops::Mul<f64> for $t {
            type Output = $t;
            fn mul(self, c: f64) -> $t {
                let mut out = self;
                $(out.$f *= c;)+
                out
            }
        }
        impl std::ops::Neg for $t {
            type Output = $t;
            fn neg(self) -> $t {
                self * -1.0
            }
        }
    };
}

linear!(Sym3, xx, yy, zz, yz, xz, xy);

impl std::ops::Add for Mandel6 {
    type Output = Mandel6;
    fn add(self, o: Mandel6) -> Mandel6 {
        Mandel6(std::array::from_fn(|k| self.0[k] + o.0[k]))
    }
}

impl std::ops::Mul<f64> for Mandel6 {
    type Output = Mandel6;
    fn mul(self, c: f64) -> Mandel6 {
        Mandel6(self.0.map(|v| v * c))
    }
}
