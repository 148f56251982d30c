//! The dimension of space, as the engine sees it.
//!
//! The step, the neighbour list, the periodic lattice and the checkpoints
//! are written once, over a type parameter `D: Dim`. What differs between
//! discs in the plane and spheres in space sits here, in two small
//! implementations: [`Two`] (vectors [`Vec2`], a scalar spin about `z`, a
//! scalar tangential spring, a rotation angle) and [`Three`] (vectors
//! [`Vec3`], a spin vector, a spring vector in the tangent plane, no
//! orientation: a sphere's orientation enters no force). Both are
//! monomorphised: the hot loop of a 2D run is the 2D loop, with no
//! dispatch per contact and nothing of the third dimension in it.

use crate::geom::{Mat2, Vec2};
use crate::geom3::{Mat3, Vec3};
use crate::law::{ContactLaw, PairMotion, SphereMotion};
use bincode::{Decode, Encode};
use std::fmt::Debug;
use std::hash::Hash;
use std::ops::{Add, AddAssign, Mul, Neg, Sub, SubAssign};

/// What the engine does with a vector quantity: a position, velocity or
/// force ([`Vec2`], [`Vec3`]), and a spin, torque or tangential spring (a
/// scalar `f64` in the plane, a [`Vec3`] in space).
pub trait Vector:
    Copy
    + Debug
    + Default
    + PartialEq
    + Send
    + Sync
    + 'static
    + Add<Output = Self>
    + Sub<Output = Self>
    + Neg<Output = Self>
    + Mul<f64, Output = Self>
    + AddAssign
    + SubAssign
    + Encode
    + Decode<()>
{
    /// Zero.
    const ZERO: Self;
    /// Squared length.
    fn norm2(self) -> f64;
    /// Length (the absolute value of a scalar).
    fn norm(self) -> f64;
    /// True when every component is finite.
    fn is_finite(self) -> bool;
    /// The sum of the components, `x + y (+ z)`: the step's check for a
    /// non-finite value.
    fn sum(self) -> f64;
    /// `f` applied component by component to `self` and `o`.
    fn map2(self, o: Self, f: impl Fn(f64, f64) -> f64) -> Self;
    /// The kinetic energy `½·m·|v|²` of this velocity or spin `v`, for the
    /// mass or moment of inertia `m`.
    fn kinetic(self, m: f64) -> f64;
}

impl Vector for f64 {
    const ZERO: f64 = 0.0;
    #[inline(always)]
    fn norm2(self) -> f64 {
        self * self
    }
    #[inline(always)]
    fn norm(self) -> f64 {
        self.abs()
    }
    #[inline(always)]
    fn is_finite(self) -> bool {
        f64::is_finite(self)
    }
    #[inline(always)]
    fn sum(self) -> f64 {
        self
    }
    #[inline(always)]
    fn map2(self, o: f64, f: impl Fn(f64, f64) -> f64) -> f64 {
        f(self, o)
    }
    #[inline(always)]
    fn kinetic(self, m: f64) -> f64 {
        0.5 * m * self * self
    }
}

impl Vector for Vec2 {
    const ZERO: Vec2 = Vec2::ZERO;
    #[inline(always)]
    fn norm2(self) -> f64 {
        Vec2::norm2(self)
    }
    #[inline(always)]
    fn norm(self) -> f64 {
        Vec2::norm(self)
    }
    #[inline(always)]
    fn is_finite(self) -> bool {
        Vec2::is_finite(self)
    }
    #[inline(always)]
    fn sum(self) -> f64 {
        self.x + self.y
    }
    #[inline(always)]
    fn map2(self, o: Vec2, f: impl Fn(f64, f64) -> f64) -> Vec2 {
        Vec2::new(f(self.x, o.x), f(self.y, o.y))
    }
    #[inline(always)]
    fn kinetic(self, m: f64) -> f64 {
        0.5 * m * Vec2::norm2(self)
    }
}

impl Vector for Vec3 {
    const ZERO: Vec3 = Vec3::ZERO;
    #[inline(always)]
    fn norm2(self) -> f64 {
        Vec3::norm2(self)
    }
    #[inline(always)]
    fn norm(self) -> f64 {
        Vec3::norm(self)
    }
    #[inline(always)]
    fn is_finite(self) -> bool {
        Vec3::is_finite(self)
    }
    #[inline(always)]
    fn sum(self) -> f64 {
        self.x + self.y + self.z
    }
    #[inline(always)]
    fn map2(self, o: Vec3, f: impl Fn(f64, f64) -> f64) -> Vec3 {
        Vec3::new(f(self.x, o.x), f(self.y, o.y), f(self.z, o.z))
    }
    #[inline(always)]
    fn kinetic(self, m: f64) -> f64 {
        0.5 * m * Vec3::norm2(self)
    }
}

