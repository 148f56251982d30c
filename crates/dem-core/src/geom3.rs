//! The third dimension's vector and matrix: `Vec3` (positions, velocities,
//! spins and the tangential springs of spheres) and `Mat3` (the triply
//! periodic lattice, its velocity gradient, the contact moment).

use bincode::{Decode, Encode};
use serde::{Deserialize, Serialize};
use std::ops::{Add, AddAssign, Mul, Neg, Sub, SubAssign};

/// A 3D vector.
#[derive(Debug, Clone, Copy, PartialEq, Default, Encode, Decode, Serialize, Deserialize)]
pub struct Vec3 {
    /// x component.
    pub x: f64,
    /// y component.
    pub y: f64,
    /// z component.
    pub z: f64,
}

impl Vec3 {
    /// The zero vector.
    pub const ZERO: Vec3 = Vec3 {
        x: 0.0,
        y: 0.0,
        z: 0.0,
    };

    /// From components.
    #[inline(always)]
    pub const fn new(x: f64, y: f64, z: f64) -> Vec3 {
        Vec3 { x, y, z }
    }
    /// Dot product.
    #[inline(always)]
    pub fn dot(self, o: Vec3) -> f64 {
        self.x * o.x + self.y * o.y + self.z * o.z
    }
    /// Cross product `self × o`.
    #[inline(always)]
    pub fn cross(self, o: Vec3) -> Vec3 {
        Vec3::new(
            self.y * o.z - self.z * o.y,
            self.z * o.x - self.x * o.z,
            self.x * o.y - self.y * o.x,
        )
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
    /// True when every component is finite.
    pub fn is_finite(self) -> bool {
        self.x.is_finite() && self.y.is_finite() && self.z.is_finite()
    }
}

impl Add for Vec3 {
    type Output = Vec3;
    #[inline(always)]
    fn add(self, o: Vec3) -> Vec3 {
        Vec3::new(self.x + o.x, self.y + o.y, self.z + o.z)
    }
}
impl Sub for Vec3 {
    type Output = Vec3;
    #[inline(always)]
    fn sub(self, o: Vec3) -> Vec3 {
        Vec3::new(self.x - o.x, self.y - o.y, self.z - o.z)
    }
}
impl Neg for Vec3 {
    type Output = Vec3;
    #[inline(always)]
    fn neg(self) -> Vec3 {
        Vec3::new(-self.x, -self.y, -self.z)
    }
}
impl Mul<f64> for Vec3 {
    type Output = Vec3;
    #[inline(always)]
    fn mul(self, c: f64) -> Vec3 {
        Vec3::new(self.x * c, self.y * c, self.z * c)
    }
}
impl Mul<Vec3> for f64 {
    type Output = Vec3;
    #[inline(always)]
    fn mul(self, v: Vec3) -> Vec3 {
        v * self
    }
}
impl AddAssign for Vec3 {
    #[inline(always)]
    fn add_assign(&mut self, o: Vec3) {
        *self = *self + o;
    }
}
impl SubAssign for Vec3 {
    #[inline(always)]
    fn sub_assign(&mut self, o: Vec3) {
        *self = *self - o;
    }
}

/// A general 3×3 matrix, row-major: `m[i][j]` is row `i`, column `j`. A
/// lattice `H` holds its lattice vectors as *columns*.
#[derive(Debug, Clone, Copy, PartialEq, Default, Encode, Decode, Serialize, Deserialize)]
pub struct Mat3 {
    /// Rows.
    pub m: [[f64; 3]; 3],
}

impl Mat3 {
    /// The zero matrix.
    pub const ZERO: Mat3 = Mat3 { m: [[0.0; 3]; 3] };
    /// The identity.
    pub const IDENTITY: Mat3 = Mat3::diag(1.0, 1.0, 1.0);

