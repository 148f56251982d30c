//! LAMMPS data files of a stored 3D state, `atom_style sphere`: the
//! triply periodic cell in LAMMPS's restricted triclinic form
//! ([`LammpsBox3`]), the spheres with their diameters, densities,
//! positions, velocities and spins.
//!
//! LAMMPS's box has its first edge along +x, its second in the xy plane
//! and its tilts within half an edge (`|xy| ≤ lx/2`, `|xz| ≤ lx/2`,
//! `|yz| ≤ ly/2`). The cell `H` (columns `a`, `b`, `c`) is reduced to an
//! equivalent lattice basis that satisfies the tilt limits (`b − k·a`,
//! `c − j·b' − i·a`), and every vector is written in the orthonormal frame
//! `(e1, e2, e3)` of that basis: `e1 = a/|a|`, `e2` the unit part of `b'`
//! normal to `a`, `e3 = e1 × e2`. The `density` column is the scene's `ρ`:
//! LAMMPS's sphere mass `density·(4/3)πr³` and inertia `0.4·m·r²` are this
//! engine's.

use crate::export::n;
use anyhow::{Result, anyhow};
use dem_cell::{Cell, SphereAssembly};
use dem_core::{Mat3, Three, Vec3};
use std::fmt::Write as _;

/// A triply periodic cell in LAMMPS's restricted triclinic form.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LammpsBox3 {
    /// Edge lengths along LAMMPS's axes.
    pub lx: f64,
    /// See `lx`.
    pub ly: f64,
    /// See `lx`.
    pub lz: f64,
    /// Tilts.
    pub xy: f64,
    /// See `xy`.
    pub xz: f64,
    /// See `xy`.
    pub yz: f64,
    /// The frame `e1, e2, e3` (rows) in the engine's coordinates.
    pub frame: [Vec3; 3],
    /// The reduced cell `[a, b', c']` in the engine's frame.
    pub reduced: Mat3,
}

impl LammpsBox3 {
    /// The box of cell `h`, or an error for a degenerate or left-handed
    /// cell.
    pub fn of(h: &Mat3) -> Result<LammpsBox3> {
        let a = h.column(0);
        let mut b = h.column(1);
        let mut c = h.column(2);
        let volume = h.det();
        if !(volume > 0.0 && volume.is_finite()) {
            return Err(anyhow!(
                "the cell of volume {volume} is degenerate or left-handed; LAMMPS needs a right-handed cell"
            ));
        }
        let e1 = a * (1.0 / a.norm());
        b = b - a * (b.dot(e1) / a.norm()).round();
        let b_normal = b - e1 * b.dot(e1);
        let e2 = b_normal * (1.0 / b_normal.norm());
        let e3 = e1.cross(e2);
        c = c - b * (c.dot(e2) / b.dot(e2)).round();
        c = c - a * (c.dot(e1) / a.norm()).round();
        Ok(LammpsBox3 {
            lx: a.norm(),
            ly: b.dot(e2),
            lz: c.dot(e3),
            xy: b.dot(e1),
            xz: c.dot(e1),
            yz: c.dot(e2),
            frame: [e1, e2, e3],
            reduced: Mat3::from_columns(a, b, c),
        })
    }

    /// A vector of the engine's frame in LAMMPS's.
    pub fn to_lammps(&self, v: Vec3) -> Vec3 {
        let [e1, e2, e3] = self.frame;
        Vec3::new(e1.dot(v), e2.dot(v), e3.dot(v))
    }

    /// True when the box is orthogonal (no tilt line needed).
    pub fn orthogonal(&self) -> bool {
        self.xy == 0.0 && self.xz == 0.0 && self.yz == 0.0
    }
}

