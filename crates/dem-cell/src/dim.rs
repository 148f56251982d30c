//! What the cell needs of its dimension beyond the engine's
//! ([`dem_core::Dim`]): the symmetric tensor of its stress and strain
//! ([`Sym2`] with three components, [`Sym3`] with six), the Love–Weber
//! stress, the velocity gradient of a strain rate, the affine stiffness of
//! a contact and the fabric. The cell, the servo, the stages and the
//! checkpoints are written once over it; `K` is the number of independent
//! components (3 in the plane, 6 in space), the size of the servo's system.

use dem_core::{Dim, Mat2, Mat3, Three, Two, Vec2, Vec3};
use nalgebra::{SMatrix, SVector};
use plasticity::{Mandel, Mandel6, SQRT_2, Sym2, Sym3};

/// A symmetric tensor of the dimension, by its `K` independent components.
pub trait Tensor<const K: usize>: Copy + std::fmt::Debug + PartialEq + Default {
    /// How many of the components are normal ones (they come first).
    const NORMALS: usize;
    /// The tensor components, normal ones first: `xx, yy, xy` in the plane,
    /// `xx, yy, zz, yz, xz, xy` in space (the order of the servo's
    /// controls and of the Mandel vector).
    fn components(&self) -> [f64; K];
    /// The tensor of its components.
    fn from_components(c: [f64; K]) -> Self;
    /// Its Mandel vector (`A:B` is the dot product).
    fn to_mandel(&self) -> SVector<f64, K>;
    /// The tensor of a Mandel vector.
    fn from_mandel(v: &SVector<f64, K>) -> Self;
    /// Mean pressure `p = −tr/N`.
    fn pressure(&self) -> f64;
    /// The Frobenius norm.
    fn norm(&self) -> f64;
    /// The deviatoric invariant `q` (in the plane `sqrt(s:s/2)`, in space
    /// `sqrt(3/2·s:s)`).
    fn q(&self) -> f64;
    /// `η = q/p`, `None` where `p ≤ 0`.
    fn eta(&self) -> Option<f64>;
    /// `c·δ`.
    fn isotropic(c: f64) -> Self;
    /// The sum of the normal components other than component `i`.
    fn other_normals(&self, i: usize) -> f64;
    /// `a⁻¹·b` by LU decomposition, `None` for a singular `a`.
    fn solve(a: Stiffness<K>, b: &SVector<f64, K>) -> Option<SVector<f64, K>>;
}

impl Tensor<3> for Sym2 {
    const NORMALS: usize = 2;
    fn components(&self) -> [f64; 3] {
        [self.xx, self.yy, self.xy]
    }
    fn from_components(c: [f64; 3]) -> Sym2 {
        Sym2::new(c[0], c[1], c[2])
    }
    fn to_mandel(&self) -> SVector<f64, 3> {
        self.mandel().into()
    }
    fn from_mandel(v: &SVector<f64, 3>) -> Sym2 {
        Sym2::from_mandel(Mandel::from(*v))
    }
    fn pressure(&self) -> f64 {
        Sym2::pressure(self)
    }
    fn norm(&self) -> f64 {
        Sym2::norm(self)
    }
    fn q(&self) -> f64 {
        Sym2::q(self)
    }
    fn eta(&self) -> Option<f64> {
        Sym2::eta(self)
    }
    fn isotropic(c: f64) -> Sym2 {
        Sym2::isotropic(c)
    }
    fn other_normals(&self, i: usize) -> f64 {
        if i == 0 { self.yy } else { self.xx }
    }
    fn solve(a: Stiffness<3>, b: &SVector<f64, 3>) -> Option<SVector<f64, 3>> {
        a.lu().solve(b)
    }
}