    /// From rows.
    pub const fn new(m: [[f64; 3]; 3]) -> Mat3 {
        Mat3 { m }
    }
    /// A diagonal matrix.
    pub const fn diag(x: f64, y: f64, z: f64) -> Mat3 {
        Mat3 {
            m: [[x, 0.0, 0.0], [0.0, y, 0.0], [0.0, 0.0, z]],
        }
    }
    /// From three columns.
    pub const fn from_columns(a: Vec3, b: Vec3, c: Vec3) -> Mat3 {
        Mat3 {
            m: [[a.x, b.x, c.x], [a.y, b.y, c.y], [a.z, b.z, c.z]],
        }
    }
    /// Column `j` (0, 1 or 2).
    pub fn column(&self, j: usize) -> Vec3 {
        Vec3::new(self.m[0][j], self.m[1][j], self.m[2][j])
    }
    /// Row `i` as a vector.
    fn row(&self, i: usize) -> Vec3 {
        Vec3::new(self.m[i][0], self.m[i][1], self.m[i][2])
    }
    /// Determinant.
    pub fn det(&self) -> f64 {
        self.column(0).dot(self.column(1).cross(self.column(2)))
    }
    /// Inverse, or `None` for a singular or non-finite matrix.
    pub fn inverse(&self) -> Option<Mat3> {
        let d = self.det();
        if d == 0.0 || !d.is_finite() {
            return None;
        }
        // The rows of the inverse are the cross products of the columns.
        let (a, b, c) = (self.column(0), self.column(1), self.column(2));
        let k = 1.0 / d;
        let (r0, r1, r2) = (b.cross(c) * k, c.cross(a) * k, a.cross(b) * k);
        Some(Mat3::new([
            [r0.x, r0.y, r0.z],
            [r1.x, r1.y, r1.z],
            [r2.x, r2.y, r2.z],
        ]))
    }
    /// Transpose.
    pub fn transpose(&self) -> Mat3 {
        Mat3::from_columns(self.row(0), self.row(1), self.row(2))
    }
    /// Matrix–vector product.
    #[inline(always)]
    pub fn apply(&self, v: Vec3) -> Vec3 {
        Vec3::new(self.row(0).dot(v), self.row(1).dot(v), self.row(2).dot(v))
    }
    /// `self · (i, j, k)` for an integer lattice offset.
    #[inline(always)]
    pub fn apply_image(&self, c: [i32; 3]) -> Vec3 {
        self.apply(Vec3::new(c[0] as f64, c[1] as f64, c[2] as f64))
    }
    /// Matrix product `self · o`.
    pub fn mul_mat(&self, o: &Mat3) -> Mat3 {
        let mut m = [[0.0; 3]; 3];
        for (i, row) in m.iter_mut().enumerate() {
            for (j, x) in row.iter_mut().enumerate() {
                *x = self.row(i).dot(o.column(j));
            }
        }
        Mat3 { m }
    }
    /// Frobenius norm.
    pub fn norm(&self) -> f64 {
        self.m.iter().flatten().map(|x| x * x).sum::<f64>().sqrt()
    }
    /// Trace.
    pub fn trace(&self) -> f64 {
        self.m[0][0] + self.m[1][1] + self.m[2][2]
    }
    /// True when every entry is finite.
    pub fn is_finite(&self) -> bool {
        self.m.iter().flatten().all(|x| x.is_finite())
    }
    /// The entrywise combination of two matrices.
    fn zip(self, o: Mat3, f: impl Fn(f64, f64) -> f64) -> Mat3 {
        let mut m = self.m;
        for (row, orow) in m.iter_mut().zip(o.m) {
            for (x, y) in row.iter_mut().zip(orow) {
                *x = f(*x, y);
            }
        }
        Mat3 { m }
    }
}

impl Vec3 {
    /// Outer product `self ⊗ o`.
    pub fn outer(self, o: Vec3) -> Mat3 {
        Mat3::from_columns(self * o.x, self * o.y, self * o.z)
    }
}

impl Add for Mat3 {
    type Output = Mat3;
    fn add(self, o: Mat3) -> Mat3 {
        self.zip(o, |a, b| a + b)
    }
}
impl Sub for Mat3 {
    type Output = Mat3;
    fn sub(self, o: Mat3) -> Mat3 {
        self.zip(o, |a, b| a - b)
    }
}
impl Mul<f64> for Mat3 {
    type Output = Mat3;
    fn mul(self, k: f64) -> Mat3 {
        self.zip(self, |a, _| a * k)
    }
}
impl AddAssign for Mat3 {
    fn add_assign(&mut self, o: Mat3) {
        *self = *self + o;
    }
}