/// What the engine does with a square matrix of the dimension: a lattice
/// `H`, a velocity gradient `L`, a contact moment.
pub trait Matrix:
    Copy
    + Debug
    + Default
    + PartialEq
    + Send
    + Sync
    + 'static
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<f64, Output = Self>
    + AddAssign
    + Encode
    + Decode<()>
{
    /// The vectors it maps.
    type Vec: Vector;
    /// Zero.
    const ZERO: Self;
    /// The identity.
    const IDENTITY: Self;
    /// Matrix–vector product.
    fn apply(&self, v: Self::Vec) -> Self::Vec;
    /// Matrix product `self · o`.
    fn mul_mat(&self, o: &Self) -> Self;
    /// Inverse, or `None` for a singular or non-finite matrix.
    fn inverse(&self) -> Option<Self>;
    /// Determinant.
    fn det(&self) -> f64;
    /// Frobenius norm.
    fn norm(&self) -> f64;
    /// True when every entry is finite.
    fn is_finite(&self) -> bool;
    /// The outer product `a ⊗ b`.
    fn outer(a: Self::Vec, b: Self::Vec) -> Self;
    /// A diagonal matrix of the components of `d`.
    fn diag(d: Self::Vec) -> Self;
    /// The perpendicular heights of the cell spanned by the columns, one
    /// per reduced axis; the axes the dimension lacks are infinitely high.
    fn heights(&self) -> [f64; 3];
}

impl Matrix for Mat2 {
    type Vec = Vec2;
    const ZERO: Mat2 = Mat2::ZERO;
    const IDENTITY: Mat2 = Mat2::IDENTITY;
    #[inline(always)]
    fn apply(&self, v: Vec2) -> Vec2 {
        Mat2::apply(self, v)
    }
    fn mul_mat(&self, o: &Mat2) -> Mat2 {
        Mat2::mul_mat(self, o)
    }
    fn inverse(&self) -> Option<Mat2> {
        Mat2::inverse(self)
    }
    fn det(&self) -> f64 {
        Mat2::det(self)
    }
    fn norm(&self) -> f64 {
        Mat2::norm(self)
    }
    fn is_finite(&self) -> bool {
        Mat2::is_finite(self)
    }
    #[inline(always)]
    fn outer(a: Vec2, b: Vec2) -> Mat2 {
        a.outer(b)
    }
    fn diag(d: Vec2) -> Mat2 {
        Mat2::diag(d.x, d.y)
    }
    fn heights(&self) -> [f64; 3] {
        let area = self.det().abs();
        [
            area / self.column(1).norm(),
            area / self.column(0).norm(),
            f64::INFINITY,
        ]
    }
}

impl Matrix for Mat3 {
    type Vec = Vec3;
    const ZERO: Mat3 = Mat3::ZERO;
    const IDENTITY: Mat3 = Mat3::IDENTITY;
    #[inline(always)]
    fn apply(&self, v: Vec3) -> Vec3 {
        Mat3::apply(self, v)
    }
    fn mul_mat(&self, o: &Mat3) -> Mat3 {
        Mat3::mul_mat(self, o)
    }
    fn inverse(&self) -> Option<Mat3> {
        Mat3::inverse(self)
    }
    fn det(&self) -> f64 {
        Mat3::det(self)
    }
    fn norm(&self) -> f64 {
        Mat3::norm(self)
    }
    fn is_finite(&self) -> bool {
        Mat3::is_finite(self)
    }
    #[inline(always)]
    fn outer(a: Vec3, b: Vec3) -> Mat3 {
        a.outer(b)
    }
    fn diag(d: Vec3) -> Mat3 {
        Mat3::diag(d.x, d.y, d.z)
    }
    fn heights(&self) -> [f64; 3] {
        let volume = self.det().abs();
        let (a, b, c) = (self.column(0), self.column(1), self.column(2));
        [
            volume / b.cross(c).norm(),
            volume / c.cross(a).norm(),
            volume / a.cross(b).norm(),
        ]
    }
}