impl Tensor<6> for Sym3 {
    const NORMALS: usize = 3;
    fn components(&self) -> [f64; 6] {
        [self.xx, self.yy, self.zz, self.yz, self.xz, self.xy]
    }
    fn from_components(c: [f64; 6]) -> Sym3 {
        Sym3::new(c[0], c[1], c[2], c[3], c[4], c[5])
    }
    fn to_mandel(&self) -> SVector<f64, 6> {
        SVector::from(self.mandel().0)
    }
    fn from_mandel(v: &SVector<f64, 6>) -> Sym3 {
        Sym3::from_mandel(Mandel6((*v).into()))
    }
    fn pressure(&self) -> f64 {
        Sym3::pressure(self)
    }
    fn norm(&self) -> f64 {
        Sym3::norm(self)
    }
    fn q(&self) -> f64 {
        Sym3::q(self)
    }
    fn eta(&self) -> Option<f64> {
        Sym3::eta(self)
    }
    fn isotropic(c: f64) -> Sym3 {
        Sym3::isotropic(c)
    }
    fn other_normals(&self, i: usize) -> f64 {
        let n = [self.xx, self.yy, self.zz];
        (0..3).filter(|&j| j != i).map(|j| n[j]).sum()
    }
    fn solve(a: Stiffness<6>, b: &SVector<f64, 6>) -> Option<SVector<f64, 6>> {
        a.lu().solve(b)
    }
}

/// A dimension of the periodic cell: the plane (`Two`, `K = 3`) or space
/// (`Three`, `K = 6`).
pub trait CellDim<const K: usize>: Dim {
    /// Stress and strain.
    type Sym: Tensor<K>;
    /// The checkpoint kind of an assembly in this dimension.
    const KIND: &'static str;
    /// The symmetric part of a matrix and its skew part's size
    /// `|A − Aᵀ|/2` (in the plane `|A12 − A21|/2`).
    fn split(a: &Self::Mat) -> (Self::Sym, f64);
    /// The velocity gradient of a symmetric strain rate (no spin).
    fn velocity_gradient(d: &Self::Sym) -> Self::Mat;
    /// `sym(F) − I`: the small strain of a deformation gradient `F`.
    fn strain(f: &Self::Mat) -> Self::Sym;
    /// The Mandel vectors of `n⊗n` and of `sym(t⊗n)` for unit tangents `t`
    /// spanning the contact plane of the unit normal `n` (one in the plane,
    /// two in space): the affine stiffness of a contact is
    /// `|l|²·(k_n·N⊗N + k_t·Σ T⊗T)`.
    fn contact_modes(n: Self::Vec) -> (SVector<f64, K>, Vec<SVector<f64, K>>);
    /// `n⊗n` of a unit normal, as the dimension's tensor.
    fn dyad(n: Self::Vec) -> Self::Sym;
    /// The shape of a fabric tensor `Φ`: its anisotropy, the direction of
    /// its major axis in the plane, its principal values in space.
    fn fabric_shape(phi: &Self::Sym) -> FabricShape;
}

/// What [`CellDim::fabric_shape`] gives.
#[derive(Debug, Clone, PartialEq)]
pub struct FabricShape {
    /// In the plane `a = 2(Φ1 − Φ2)`; in space `a = sqrt(3/2·a':a')` of
    /// `a' = 15/2·dev Φ` (both the amplitude `a` of a contact density
    /// `1 + a·cos 2θ`, or `1 + 15/2·dev Φ:n⊗n` with `a` the triaxial one).
    pub anisotropy: f64,
    /// The major principal axis from x (rad), in the plane.
    pub angle: Option<f64>,
    /// The principal values, largest first, in space.
    pub principal: Option<[f64; 3]>,
}

