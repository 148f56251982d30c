//! Small geometric types: 2D vectors and general 2×2 matrices.

use bincode::{Decode, Encode};
use serde::{Deserialize, Serialize};
use std::ops::{Add, AddAssign, Mul, Neg, Sub, SubAssign};

/// A 2D vector.
#[derive(Debug, Clone, Copy, PartialEq, Default, Encode, Decode, Serialize, Deserialize)]
pub struct Vec2 {
    /// x component.
    pub x: f64,
    /// y component.
    pub y: f64,
}

impl Vec2 {
    /// The zero vector.
    pub const ZERO: Vec2 = Vec2 { x: 0.0, y: 0.0 };

    /// From components.
    #[inline(always)]
    pub const fn new(x: f64, y: f64) -> Vec2 {
        Vec2 { x, y }
    }
    /// Dot product.
    #[inline(always)]
    pub fn dot(self, o: Vec2) -> f64 {
        self.x * o.x + self.y * o.y
    }
    /// z component of the cross product `self × o`.
    #[inline(always)]
    pub fn cross(self, o: Vec2) -> f64 {
        self.x * o.y - self.y * o.x
    }
    /// Squared length.
    #[inline(always)]
    pub fn norm2(self) -> f64 {
        self.dot(self)
    }
    /// Length.
    #[inline(always)]
    pub fn norm(self) -> f64 {
        self.norm2().sqrt()
    }
    /// The vector turned a quarter turn counter-clockwise, `e_z × self`.
    #[inline(always)]
    pub fn perp(self) -> Vec2 {
        Vec2::new(-self.y, self.x)
    }
    /// True when both components are finite.
    pub fn is_finite(self) -> bool {
        self.x.is_finite() && self.y.is_finite()
    }
    /// Outer product `self ⊗ o`.
    pub fn outer(self, o: Vec2) -> Mat2 {
        Mat2::new(self.x * o.x, self.x * o.y, self.y * o.x, self.y * o.y)
    }
}

impl Add for Vec2 {
    type Output = Vec2;
    #[inline(always)]
    fn add(self, o: Vec2) -> Vec2 {
        Vec2::new(self.x + o.x, self.y + o.y)
    }
}
impl Sub for Vec2 {
    type Output = Vec2;
    #[inline(always)]
    fn sub(self, o: Vec2) -> Vec2 {
        Vec2::new(self.x - o.x, self.y - o.y)
    }
}
impl Neg for Vec2 {
    type Output = Vec2;
    #[inline(always)]
    fn neg(self) -> Vec2 {
        Vec2::new(-self.x, -self.y)
    }
}
impl Mul<f64> for Vec2 {
    type Output = Vec2;
    #[inline(always)]
    fn mul(self, k: f64) -> Vec2 {
        Vec2::new(self.x * k, self.y * k)
    }
}
impl Mul<Vec2> for f64 {
    type Output = Vec2;
    #[inline(always)]
    fn mul(self, v: Vec2) -> Vec2 {
        v * self
    }
}
impl AddAssign for Vec2 {
    #[inline(always)]
    fn add_assign(&mut self, o: Vec2) {
        self.x += o.x;
        self.y += o.y;
    }
}
impl SubAssign for Vec2 {
    #[inline(always)]
    fn sub_assign(&mut self, o: Vec2) {
        self.x -= o.x;
        self.y -= o.y;
    }
}

/// A general (not necessarily symmetric) 2×2 matrix, row-major:
/// `[[xx, xy], [yx, yy]]`.
///
/// A periodic cell `H` is such a matrix whose *columns* are the cell vectors:
/// `H = [[a.x, b.x], [a.y, b.y]]`.
#[derive(Debug, Clone, Copy, PartialEq, Default, Encode, Decode, Serialize, Deserialize)]
pub struct Mat2 {
    /// Row 1, column 1.
    pub xx: f64,
    /// Row 1, column 2.
    pub xy: f64,
    /// Row 2, column 1.
    pub yx: f64,
    /// Row 2, column 2.
    pub yy: f64,
}