/// One pair in contact after the law of its dimension, in the terms the
/// step needs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Contact<D: Dim> {
    /// The force of `a` on `b`.
    pub force: D::Vec,
    /// Normal force `f_n = k_n·δ ≥ 0`.
    pub f_n: f64,
    /// The tangential spring after the step, carried to the next.
    pub spring: D::Spring,
    /// The torque of the contact on `a` is `−twist_a`: in the plane
    /// `arm_a·f_t`, in space `arm_a·(n × f_t)` (the tangential force at
    /// the contact point, its lever arm `arm_a·n`). Kept with this sign, the
    /// step subtracts it as the disc law always has.
    pub twist_a: D::Spin,
    /// The torque of the contact on `b` is `−twist_b` (the lever arm of `b`
    /// points back along the normal, its force is opposite: the same sign).
    pub twist_b: D::Spin,
    /// Normal stiffness.
    pub k_n: f64,
    /// Tangential stiffness.
    pub k_t: f64,
}

/// A dimension of space: the types and the few formulas in which discs and
/// spheres differ. Implemented by [`Two`] and [`Three`] only.
pub trait Dim: Copy + Debug + Default + PartialEq + Eq + Send + Sync + 'static {
    /// 2 or 3.
    const N: usize;
    /// Positions, velocities and forces.
    type Vec: Vector;
    /// Lattices, velocity gradients and contact moments.
    type Mat: Matrix<Vec = Self::Vec>;
    /// Spins and torques: a scalar about `z` in the plane, a vector in space.
    type Spin: Vector;
    /// The tangential spring of a pair: its force along the tangent in the
    /// plane, a vector of the tangent plane in space.
    type Spring: Vector;
    /// The orientation of a particle: its angle in the plane; nothing in
    /// space, where it enters no force.
    type Angle: Copy + Debug + Default + PartialEq + Send + Sync + 'static + Encode + Decode<()>;
    /// The integer lattice offset of a pair's second particle.
    type Image: Copy
        + Debug
        + Default
        + PartialEq
        + Eq
        + Ord
        + Hash
        + Send
        + Sync
        + 'static
        + Encode
        + Decode<()>;
    /// What the tangential update of a pair reads.
    type Motion;

    /// Mass of a particle of radius `r` and density `density`.
    fn mass(density: f64, r: f64) -> f64;
    /// Moment of inertia of a particle of mass `m` and radius `r`.
    fn inertia(m: f64, r: f64) -> f64;
    /// Area or volume of a particle of radius `r`.
    fn measure(r: f64) -> f64;
    /// The side of a square (cube) of area (volume) `x`.
    fn root(x: f64) -> f64;
    /// Turn `angle` by `spin` over `dt`.
    fn turn(angle: &mut Self::Angle, spin: Self::Spin, dt: f64);
    /// True when `angle` is finite.
    fn angle_is_finite(angle: Self::Angle) -> bool;
    /// The motion of a pair from its relative velocity and the two spins.
    fn motion(vrel: Self::Vec, spin_a: Self::Spin, spin_b: Self::Spin) -> Self::Motion;
    /// The contact law of a pair over one step (`None` when open):
    /// [`ContactLaw::disc_disc`] or [`ContactLaw::sphere_sphere`].
    fn contact(
        law: &ContactLaw,
        ra: f64,
        rb: f64,
        branch: Self::Vec,
        spring: Self::Spring,
        dt: f64,
        motion: impl FnOnce() -> Self::Motion,
    ) -> Option<Contact<Self>>;
    /// The force of `a` on `b` from the unit normal `n`, the normal force
    /// and the spring.
    fn contact_force(n: Self::Vec, f_n: f64, spring: Self::Spring) -> Self::Vec;
    /// The vector's components, padded with zeros to three.
    fn components(v: Self::Vec) -> [f64; 3];
    /// The vector of the first `N` of `c`.
    fn from_components(c: [f64; 3]) -> Self::Vec;
    /// The offset of the first `N` of `c`.
    fn image(c: [i32; 3]) -> Self::Image;
    /// `h·c` for an integer lattice offset `c`.
    fn shift(h: &Self::Mat, c: Self::Image) -> Self::Vec;
    /// The largest number of neighbour-grid bins along an axis for `n`
    /// particles: about four particles' worth of bins per particle.
    fn max_bins(n: usize) -> f64;
}

/// Discs in the plane.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Two;

/// Spheres in space.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Three;

impl Dim for Two {
    const N: usize = 2;
    type Vec = Vec2;
    type Mat = Mat2;
    type Spin = f64;
    type Spring = f64;
    type Angle = f64;
    type Image = [i32; 2];
    type Motion = PairMotion;