impl CellDim<3> for Two {
    type Sym = Sym2;
    const KIND: &'static str = "noncoax/assembly";
    fn split(s: &Mat2) -> (Sym2, f64) {
        (
            Sym2::new(s.xx, s.yy, 0.5 * (s.xy + s.yx)),
            0.5 * (s.xy - s.yx).abs(),
        )
    }
    fn velocity_gradient(d: &Sym2) -> Mat2 {
        Mat2::new(d.xx, d.xy, d.xy, d.yy)
    }
    fn strain(f: &Mat2) -> Sym2 {
        Sym2::new(f.xx - 1.0, f.yy - 1.0, 0.5 * (f.xy + f.yx))
    }
    fn contact_modes(n: Vec2) -> (SVector<f64, 3>, Vec<SVector<f64, 3>>) {
        let t = n.perp();
        let nv = SVector::<f64, 3>::new(n.x * n.x, n.y * n.y, SQRT_2 * n.x * n.y);
        let tv =
            SVector::<f64, 3>::new(t.x * n.x, t.y * n.y, SQRT_2 * 0.5 * (t.x * n.y + t.y * n.x));
        (nv, vec![tv])
    }
    fn dyad(n: Vec2) -> Sym2 {
        Sym2::new(n.x * n.x, n.y * n.y, n.x * n.y)
    }
    fn fabric_shape(phi: &Sym2) -> FabricShape {
        let (f1, f2) = phi.principal_values();
        FabricShape {
            anisotropy: 2.0 * (f1 - f2),
            angle: Some(phi.principal_angle()),
            principal: None,
        }
    }
}

impl CellDim<6> for Three {
    type Sym = Sym3;
    const KIND: &'static str = "noncoax/assembly3d";
    fn split(s: &Mat3) -> (Sym3, f64) {
        let m = &s.m;
        let skew = [m[1][2] - m[2][1], m[0][2] - m[2][0], m[0][1] - m[1][0]];
        let size = 0.5 * skew.iter().map(|x| x * x).sum::<f64>().sqrt();
        (Sym3::sym_of_rows(m), size)
    }
    fn velocity_gradient(d: &Sym3) -> Mat3 {
        Mat3::new(d.to_rows())
    }
    fn strain(f: &Mat3) -> Sym3 {
        let s = Sym3::sym_of_rows(&f.m);
        Sym3::new(s.xx - 1.0, s.yy - 1.0, s.zz - 1.0, s.yz, s.xz, s.xy)
    }
    fn contact_modes(n: Vec3) -> (SVector<f64, 6>, Vec<SVector<f64, 6>>) {
        // Two unit tangents: the axis least aligned with n, made
        // orthogonal to it, and n × t1.
        let a = [n.x.abs(), n.y.abs(), n.z.abs()];
        let axis = if a[0] <= a[1] && a[0] <= a[2] {
            Vec3::new(1.0, 0.0, 0.0)
        } else if a[1] <= a[2] {
            Vec3::new(0.0, 1.0, 0.0)
        } else {
            Vec3::new(0.0, 0.0, 1.0)
        };
        let t1 = axis - n * axis.dot(n);
        let t1 = t1 * (1.0 / t1.norm());
        let t2 = n.cross(t1);
        let arr = |v: Vec3| [v.x, v.y, v.z];
        let mode = |t: Vec3| SVector::from(Sym3::sym_outer(arr(t), arr(n)).mandel().0);
        (mode(n), vec![mode(t1), mode(t2)])
    }
    fn dyad(n: Vec3) -> Sym3 {
        Sym3::sym_outer([n.x, n.y, n.z], [n.x, n.y, n.z])
    }
    fn fabric_shape(phi: &Sym3) -> FabricShape {
        let m = nalgebra::Matrix3::from_fn(|i, j| phi.to_rows()[i][j]);
        let mut values: Vec<f64> = m.symmetric_eigenvalues().iter().copied().collect();
        values.sort_by(|a, b| b.total_cmp(a));
        let dev = phi.deviator();
        FabricShape {
            anisotropy: 7.5 * (1.5 * dev.ddot(&dev)).sqrt(),
            angle: None,
            principal: Some([values[0], values[1], values[2]]),
        }
    }
}

/// The stiffness of the servo's system, `K×K`.
pub type Stiffness<const K: usize> = SMatrix<f64, K, K>;
