//! LAMMPS data files, `atom_style sphere`, 2D: the triclinic box in
//! LAMMPS's restricted form ([`LammpsBox`]), written from a stored state and
//! read into a packing.
//!
//! LAMMPS's triclinic boxes must be in restricted form: first edge
//! along +x, second in the upper half of the xy plane. The cell `H` (columns
//! `a`, `b`) is rotated by `−θ`, `θ` the angle of `a` from x, so positions
//! and velocities are written as `R(−θ)·x` (see [`LammpsBox`]); the second
//! edge is replaced by the equivalent lattice vector `b − k·a` (`k` the
//! nearest integer to `(a·b)/|a|²`) so that the tilt `|xy| ≤ lx/2`. The
//! `density` column is `3ρ/(4r)`, so that LAMMPS's sphere mass
//! `density·(4/3)πr³` equals the disc mass `ρπr²` (equivalently,
//! `set group all density/disc ρ` after reading). LAMMPS gives spheres the
//! moment of inertia `0.4·m·r²`; `fix nve/sphere disc` uses the disc's
//! `0.5·m·r²` of this engine.

use crate::export::{kinematics, n};
use crate::import::{FilePacking, number};
use anyhow::{Result, anyhow, bail};
use dem_cell::{Assembly, Cell};
use dem_core::{Mat2, Vec2};
use std::fmt::Write as _;
use std::path::Path;

/// A periodic cell in LAMMPS's restricted triclinic form: edges
/// `(lx, 0)` and `(xy, ly)` from the origin, reached from the cell `H` by
/// the rotation `R(−θ)` and the lattice reduction `b → b − k·a`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LammpsBox {
    /// `|a|`.
    pub lx: f64,
    /// `(a × b)/|a|` (the cell's height over a).
    pub ly: f64,
    /// Tilt `(a·b')/|a|` of the reduced second edge, `|xy| ≤ lx/2`.
    pub xy: f64,
    /// `θ`, the angle of `a` from x (rad).
    pub theta: f64,
    /// `k` of the reduction `b' = b − k·a`.
    pub k: i64,
    /// The reduced cell `[a, b']` in the engine's frame.
    pub reduced: Mat2,
}

impl LammpsBox {
    /// The box of cell `h`, or an error for a degenerate or left-handed cell.
    pub fn of(h: &Mat2) -> Result<LammpsBox> {
        let (a, b) = (h.column(0), h.column(1));
        let lx = a.norm();
        let area = a.cross(b);
        if !(lx > 0.0 && area > 0.0 && area.is_finite()) {
            return Err(anyhow!(
                "the cell with vectors a = ({}, {}) and b = ({}, {}) is degenerate or left-handed; LAMMPS needs a right-handed cell",
                a.x,
                a.y,
                b.x,
                b.y
            ));
        }
        let k = (a.dot(b) / (lx * lx)).round();
        let b2 = b - a * k;
        // A cell already in restricted form (a along +x) is its own box,
        // exactly: its height and tilt are the components of b'.
        let (ly, xy) = if a.y == 0.0 {
            (b2.y, b2.x)
        } else {
            (area / lx, a.dot(b2) / lx)
        };
        Ok(LammpsBox {
            lx,
            ly,
            xy,
            theta: a.y.atan2(a.x),
            k: k as i64,
            reduced: Mat2::from_columns(a, b2),
        })
    }

    /// A vector of the engine's frame in LAMMPS's: `R(−θ)·v`.
    pub fn to_lammps(&self, v: Vec2) -> Vec2 {
        let (s, c) = self.theta.sin_cos();
        Vec2::new(c * v.x + s * v.y, -s * v.x + c * v.y)
    }

    /// A vector of LAMMPS's frame in the engine's: `R(θ)·v`.
    pub fn from_lammps(&self, v: Vec2) -> Vec2 {
        let (s, c) = self.theta.sin_cos();
        Vec2::new(c * v.x - s * v.y, s * v.x + c * v.y)
    }

    /// True when the box is orthogonal (no tilt line needed).
    pub fn orthogonal(&self) -> bool {
        self.xy == 0.0
    }
}