    fn mass(density: f64, r: f64) -> f64 {
        density * std::f64::consts::PI * r * r
    }
    fn inertia(m: f64, r: f64) -> f64 {
        0.5 * m * r * r
    }
    fn measure(r: f64) -> f64 {
        std::f64::consts::PI * r * r
    }
    fn root(x: f64) -> f64 {
        x.sqrt()
    }
    #[inline(always)]
    fn turn(angle: &mut f64, spin: f64, dt: f64) {
        *angle += spin * dt;
    }
    fn angle_is_finite(angle: f64) -> bool {
        angle.is_finite()
    }
    #[inline(always)]
    fn motion(vrel: Vec2, spin_a: f64, spin_b: f64) -> PairMotion {
        PairMotion {
            vrel,
            spin_a,
            spin_b,
        }
    }
    #[inline(always)]
    fn contact(
        law: &ContactLaw,
        ra: f64,
        rb: f64,
        branch: Vec2,
        spring: f64,
        dt: f64,
        motion: impl FnOnce() -> PairMotion,
    ) -> Option<Contact<Two>> {
        let c = law.disc_disc(ra, rb, branch, spring, dt, motion)?;
        // The moment of the tangential force about each centre has the
        // same sign for both discs: −arm·f_t.
        Some(Contact {
            force: c.force(),
            f_n: c.f_n,
            spring: c.f_t,
            twist_a: c.arm_a * c.f_t,
            twist_b: c.arm_b * c.f_t,
            k_n: c.k_n,
            k_t: c.k_t,
        })
    }
    fn contact_force(n: Vec2, f_n: f64, spring: f64) -> Vec2 {
        n * f_n + n.perp() * spring
    }
    #[inline(always)]
    fn components(v: Vec2) -> [f64; 3] {
        [v.x, v.y, 0.0]
    }
    #[inline(always)]
    fn from_components(c: [f64; 3]) -> Vec2 {
        Vec2::new(c[0], c[1])
    }
    #[inline(always)]
    fn image(c: [i32; 3]) -> [i32; 2] {
        [c[0], c[1]]
    }
    #[inline(always)]
    fn shift(h: &Mat2, c: [i32; 2]) -> Vec2 {
        h.apply_image(c)
    }
    fn max_bins(n: usize) -> f64 {
        ((4 * n.max(1)) as f64).sqrt().ceil().max(1.0)
    }
}

impl Dim for Three {
    const N: usize = 3;
    type Vec = Vec3;
    type Mat = Mat3;
    type Spin = Vec3;
    type Spring = Vec3;
    type Angle = ();
    type Image = [i32; 3];
    type Motion = SphereMotion;

    fn mass(density: f64, r: f64) -> f64 {
        density * Three::measure(r)
    }
    fn inertia(m: f64, r: f64) -> f64 {
        0.4 * m * r * r
    }
    fn measure(r: f64) -> f64 {
        4.0 / 3.0 * std::f64::consts::PI * r * r * r
    }
    fn root(x: f64) -> f64 {
        x.cbrt()
    }
    #[inline(always)]
    fn turn(_: &mut (), _: Vec3, _: f64) {}
    fn angle_is_finite(_: ()) -> bool {
        true
    }
    #[inline(always)]
    fn motion(vrel: Vec3, spin_a: Vec3, spin_b: Vec3) -> SphereMotion {
        SphereMotion {
            vrel,
            spin_a,
            spin_b,
        }
    }
    #[inline(always)]
    fn contact(
        law: &ContactLaw,
        ra: f64,
        rb: f64,
        branch: Vec3,
        spring: Vec3,
        dt: f64,
        motion: impl FnOnce() -> SphereMotion,
    ) -> Option<Contact<Three>> {
        let c = law.sphere_sphere(ra, rb, branch, spring, dt, motion)?;
        let (twist_a, twist_b) = c.twists();
        Some(Contact {
            force: c.force(),
            f_n: c.f_n,
            spring: c.f_t,
            twist_a,
            twist_b,
            k_n: c.k_n,
            k_t: c.k_t,
        })
    }
    fn contact_force(n: Vec3, f_n: f64, spring: Vec3) -> Vec3 {
        n * f_n + spring
    }
    #[inline(always)]
    fn components(v: Vec3) -> [f64; 3] {
        [v.x, v.y, v.z]
    }
    #[inline(always)]
    fn from_components(c: [f64; 3]) -> Vec3 {
        Vec3::new(c[0], c[1], c[2])
    }
    #[inline(always)]
    fn image(c: [i32; 3]) -> [i32; 3] {
        c
    }
    #[inline(always)]
    fn shift(h: &Mat3, c: [i32; 3]) -> Vec3 {
        h.apply_image(c)
    }
    fn max_bins(n: usize) -> f64 {
        ((4 * n.max(1)) as f64).cbrt().ceil().max(1.0)
    }
}
