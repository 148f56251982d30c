//! The coaxial / non-coaxial split of a tensor in three dimensions, on the
//! principal frame of a stress.
//!
//! For a stress with principal directions `n1, n2, n3`, ordered by their
//! principal values in compression magnitudes `σ1 ≥ σ2 ≥ σ3`, the tensors
//! coaxial with it span the three projections `nᵢ⊗nᵢ`; the split uses the
//! orthonormal basis of that subspace
//!
//! - `d̂ = δ/√3` (isotropic),
//! - `ŝ = s/|s|` (the deviator's direction),
//! - `ŵ = d̂ × ŝ` in the coordinates `(n1⊗n1, n2⊗n2, n3⊗n3)`: the Lode
//!   direction, orthogonal to both, along which the Lode parameter
//!   `b = (σ2 − σ3)/(σ1 − σ3)` grows at constant `p` and `q` to first order
//!   where `b = 1/2`.
//!
//! The non-coaxial tensors span the three shears of the principal planes,
//! `q̂₂₃ = √2·sym(n2⊗n3)`, `q̂₁₃ = √2·sym(n1⊗n3)`, `q̂₁₂ = √2·sym(n1⊗n2)`: an
//! increment along them turns the principal axes. The six directions are
//! orthonormal under `A:B`, so a tensor is the sum of its coaxial part
//! `A_p` and its non-coaxial part `A_q`, the two orthogonal, `A_p` commuting
//! with `σ` and `A_q:σ = 0`.
//!
//! **Coinciding principal values.** Where two principal values coincide
//! (`b = 0`: `σ2 = σ3`, the axisymmetric compression of the laboratory;
//! `b = 1`: `σ1 = σ2`), the principal directions in their plane are not
//! unique, and neither is the split of the plane's tensors between
//! `nᵢ⊗nᵢ` and the plane's shear. The split that stays unique is the
//! tensors' that commute with `σ`: there the shear of the coinciding plane
//! is coaxial (it turns axes the stress does not distinguish), and the
//! non-coaxial part has two dimensions, not three. [`StressBasis3`] says
//! which plane coincides ([`StressBasis3::coincident`]) and splits that way;
//! its components along the coinciding plane's `nᵢ⊗nᵢ` and shear still
//! depend on an arbitrary choice of directions in the plane, so a fit of a
//! rule to them must use the symmetry of the state (one modulus for the two
//! remaining planes) or a state with `0 < b < 1`.
//!
//! The signs of the principal directions are fixed so that the same stress
//! gives the same basis: the largest component of `n1` and of `n2` is
//! positive (the first of equal ones), and `n3 = n1 × n2`. Components along
//! the shears change sign with the directions; the parts do not.

use crate::basis::{BasisError, ISOTROPY_THRESHOLD};
use crate::tensor3::{Mandel6, Sym3};

/// Below this ratio `(σᵢ − σⱼ)/(σ1 − σ3)` two principal values are taken to
/// coincide ([`StressBasis3::coincident`]). The principal directions of a
/// pair of values `g` apart are known to about `ε_mach·|σ|/g`; at `1e-6` of
/// the largest difference they are still known to a few `1e-10` rad for a
/// stress whose `q` is not far below its `p`.
pub const COINCIDENCE_THRESHOLD: f64 = 1e-6;

/// A principal plane: the pair of principal directions it holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Plane {
    /// `n2, n3`.
    P23,
    /// `n1, n3`.
    P13,
    /// `n1, n2`.
    P12,
}

impl Plane {
    /// The three planes, in the order of [`Components3`]' shears.
    pub const ALL: [Plane; 3] = [Plane::P23, Plane::P13, Plane::P12];

    /// The indices `(i, j)` of its directions, 0-based.
    pub const fn pair(self) -> (usize, usize) {
        match self {
            Plane::P23 => (1, 2),
            Plane::P13 => (0, 2),
            Plane::P12 => (0, 1),
        }
    }
}

/// Components of a tensor on a [`StressBasis3`]: three coaxial
/// (`A:d̂, A:ŝ, A:ŵ`) and three non-coaxial (`A:q̂₂₃, A:q̂₁₃, A:q̂₁₂`).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Components3 {
    /// Along `d̂`.
    pub d: f64,
    /// Along `ŝ`.
    pub s: f64,
    /// Along `ŵ`.
    pub w: f64,
    /// Along the shears of the principal planes `(2,3), (1,3), (1,2)`.
    pub q: [f64; 3],
}

