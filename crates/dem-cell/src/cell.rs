//! The periodic deformable cell: geometry, kinematics and strain.

use crate::dim::CellDim;
use dem_core::{Dim, Mat2, Matrix, Two};
use plasticity::Sym2;

/// A periodic cell `H` (columns are the cell vectors) deforming with a
/// homogeneous velocity gradient `L`: `dH/dt = L·H`, integrated as
/// `H ← (I + dt·L)·H`, the same map the engine applies to the particles. In
/// the plane (`Cell`, `Cell<Two>`) or in space (`Cell<Three>`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cell<D: Dim = Two> {
    /// Current cell matrix.
    pub h: D::Mat,
    /// Velocity gradient of the current step.
    pub l: D::Mat,
}

dem_core::codec!([D: Dim] Cell<D> {
    h: D::Mat,
    l: D::Mat,
});

impl Cell {
    /// A rectangular cell `lx × ly` at rest.
    pub fn rectangle(lx: f64, ly: f64) -> Cell {
        Cell {
            h: Mat2::diag(lx, ly),
            l: Mat2::ZERO,
        }
    }

    /// Area `det H`.
    pub fn area(&self) -> f64 {
        self.h.det()
    }
}

impl<D: Dim> Cell<D> {
    /// A cell of the given lattice at rest.
    pub fn at_rest(h: D::Mat) -> Cell<D> {
        Cell { h, l: D::Mat::ZERO }
    }

    /// Area (volume) `det H`.
    pub fn volume(&self) -> f64 {
        self.h.det()
    }

    /// The smallest distance between opposite faces.
    pub fn smallest_height(&self) -> f64 {
        self.h.heights()[..D::N]
            .iter()
            .copied()
            .fold(f64::INFINITY, f64::min)
    }

    /// Small strain from a reference cell `h0`: `ε = sym(H·H0⁻¹) − I`
    /// (extension positive). `None` for a singular reference.
    pub fn strain_from<const K: usize>(&self, h0: &D::Mat) -> Option<D::Sym>
    where
        D: CellDim<K>,
    {
        Some(D::strain(&self.h.mul_mat(&h0.inverse()?)))
    }

    /// The cell after one step of `dt` with the current velocity gradient.
    pub fn advanced(&self, dt: f64) -> D::Mat {
        self.h + self.l.mul_mat(&self.h) * dt
    }

    /// Wrap a position into the cell: the image `x − H·n` with reduced
    /// coordinates in `[0, 1)^N`.
    pub fn wrap(&self, x: D::Vec) -> D::Vec {
        let Some(inv) = self.h.inverse() else {
            return x;
        };
        let s = D::components(inv.apply(x));
        let n = D::image(s.map(|c| c.floor() as i32));
        let shift = D::shift(&self.h, n);
        x - shift
    }
}

/// The velocity gradient of a symmetric strain rate `D` (no spin).
pub fn velocity_gradient(d: &Sym2) -> Mat2 {
    Two::velocity_gradient(d)
}

#[cfg(test)]
mod tests {
    use super::*;
    use dem_core::Vec2;

    #[test]
    fn pure_and_simple_shear_give_the_analytic_strain() {
        let h0 = Mat2::diag(10.0, 20.0);
        // Pure shear: stretch x by (1+e), shorten y by 1/(1+e).
        let e = 1e-3;
        let c: Cell = Cell {
            h: Mat2::diag(10.0 * (1.0 + e), 20.0 / (1.0 + e)),
            l: Mat2::ZERO,
        };
        let eps = c.strain_from::<3>(&h0).unwrap();
        assert!((eps.xx - e).abs() < 1e-15);
        assert!((eps.yy - (1.0 / (1.0 + e) - 1.0)).abs() < 1e-15);
        assert_eq!(eps.xy, 0.0);
        // Simple shear γ: x += γ·y, so ε_xy = γ/2 and no normal strain.
        let g = 2e-3;
        let f = Mat2::new(1.0, g, 0.0, 1.0);
        let c: Cell = Cell {
            h: f.mul_mat(&h0),
            l: Mat2::ZERO,
        };
        let eps = c.strain_from::<3>(&h0).unwrap();
        assert!(eps.xx.abs() < 1e-16 && eps.yy.abs() < 1e-16);
        assert!((eps.xy - g / 2.0).abs() < 1e-16);
    }

    #[test]
    fn integrated_velocity_gradient_matches_the_exponential_map() {
        // Constant L over many small steps: H → exp(L t)·H0.
        let mut c = Cell::rectangle(5.0, 5.0);
        c.l = velocity_gradient(&Sym2::new(1e-2, -2e-2, 5e-3));
        let dt = 1e-3;
        for _ in 0..1000 {
            c.h = c.advanced(dt);
        }
        // exp of the symmetric matrix L·t with t = 1, by its eigen-decomposition.
        let lt = Sym2::new(1e-2, -2e-2, 5e-3);
        let (a1, a2) = lt.principal_values();
        let th = lt.principal_angle();
        let e = Sym2::new(a1.exp(), a2.exp(), 0.0).rotated(th);
        let expect = Mat2::new(e.xx, e.xy, e.xy, e.yy).mul_mat(&Mat2::diag(5.0, 5.0));
        // Forward integration is first order: error ≈ |L|²·t·dt·|H|/2 ≈ 1.4e-6.
        assert!((c.h - expect).norm() < 5e-6, "{:?} vs {expect:?}", c.h);
    }

    #[test]
    fn wrap_lands_in_the_cell() {
        let c: Cell = Cell {
            h: Mat2::new(10.0, 3.0, 0.0, 8.0),
            l: Mat2::ZERO,
        };
        for x in [Vec2::new(-3.0, 25.0), Vec2::new(47.0, -9.0)] {
            let w = c.wrap(x);
            let s = c.h.inverse().unwrap().apply(w);
            assert!((0.0..1.0).contains(&s.x) && (0.0..1.0).contains(&s.y));
        }
    }
}
