//! Export of a stored state to other codes (`noncoax export RUN STATE
//! --format csv|lammps --out FILE`): the discs (position, radius, velocity,
//! angular velocity) and the cell vectors, as a plain CSV whose header names
//! units and conventions, or as a LAMMPS data file (`atom_style sphere`,
//! 2D, triclinic box where the cell is sheared), so that a packing made here
//! can be loaded into another DEM code and the two compared.
//!
//! Conventions common to both:
//! - lengths, masses and times are in the units of the scene (its radii, its
//!   areal density `packing.density`, its contact modulus `contact.young`);
//! - positions are wrapped into the periodic cell (the engine keeps them
//!   unwrapped);
//! - velocities are absolute: the engine's fluctuation velocity plus the
//!   affine velocity `L·x` of the cell's velocity gradient `L` at the wrapped
//!   position (`L` is usually zero for a state stored at rest);
//! - the angular velocity is about z, counter-clockwise positive.
//!
//! **LAMMPS.** Its triclinic boxes must be in restricted form: first edge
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

use anyhow::{Context, Result, anyhow, bail};
use dem_cell::{Assembly, Cell};
use dem_core::{Mat2, Vec2};
use loading::StateRecord;
use run_folder::RunDir;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::str::FromStr;

use run_folder::File;

pub mod yade;

/// The export formats.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
pub enum Format {
    /// Plain CSV with a commented header.
    Csv,
    /// LAMMPS data file, `atom_style sphere`.
    Lammps,
    /// The state with its contacts and probe plan, as JSON for the YADE
    /// script `tools/yade/noncoax_probe.py` (see [`yade`]).
    Yade,
}

impl FromStr for Format {
    type Err = String;
    fn from_str(s: &str) -> Result<Format, String> {
        match s {
            "csv" => Ok(Format::Csv),
            "lammps" => Ok(Format::Lammps),
            "yade" => Ok(Format::Yade),
            other => Err(format!("unknown format `{other}`: use csv, lammps or yade")),
        }
    }
}

impl Format {
    /// The file extension used for a default output path.
    pub fn extension(self) -> &'static str {
        match self {
            Format::Csv => "csv",
            Format::Lammps => "data",
            Format::Yade => "yade.json",
        }
    }
}

/// The default output file: `RUN/export/<state>.csv` or `.data`.
pub fn default_path(run: &RunDir, state: &str, format: Format) -> PathBuf {
    run.export(state, format.extension())
}

/// Export state `state` of `run` in `format` to `out`.
pub fn export(run: &RunDir, state: &str, format: Format, out: &Path) -> Result<()> {
    if format == Format::Yade {
        let text = yade::export(run, state, true)?;
        run_folder::write_atomic(out, text.as_bytes())?;
        return Ok(());
    }
    let records: Vec<StateRecord> = run.read_json(File::States, &[])?;
    if !records.iter().any(|r| r.name == state) {
        let names: Vec<&str> = records.iter().map(|r| r.name.as_str()).collect();
        bail!(
            "{} has no state `{state}`; its states: {}",
            run.root().display(),
            names.join(", ")
        );
    }
    let path = run.require(File::StateCheckpoint, &[state])?;
    let a = Assembly::load(&path).with_context(|| format!("reading {}", path.display()))?;
    let scene = scene::run_scene(run)?.scene;
    let title = format!(
        "noncoax state {state} of run {} (scene {})",
        run.root().display(),
        scene.name
    );
    let text = match format {
        Format::Csv => csv(&a, &title, scene.packing.density),
        Format::Lammps => lammps(&a, &title, scene.packing.density)?,
        Format::Yade => unreachable!("written above"),
    };
    run_folder::write_atomic(out, text.as_bytes())?;
    Ok(())
}

/// A number as text that reads back to the same `f64`.
fn n(v: f64) -> String {
    let a = v.abs();
    if v == 0.0 || (1e-4..1e7).contains(&a) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

/// Wrapped positions and absolute velocities of the discs of `a` in `cell`.
fn kinematics(a: &Assembly, cell: &Cell) -> (Vec<Vec2>, Vec<Vec2>) {
    let d = &a.state.discs;
    let pos: Vec<Vec2> = d.pos.iter().map(|&x| cell.wrap(x)).collect();
    let vel = pos
        .iter()
        .zip(&d.vel)
        .map(|(&x, &v)| v + a.cell.l.apply(x))
        .collect();
    (pos, vel)
}

/// The labels of the comment lines of the CSV export that give the cell
/// vectors `a` and `b` (each followed by two numbers).
pub const CSV_CELL: [&str; 2] = ["cell vector a:", "cell vector b:"];

/// The label of the CSV export's comment line that gives the stress
/// (followed by `xx yy xy`).
pub const CSV_STRESS: &str = "stress (Love-Weber, tension positive; xx yy xy):";

/// The CSV export of `a`: comment lines (`#`) naming units, conventions, the
/// cell vectors, the velocity gradient and the stress, then a header line
/// and one row per disc: `id,x,y,radius,vx,vy,omega,mass,angle`.
pub fn csv(a: &Assembly, title: &str, density: f64) -> String {
    let d = &a.state.discs;
    let (pos, vel) = kinematics(a, &a.cell);
    let h = &a.cell.h;
    let (ca, cb) = (h.column(0), h.column(1));
    let l = &a.cell.l;
    let (sigma, _) = a.stress();
    let mut o = String::new();
    let _ = writeln!(o, "# {title}");
    let _ = writeln!(
        o,
        "# units: those of the scene: lengths as the radii, mass = areal density x area (density {}), time from the contact modulus E = {} (force per length)",
        n(density),
        n(a.state.params.law.young)
    );
    o.push_str("# 2D periodic cell spanned by the vectors a and b from the origin; positions wrapped into it (reduced coordinates in [0, 1))\n");
    o.push_str("# velocities absolute, v = v_fluct + L.x; omega = angular velocity about z (counter-clockwise > 0); angle = rotation (rad); mass = density*pi*r^2, moment of inertia = mass*r^2/2\n");
    let _ = writeln!(o, "# {} {} {}", CSV_CELL[0], n(ca.x), n(ca.y));
    let _ = writeln!(o, "# {} {} {}", CSV_CELL[1], n(cb.x), n(cb.y));
    let _ = writeln!(
        o,
        "# velocity gradient L (xx xy yx yy): {} {} {} {}",
        n(l.xx),
        n(l.xy),
        n(l.yx),
        n(l.yy)
    );
    let _ = writeln!(
        o,
        "# {CSV_STRESS} {} {} {}",
        n(sigma.xx),
        n(sigma.yy),
        n(sigma.xy)
    );
    o.push_str("id,x,y,radius,vx,vy,omega,mass,angle\n");
    for i in 0..d.len() {
        let _ = writeln!(
            o,
            "{i},{},{},{},{},{},{},{},{}",
            n(pos[i].x),
            n(pos[i].y),
            n(d.radius[i]),
            n(vel[i].x),
            n(vel[i].y),
            n(d.spin[i]),
            n(d.mass[i]),
            n(d.angle[i])
        );
    }
    o
}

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
pub fn lammps(a: &Assembly, title: &str, density: f64) -> Result<String> {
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

    #[test]
    fn numbers_read_back_exactly() {
        for v in [0.0, 1.0 / 3.0, -2.5e-12, 7.0e9, 123.456] {
            assert_eq!(n(v).parse::<f64>().unwrap(), v);
        }
    }
}
