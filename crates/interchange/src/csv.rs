//! Plain CSV: the discs one per line (position, radius, velocity, angular
//! velocity, mass, rotation) under a header line, and the cell, its
//! velocity gradient and the stress in comment lines whose keys the writer
//! and the reader share.

use crate::export::{kinematics, n};
use crate::import::{FilePacking, number};
use anyhow::{Context, Result, bail};
use dem_cell::Assembly;
use dem_core::{Mat2, Vec2};
use plasticity::Sym2;
use std::fmt::Write as _;
use std::path::Path;

/// The labels of the comment lines of the CSV export that give the cell
/// vectors `a` and `b` (each followed by two numbers).
pub const CSV_CELL: [&str; 2] = ["cell vector a:", "cell vector b:"];

/// The label of the CSV export's comment line that gives the stress
/// (followed by `xx yy xy`).
pub const CSV_STRESS: &str = "stress (Love-Weber, tension positive; xx yy xy):";

/// The CSV export of `a`: comment lines (`#`) naming units, conventions, the
/// cell vectors, the velocity gradient and the stress, then a header line
/// and one row per disc: `id,x,y,radius,vx,vy,omega,mass,angle`.
pub fn write(a: &Assembly, title: &str, density: f64) -> String {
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

/// The numbers after `key:` on a comment line of the CSV, with its line.
fn comment_numbers(text: &str, path: &Path, key: &str) -> Result<Option<(u64, Vec<f64>)>> {
    for (i, line) in text.lines().enumerate() {
        let Some(rest) = line.trim_start().strip_prefix('#') else {
            continue;
        };
        if let Some(values) = rest.trim_start().strip_prefix(key) {
            let line_no = i as u64 + 1;
            let nums = values
                .split_whitespace()
                .map(|v| number(path, line_no, key, v))
                .collect::<Result<Vec<f64>>>()?;
            return Ok(Some((line_no, nums)));
        }
    }
    Ok(None)
}

/// The CSV columns the import reads; `id` and `mass` are accepted and
/// ignored (masses are the scene's `ρπr²`).
const CSV_COLUMNS: &[&str] = &[
    "id", "x", "y", "radius", "r", "vx", "vy", "omega", "mass", "angle",
];

/// Read the text of a CSV file `path` ([`write`]'s columns and comment
/// lines).
pub fn read(text: &str, path: &Path) -> Result<FilePacking> {
    let mut vectors = [Vec2::ZERO; 2];
    for (k, key) in CSV_CELL.iter().enumerate() {
        match comment_numbers(text, path, key)? {
            Some((_, v)) if v.len() == 2 => vectors[k] = Vec2::new(v[0], v[1]),
            Some((line, v)) => bail!(
                "{}, line {line}: `# {key}` needs two numbers, found {}",
                path.display(),
                v.len()
            ),
            None => bail!(
                "{}: no cell: the CSV needs the comment lines `# cell vector a: ax ay` and `# cell vector b: bx by` (the columns of the periodic cell H)",
                path.display()
            ),
        }
    }
    let mut r = csv::ReaderBuilder::new()
        .comment(Some(b'#'))
        .trim(csv::Trim::All)
        .from_reader(text.as_bytes());
    let headers = r
        .headers()
        .with_context(|| format!("{}: reading the header line", path.display()))?
        .clone();
    let column = |name: &str| headers.iter().position(|h| h == name);
    for h in headers.iter() {
        if !CSV_COLUMNS.contains(&h) {
            bail!(
                "{}: unknown column `{h}`; the import reads {}",
                path.display(),
                CSV_COLUMNS.join(", ")
            );
        }
    }
    let need = |name: &str, alt: Option<&str>| {
        column(name)
            .or_else(|| alt.and_then(column))
            .ok_or_else(|| anyhow::anyhow!("{}: no column `{name}`", path.display()))
    };
    let (cx, cy, cr) = (
        need("x", None)?,
        need("y", None)?,
        need("radius", Some("r"))?,
    );
    let optional = ["vx", "vy", "omega", "angle"].map(column);
    let stress = match comment_numbers(text, path, CSV_STRESS)? {
        Some((_, v)) if v.len() == 3 => Some(Sym2::new(v[0], v[1], v[2])),
        Some((line, v)) => bail!(
            "{}, line {line}: `# {}` needs three numbers (xx yy xy), found {}",
            path.display(),
            CSV_STRESS,
            v.len()
        ),
        None => None,
    };
    let mut p = FilePacking {
        path: path.to_owned(),
        cell: Mat2::from_columns(vectors[0], vectors[1]),
        stress,
        ..FilePacking::default()
    };
    for record in r.records() {
        let record = record.with_context(|| format!("{}: reading a row", path.display()))?;
        let line = record.position().map_or(0, |q| q.line());
        let field = |c: usize, name: &str| -> Result<f64> {
            let text = record.get(c).ok_or_else(|| {
                anyhow::anyhow!("{}, line {line}: no value of `{name}`", path.display())
            })?;
            number(path, line, name, text)
        };
        let or_zero = |c: Option<usize>, name: &str| c.map_or(Ok(0.0), |c| field(c, name));
        p.push(
            line,
            Vec2::new(field(cx, "x")?, field(cy, "y")?),
            field(cr, "radius")?,
            Vec2::new(or_zero(optional[0], "vx")?, or_zero(optional[1], "vy")?),
            or_zero(optional[2], "omega")?,
            or_zero(optional[3], "angle")?,
        );
    }
    Ok(p)
}