/// The LAMMPS data file of `a` (see the module docs for the conventions;
/// the file repeats them in its comment lines).
pub fn write(a: &Assembly, title: &str, density: f64) -> Result<String> {
    let d = &a.state.discs;
    let bx = LammpsBox::of(&a.cell.h)?;
    let reduced = Cell {
        h: bx.reduced,
        l: a.cell.l,
    };
    let (pos, vel) = kinematics(a, &reduced);
    let h = &a.cell.h;
    let (ca, cb) = (h.column(0), h.column(1));
    let l = &a.cell.l;
    let mut o = String::new();
    let _ = writeln!(o, "LAMMPS data file: {title}; atom_style sphere, 2d");
    o.push('\n');
    o.push_str("# Read with: dimension 2, boundary p p p, atom_style sphere, read_data FILE.\n");
    let _ = writeln!(
        o,
        "# Units of the scene: lengths as the radii, mass as the areal density {} x area, time from the contact modulus E = {}.",
        n(density),
        n(a.state.params.law.young)
    );
    let _ = writeln!(
        o,
        "# Cell vectors of the engine: a = ({}, {}), b = ({}, {}); velocity gradient L = [[{}, {}], [{}, {}]].",
        n(ca.x),
        n(ca.y),
        n(cb.x),
        n(cb.y),
        n(l.xx),
        n(l.xy),
        n(l.yx),
        n(l.yy)
    );
    let _ = writeln!(
        o,
        "# Restricted triclinic form: positions and velocities rotated by -theta, theta = {} rad (the angle of a from x); second edge b - k*a with k = {}.",
        n(bx.theta),
        bx.k
    );
    o.push_str("# Positions wrapped into the box, z = 0. Velocities absolute (fluctuation + L.x), wz = angular velocity about z.\n");
    o.push_str("# density column = 3*rho/(4*r): LAMMPS's sphere mass density*(4/3)*pi*r^3 equals the disc mass rho*pi*r^2 (or use set density/disc rho).\n");
    o.push_str("# LAMMPS spheres have inertia 0.4*m*r^2; fix nve/sphere disc gives the 0.5*m*r^2 of discs used here.\n");
    o.push('\n');
    let _ = writeln!(o, "{} atoms", d.len());
    o.push_str("1 atom types\n\n");
    let _ = writeln!(o, "0 {} xlo xhi", n(bx.lx));
    let _ = writeln!(o, "0 {} ylo yhi", n(bx.ly));
    o.push_str("-0.5 0.5 zlo zhi\n");
    if !bx.orthogonal() {
        let _ = writeln!(o, "{} 0 0 xy xz yz", n(bx.xy));
    }
    o.push_str("\nAtoms # sphere\n\n");
    for (i, (&x, &r)) in pos.iter().zip(&d.radius).enumerate() {
        let x = bx.to_lammps(x);
        let _ = writeln!(
            o,
            "{} 1 {} {} {} {} 0",
            i + 1,
            n(2.0 * r),
            n(0.75 * density / r),
            n(x.x),
            n(x.y)
        );
    }
    o.push_str("\nVelocities\n\n");
    for (i, (&v, &w)) in vel.iter().zip(&d.spin).enumerate() {
        let v = bx.to_lammps(v);
        let _ = writeln!(o, "{} {} {} 0 0 0 {}", i + 1, n(v.x), n(v.y), n(w));
    }
    Ok(o)
}

/// A line of a LAMMPS data file without its comment, split in words.
fn words(line: &str) -> Vec<&str> {
    line.split('#')
        .next()
        .unwrap_or("")
        .split_whitespace()
        .collect()
}