/// The principal frame of a stress and the split of tensors on it (the
/// module's documentation gives the definitions).
///
/// ```
/// use plasticity::{Plane, StressBasis3, Sym3};
/// // σ1 = 3 along z, σ2 = 2 along x, σ3 = 1 along y (compression), b = 1/2.
/// let sigma = Sym3::new(-2.0, -1.0, -3.0, 0.0, 0.0, 0.0);
/// let basis = StressBasis3::of(&sigma)?;
/// assert!((basis.b - 0.5).abs() < 1e-15);
/// assert_eq!(basis.coincident, None);
/// let a = Sym3::new(0.1, -0.2, 0.3, 0.04, 0.05, 0.06);
/// let (a_p, a_q) = basis.split(&a);
/// assert!((a_p + a_q - a).norm() < 1e-15);
/// assert!(a_q.ddot(&sigma).abs() < 1e-15);
/// // The xy shear turns the plane of n2 (x) and n3 (y).
/// let c = basis.components(&Sym3::new(0.0, 0.0, 0.0, 0.0, 0.0, 1.0));
/// assert!((c.q[0].abs() - 2f64.sqrt()).abs() < 1e-15);
/// // Axisymmetric compression: the plane of σ2 = σ3 is coaxial.
/// let axi = StressBasis3::of(&Sym3::new(-1.0, -1.0, -3.0, 0.0, 0.0, 0.0))?;
/// assert_eq!(axi.coincident, Some(Plane::P23));
/// assert_eq!(axi.b, 0.0);
/// # Ok::<(), plasticity::BasisError>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StressBasis3 {
    /// The principal directions `n1, n2, n3` (rows), by compression
    /// `σ1 ≥ σ2 ≥ σ3`.
    pub directions: [[f64; 3]; 3],
    /// The principal values in compression magnitudes, `σ1 ≥ σ2 ≥ σ3`.
    pub principal: [f64; 3],
    /// The Lode parameter `b = (σ2 − σ3)/(σ1 − σ3)` (0 or 1 where a pair
    /// coincides).
    pub b: f64,
    /// The plane of two coinciding principal values, if any: its shear is
    /// then coaxial.
    pub coincident: Option<Plane>,
    /// `d̂`, `ŝ`, `ŵ`.
    pub coaxial: [Mandel6; 3],
    /// `q̂₂₃`, `q̂₁₃`, `q̂₁₂`.
    pub shears: [Mandel6; 3],
}

impl StressBasis3 {
    /// The basis of `sigma`, or an error where it has a non-finite component
    /// or is isotropic (its principal values within [`ISOTROPY_THRESHOLD`]
    /// of `|σ|` of one another: no direction is distinguished).
    pub fn of(sigma: &Sym3) -> Result<StressBasis3, BasisError> {
        if !sigma.is_finite() {
            return Err(BasisError::NonFinite);
        }
        let m = nalgebra::Matrix3::from_fn(|i, j| sigma.to_rows()[i][j]);
        let eig = nalgebra::SymmetricEigen::new(m);
        // Compression magnitudes, largest first; ties keep the solver's order.
        let mut order = [0usize, 1, 2];
        order.sort_by(|&a, &b| {
            (-eig.eigenvalues[a])
                .total_cmp(&(-eig.eigenvalues[b]))
                .reverse()
        });
        let principal = order.map(|k| -eig.eigenvalues[k]);
        let column = |k: usize| -> [f64; 3] { std::array::from_fn(|i| eig.eigenvectors[(i, k)]) };
        let spread = principal[0] - principal[2];
        let size = sigma.norm();
        let ratio = if size > 0.0 { spread / size } else { 0.0 };
        if ratio <= ISOTROPY_THRESHOLD {
            return Err(BasisError::Isotropic { ratio });
        }
        let n1 = signed(unit(column(order[0])));
        let n2 = signed(unit(reject(column(order[1]), n1)));
        let n3 = cross(n1, n2);
        let directions = [n1, n2, n3];
        let major = (principal[0] - principal[1]) / spread;
        let minor = (principal[1] - principal[2]) / spread;
        let (b, coincident) = if minor <= COINCIDENCE_THRESHOLD {
            (0.0, Some(Plane::P23))
        } else if major <= COINCIDENCE_THRESHOLD {
            (1.0, Some(Plane::P12))
        } else {
            (minor, None)
        };
        // The coaxial directions in the coordinates (n1n1, n2n2, n3n3).
        let d = [1.0 / 3f64.sqrt(); 3];
        let mean = principal.iter().sum::<f64>() / 3.0;
        // Tension positive: the deviator's principal values are −(σᵢ − mean).
        let s = unit(principal.map(|v| mean - v));
        let w = cross(d, s);
        let projection: [Mandel6; 3] = directions.map(|n| Sym3::sym_outer(n, n).mandel());
        let along =
            |c: [f64; 3]| projection[0] * c[0] + projection[1] * c[1] + projection[2] * c[2];
        let shears = Plane::ALL.map(|p| {
            let (i, j) = p.pair();
            Sym3::sym_outer(directions[i], directions[j]).mandel() * std::f64::consts::SQRT_2
        });
        Ok(StressBasis3 {
            directions,
            principal,
            b,
            coincident,
            coaxial: [along(d), along(s), along(w)],
            shears,
        })
    }