impl Mat2 {
    /// The zero matrix.
    pub const ZERO: Mat2 = Mat2::new(0.0, 0.0, 0.0, 0.0);
    /// The identity.
    pub const IDENTITY: Mat2 = Mat2::new(1.0, 0.0, 0.0, 1.0);

    /// From rows `[[xx, xy], [yx, yy]]`.
    pub const fn new(xx: f64, xy: f64, yx: f64, yy: f64) -> Mat2 {
        Mat2 { xx, xy, yx, yy }
    }
    /// From two columns.
    pub const fn from_columns(a: Vec2, b: Vec2) -> Mat2 {
        Mat2::new(a.x, b.x, a.y, b.y)
    }
    /// A diagonal matrix.
    pub const fn diag(x: f64, y: f64) -> Mat2 {
        Mat2::new(x, 0.0, 0.0, y)
    }
    /// Column `j` (0 or 1).
    pub fn column(&self, j: usize) -> Vec2 {
        if j == 0 {
            Vec2::new(self.xx, self.yx)
        } else {
            Vec2::new(self.xy, self.yy)
        }
    }
    /// Determinant.
    pub fn det(&self) -> f64 {
        self.xx * self.yy - self.xy * self.yx
    }
    /// Inverse, or `None` for a singular or non-finite matrix.
    pub fn inverse(&self) -> Option<Mat2> {
        let d = self.det();
        if d == 0.0 || !d.is_finite() {
            return None;
        }
        let k = 1.0 / d;
        Some(Mat2::new(
            self.yy * k,
            -self.xy * k,
            -self.yx * k,
            self.xx * k,
        ))
    }
    /// Transpose.
    pub fn transpose(&self) -> Mat2 {
        Mat2::new(self.xx, self.yx, self.xy, self.yy)
    }
    /// Matrix–vector product.
    #[inline(always)]
    pub fn apply(&self, v: Vec2) -> Vec2 {
        Vec2::new(self.xx * v.x + self.xy * v.y, self.yx * v.x + self.yy * v.y)
    }
    /// `self · (x, y)` for an integer lattice offset.
    #[inline(always)]
    pub fn apply_image(&self, c: [i32; 2]) -> Vec2 {
        self.apply(Vec2::new(c[0] as f64, c[1] as f64))
    }
    /// Matrix product `self · o`.
    pub fn mul_mat(&self, o: &Mat2) -> Mat2 {
        Mat2::new(
            self.xx * o.xx + self.xy * o.yx,
            self.xx * o.xy + self.xy * o.yy,
            self.yx * o.xx + self.yy * o.yx,
            self.yx * o.xy + self.yy * o.yy,
        )
    }
    /// Frobenius norm.
    pub fn norm(&self) -> f64 {
        (self.xx * self.xx + self.xy * self.xy + self.yx * self.yx + self.yy * self.yy).sqrt()
    }
    /// Trace.
    pub fn trace(&self) -> f64 {
        self.xx + self.yy
    }
    /// True when every entry is finite.
    pub fn is_finite(&self) -> bool {
        self.xx.is_finite() && self.xy.is_finite() && self.yx.is_finite() && self.yy.is_finite()
    }
}

impl Add for Mat2 {
    type Output = Mat2;
    fn add(self, o: Mat2) -> Mat2 {
        Mat2::new(
            self.xx + o.xx,
            self.xy + o.xy,
            self.yx + o.yx,
            self.yy + o.yy,
        )
    }
}
impl Sub for Mat2 {
    type Output = Mat2;
    fn sub(self, o: Mat2) -> Mat2 {
        Mat2::new(
            self.xx - o.xx,
            self.xy - o.xy,
            self.yx - o.yx,
            self.yy - o.yy,
        )
    }
}
impl Mul<f64> for Mat2 {
    type Output = Mat2;
    fn mul(self, k: f64) -> Mat2 {
        Mat2::new(self.xx * k, self.xy * k, self.yx * k, self.yy * k)
    }
}
impl AddAssign for Mat2 {
    fn add_assign(&mut self, o: Mat2) {
        *self = *self + o;
    }
}