/// Read the text of a LAMMPS data file `path` (`atom_style sphere`, 2D,
/// orthogonal or triclinic, with an optional `Velocities` section).
pub fn read(text: &str, path: &Path) -> Result<FilePacking> {
    let at = |line: usize| format!("{}, line {}", path.display(), line + 1);
    let lines: Vec<&str> = text.lines().collect();
    let mut atoms: Option<usize> = None;
    let (mut x, mut y, mut tilt) = (None, None, 0.0);
    // A section starts at a line whose first word is a word (`Atoms`,
    // `Velocities`, `Masses`, …); the header runs from the second line to
    // the first of them.
    let is_section = |line: &str| {
        words(line)
            .first()
            .is_some_and(|w| w.chars().next().is_some_and(char::is_alphabetic))
    };
    let sections: Vec<usize> = (1..lines.len()).filter(|&i| is_section(lines[i])).collect();
    let end = sections.first().copied().unwrap_or(lines.len());
    for (i, line) in lines.iter().enumerate().take(end).skip(1) {
        let w = words(line);
        let num = |k: usize, field: &str| number(path, i as u64 + 1, field, w[k]);
        match w.as_slice() {
            [] => {}
            [n, "atoms"] => {
                atoms =
                    Some(n.parse().map_err(|_| {
                        anyhow::anyhow!("{}: atom count `{n}` is not a count", at(i))
                    })?);
            }
            [_, "atom", "types"] => {}
            [_, _, "xlo", "xhi"] => x = Some((num(0, "xlo")?, num(1, "xhi")?)),
            [_, _, "ylo", "yhi"] => y = Some((num(0, "ylo")?, num(1, "yhi")?)),
            [_, _, "zlo", "zhi"] => {}
            [_, _, _, "xy", "xz", "yz"] => tilt = num(0, "xy")?,
            _ => bail!("{}: not a line of a LAMMPS data file header", at(i)),
        }
    }
    let Some(n) = atoms else {
        bail!("{}: no `N atoms` line in the header", path.display())
    };
    let (Some((xlo, xhi)), Some((ylo, yhi))) = (x, y) else {
        bail!(
            "{}: the header needs the box lines `xlo xhi` and `ylo yhi`",
            path.display()
        )
    };
    let origin = Vec2::new(xlo, ylo);
    let mut p = FilePacking {
        path: path.to_owned(),
        cell: Mat2::from_columns(Vec2::new(xhi - xlo, 0.0), Vec2::new(tilt, yhi - ylo)),
        ..FilePacking::default()
    };
    // The sections: `Atoms # sphere` (id type diameter density x y z
    // [ix iy iz]) and `Velocities` (id vx vy vz wx wy wz).
    let body = |start: usize| {
        lines[start + 1..]
            .iter()
            .enumerate()
            .map(move |(k, l)| (start + 1 + k, l))
            .skip_while(|(_, l)| words(l).is_empty())
            .take_while(|(_, l)| !words(l).is_empty())
    };
    let mut ids = std::collections::HashMap::new();
    let mut velocities = None;
    for &s in &sections {
        let head = lines[s].trim();
        if head.starts_with("Atoms") {
            let style = head.split('#').nth(1).map(str::trim);
            if style.is_some_and(|st| st != "sphere") {
                bail!(
                    "{}: atom style `{}`; the import reads `atom_style sphere` (id type diameter density x y z)",
                    at(s),
                    style.unwrap_or_default()
                );
            }
            for (i, line) in body(s) {
                let w = words(line);
                if !(w.len() == 7 || w.len() == 10) {
                    bail!(
                        "{}: an `Atoms # sphere` line has 7 or 10 values (id type diameter density x y z [ix iy iz]), found {}",
                        at(i),
                        w.len()
                    );
                }
                let line_no = i as u64 + 1;
                let num = |k: usize, field: &str| number(path, line_no, field, w[k]);
                if ids.insert(w[0].to_owned(), p.pos.len()).is_some() {
                    bail!("{}: atom id {} appears twice", at(i), w[0]);
                }
                let pos = Vec2::new(num(4, "x")?, num(5, "y")?) - origin;
                p.push(
                    line_no,
                    pos,
                    0.5 * num(2, "diameter")?,
                    Vec2::ZERO,
                    0.0,
                    0.0,
                );
            }
        } else if head.starts_with("Velocities") {
            velocities = Some(s);
        }
    }
    if p.pos.len() != n {
        bail!(
            "{}: the header says {n} atoms, the `Atoms` section has {}",
            path.display(),
            p.pos.len()
        );
    }
    if let Some(s) = velocities {
        for (i, line) in body(s) {
            let w = words(line);
            if w.len() != 7 {
                bail!(
                    "{}: a `Velocities` line has 7 values (id vx vy vz wx wy wz), found {}",
                    at(i),
                    w.len()
                );
            }
            let Some(&k) = ids.get(w[0]) else {
                bail!("{}: atom id {} is not in the `Atoms` section", at(i), w[0]);
            };
            let num = |k: usize, field: &str| number(path, i as u64 + 1, field, w[k]);
            p.vel[k] = Vec2::new(num(1, "vx")?, num(2, "vy")?);
            p.spin[k] = num(6, "wz")?;
        }
    }
    Ok(p)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_rotated_sheared_cell_becomes_restricted_triclinic() {
        let t: f64 = 0.3;
        let (s, c) = t.sin_cos();
        let rot = |v: Vec2| Vec2::new(c * v.x - s * v.y, s * v.x + c * v.y);
        // a along x of length 10, b = (13, 8): reduced to (3, 8).
        let a = rot(Vec2::new(10.0, 0.0));
        let b = rot(Vec2::new(13.0, 8.0));
        let bx = LammpsBox::of(&Mat2::from_columns(a, b)).unwrap();
        assert!((bx.lx - 10.0).abs() < 1e-12);
        assert!((bx.ly - 8.0).abs() < 1e-12);
        assert!((bx.xy - 3.0).abs() < 1e-12);
        assert_eq!(bx.k, 1);
        assert!((bx.theta - t).abs() < 1e-12);
        let back = bx.to_lammps(a);
        assert!((back.x - 10.0).abs() < 1e-12 && back.y.abs() < 1e-12);
        let v = Vec2::new(0.4, -1.1);
        let r = bx.from_lammps(bx.to_lammps(v));
        assert!((r.x - v.x).abs() < 1e-15 && (r.y - v.y).abs() < 1e-15);
    }

    #[test]
    fn left_handed_cells_are_refused() {
        assert!(LammpsBox::of(&Mat2::diag(1.0, -1.0)).is_err());
        assert!(LammpsBox::of(&Mat2::diag(1.0, 1.0)).unwrap().orthogonal());
    }
}