/// The LAMMPS data file of the sphere assembly `a` (the module docs give
/// the conventions; the file repeats them in its comment lines).
pub fn write(a: &SphereAssembly, title: &str, density: f64) -> Result<String> {
    let d = &a.state.discs;
    let bx = LammpsBox3::of(&a.cell.h)?;
    let reduced = Cell::<Three> {
        h: bx.reduced,
        l: a.cell.l,
    };
    let pos: Vec<Vec3> = d.pos.iter().map(|&x| reduced.wrap(x)).collect();
    let l = &a.cell.l;
    let mut o = String::new();
    let _ = writeln!(o, "LAMMPS data file: {title}; atom_style sphere, 3d");
    o.push('\n');
    o.push_str("# Read with: dimension 3, boundary p p p, atom_style sphere, read_data FILE.\n");
    let _ = writeln!(
        o,
        "# Units of the scene: lengths as the radii, mass as the density {} x volume, time from the contact modulus E = {}.",
        n(density),
        n(a.state.params.law.young)
    );
    let h = &a.cell.h;
    let col = |j: usize| {
        let v = h.column(j);
        format!("({}, {}, {})", n(v.x), n(v.y), n(v.z))
    };
    let _ = writeln!(
        o,
        "# Cell vectors of the engine: a = {}, b = {}, c = {}; velocity gradient L = {:?} (rows).",
        col(0),
        col(1),
        col(2),
        l.m
    );
    let frame = |v: Vec3| format!("({}, {}, {})", n(v.x), n(v.y), n(v.z));
    let _ = writeln!(
        o,
        "# Restricted triclinic form: vectors written on e1 = {}, e2 = {}, e3 = {} of the engine's frame (an equivalent lattice basis within LAMMPS's tilt limits).",
        frame(bx.frame[0]),
        frame(bx.frame[1]),
        frame(bx.frame[2])
    );
    let _ = writeln!(
        o,
        "# Time step of the state: dt = {}; Cundall damping {}.",
        n(a.state.params.dt),
        n(a.state.params.damping)
    );
    let _ = writeln!(o, "# Mean pair stiffness: kbar = {}.", n(a.kbar()));
    o.push_str("# Positions wrapped into the box. Velocities absolute (fluctuation + L.x); angular velocities as vectors.\n");
    o.push_str("# density column = rho: LAMMPS's sphere mass density*(4/3)*pi*r^3 and inertia 0.4*m*r^2 are this engine's.\n");
    o.push('\n');
    let _ = writeln!(o, "{} atoms", d.len());
    o.push_str("1 atom types\n\n");
    let _ = writeln!(o, "0 {} xlo xhi", n(bx.lx));
    let _ = writeln!(o, "0 {} ylo yhi", n(bx.ly));
    let _ = writeln!(o, "0 {} zlo zhi", n(bx.lz));
    if !bx.orthogonal() {
        let _ = writeln!(o, "{} {} {} xy xz yz", n(bx.xy), n(bx.xz), n(bx.yz));
    }
    o.push_str("\nAtoms # sphere\n\n");
    for (i, (&x, &r)) in pos.iter().zip(&d.radius).enumerate() {
        let x = bx.to_lammps(x);
        let _ = writeln!(
            o,
            "{} 1 {} {} {} {} {}",
            i + 1,
            n(2.0 * r),
            n(density),
            n(x.x),
            n(x.y),
            n(x.z)
        );
    }
    o.push_str("\nVelocities\n\n");
    for (i, ((&x, &v), &w)) in pos.iter().zip(&d.vel).zip(&d.spin).enumerate() {
        let v = bx.to_lammps(v + l.apply(x));
        let w = bx.to_lammps(w);
        let _ = writeln!(
            o,
            "{} {} {} {} {} {} {}",
            i + 1,
            n(v.x),
            n(v.y),
            n(v.z),
            n(w.x),
            n(w.y),
            n(w.z)
        );
    }
    Ok(o)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_turned_sheared_cell_becomes_restricted_triclinic_with_the_same_lattice() {
        // A sheared cell with large tilts, turned about an oblique axis.
        let h0 = Mat3::from_columns(
            Vec3::new(10.0, 0.0, 0.0),
            Vec3::new(7.0, 9.0, 0.0),
            Vec3::new(-6.0, 5.5, 8.0),
        );
        let (s, c) = 0.4f64.sin_cos();
        let q = Mat3::from_columns(
            Vec3::new(c, s, 0.0),
            Vec3::new(-s * 0.8, c * 0.8, 0.6),
            Vec3::new(s * 0.6, -c * 0.6, 0.8),
        );
        let h = q.mul_mat(&h0);
        let bx = LammpsBox3::of(&h).unwrap();
        assert!(bx.xy.abs() <= bx.lx / 2.0 && bx.xz.abs() <= bx.lx / 2.0);
        assert!(bx.yz.abs() <= bx.ly / 2.0, "{bx:?}");
        assert!((bx.lx * bx.ly * bx.lz / h.det() - 1.0).abs() < 1e-12);
        // The reduced basis spans the same lattice: integer coordinates.
        let inv = h.inverse().unwrap();
        for j in 0..3 {
            let k = inv.apply(bx.reduced.column(j));
            for v in [k.x, k.y, k.z] {
                assert!((v - v.round()).abs() < 1e-9, "{k:?}");
            }
        }
        // In LAMMPS's frame the edges are (lx,0,0), (xy,ly,0), (xz,yz,lz).
        let a = bx.to_lammps(bx.reduced.column(0));
        let b = bx.to_lammps(bx.reduced.column(1));
        let cc = bx.to_lammps(bx.reduced.column(2));
        for (got, want) in [
            (a, Vec3::new(bx.lx, 0.0, 0.0)),
            (b, Vec3::new(bx.xy, bx.ly, 0.0)),
            (cc, Vec3::new(bx.xz, bx.yz, bx.lz)),
        ] {
            assert!((got - want).norm() < 1e-12, "{got:?} against {want:?}");
        }
    }

    #[test]
    fn left_handed_cells_are_refused() {
        let h = Mat3::diag(1.0, 1.0, -1.0);
        assert!(
            LammpsBox3::of(&h)
                .unwrap_err()
                .to_string()
                .contains("left-handed")
        );
    }
}