    /// The components of `a`.
    pub fn components(&self, a: &Sym3) -> Components3 {
        let m = a.mandel();
        Components3 {
            d: m.dot(&self.coaxial[0]),
            s: m.dot(&self.coaxial[1]),
            w: m.dot(&self.coaxial[2]),
            q: self.shears.map(|q| m.dot(&q)),
        }
    }

    /// The tensor of components `c`.
    pub fn tensor(&self, c: &Components3) -> Sym3 {
        let m = self.coaxial[0] * c.d
            + self.coaxial[1] * c.s
            + self.coaxial[2] * c.w
            + self.shears[0] * c.q[0]
            + self.shears[1] * c.q[1]
            + self.shears[2] * c.q[2];
        Sym3::from_mandel(m)
    }

    /// Whether the shear of `plane` is non-coaxial: every plane's but the
    /// coinciding one's.
    pub fn is_non_coaxial(&self, plane: Plane) -> bool {
        self.coincident != Some(plane)
    }

    /// The non-coaxial part `A_q`: the shears of the principal planes (but
    /// the coinciding plane's, where two principal values coincide).
    pub fn non_coaxial(&self, a: &Sym3) -> Sym3 {
        let m = a.mandel();
        let mut out = Mandel6::default();
        for (k, p) in Plane::ALL.into_iter().enumerate() {
            if self.is_non_coaxial(p) {
                out = out + self.shears[k] * m.dot(&self.shears[k]);
            }
        }
        Sym3::from_mandel(out)
    }

    /// The coaxial part `A_p`: the projections on `d̂, ŝ, ŵ` (and the
    /// coinciding plane's shear, where two principal values coincide).
    pub fn coaxial(&self, a: &Sym3) -> Sym3 {
        let m = a.mandel();
        let mut out = Mandel6::default();
        for e in self.coaxial {
            out = out + e * m.dot(&e);
        }
        for (k, p) in Plane::ALL.into_iter().enumerate() {
            if !self.is_non_coaxial(p) {
                out = out + self.shears[k] * m.dot(&self.shears[k]);
            }
        }
        Sym3::from_mandel(out)
    }

    /// Both parts `(A_p, A_q)`.
    pub fn split(&self, a: &Sym3) -> (Sym3, Sym3) {
        (self.coaxial(a), self.non_coaxial(a))
    }
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn unit(a: [f64; 3]) -> [f64; 3] {
    let n = dot(a, a).sqrt();
    a.map(|v| v / n)
}

/// `a` without its part along the unit vector `u`.
fn reject(a: [f64; 3], u: [f64; 3]) -> [f64; 3] {
    let c = dot(a, u);
    std::array::from_fn(|k| a[k] - c * u[k])
}

/// `a` or `−a`, whichever has its largest component (the first of equal
/// magnitudes) positive.
fn signed(a: [f64; 3]) -> [f64; 3] {
    let mut k = 0;
    for i in 1..3 {
        if a[i].abs() > a[k].abs() {
            k = i;
        }
    }
    if a[k] < 0.0 { a.map(|v| -v) } else { a }
}
