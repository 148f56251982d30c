//! Import of another code's packing as the packing of a run folder
//! (`noncoax import FILE --scene SCENE --out RUN --as packing|state`,
//! `docs/import.md`): the discs and the periodic cell of a LAMMPS data file
//! (the `atom_style sphere` file [`export::lammps`](crate::export::lammps)
//! writes, triclinic included), of a plain CSV (the columns of
//! [`export::csv`](crate::export::csv)) or of the text a short YADE snippet
//! writes, checked, put under the scene's contact law and stored as
//! `RUN/import.bin` beside the scene (`RUN/scene.toml`, with
//! `packing.source`, `packing.n`, `packing.r_min` and `packing.r_max` set
//! from the file), which `noncoax prepare` then compacts and loads
//! (`imported-packing`) or relaxes at its own stress and stores as the state
//! `imported` (`imported-state`).
//!
//! Every refusal names the file and the line that is wrong: a number that
//! does not parse, a radius of zero or below, a disc outside the cell, a
//! cell too small for the largest disc or left-handed, an overlap beyond
//! the tolerance (a fraction of the smaller radius), and overlaps that carry
//! a pressure far above the scene's `p0` at its stiffness `k̄` (the file's
//! lengths and the scene's stiffness are in different units). The file
//! carries no contact
//! history: the tangential springs start at zero, and the normal forces are
//! those of the overlaps under the scene's law.

use anyhow::{Context, Result, bail};
use dem_cell::{Assembly, Cell};
use dem_core::{Discs, Lattice, Mat2, Request, Stepper, Vec2};
use loading::programme::{assembly_of, execution_for, stress_controls};
use plasticity::Sym2;
use run_folder::RunDir;
use scene::keys::format_float as fmt;
use scene::{PackingSource, Scene};
use std::path::{Path, PathBuf};

/// The file formats `noncoax import` reads.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
pub enum Format {
    /// A CSV with a header line (`x,y,radius` and optionally `vx,vy,omega,
    /// angle`; `id` and `mass` are ignored) and the cell in the comment
    /// lines `# cell vector a: ax ay` and `# cell vector b: bx by`, as
    /// `noncoax export --format csv` writes it.
    Csv,
    /// A LAMMPS data file, `atom_style sphere`, 2D, orthogonal or triclinic,
    /// with an optional `Velocities` section.
    Lammps,
    /// The text of the YADE snippet of `docs/import.md`: a line `cell hxx
    /// hxy hyx hyy` (YADE's `O.cell.hSize` in the xy plane), then `x y r`
    /// and optionally `vx vy wz` per sphere.
    Yade,
}

impl Format {
    /// The format of a file from its extension: `.csv`, `.data` or `.lmp`
    /// (LAMMPS), `.txt` (the YADE snippet's text).
    pub fn of_path(path: &Path) -> Result<Format> {
        match path.extension().and_then(|e| e.to_str()) {
            Some("csv") => Ok(Format::Csv),
            Some("data" | "lmp") => Ok(Format::Lammps),
            Some("txt") => Ok(Format::Yade),
            _ => bail!(
                "{}: the format cannot be told from the extension (.csv, .data or .lmp, .txt): give --format csv|lammps|yade",
                path.display()
            ),
        }
    }
}

/// What the imported packing becomes: the `packing.source` of the run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
pub enum ImportAs {
    /// The packing to compact and load, in place of the random one.
    Packing,
    /// A state to relax at its own stress and probe.
    State,
}

impl ImportAs {
    /// The scene's `packing.source` for it.
    pub fn source(self) -> PackingSource {
        match self {
            ImportAs::Packing => PackingSource::ImportedPacking,
            ImportAs::State => PackingSource::ImportedState,
        }
    }
}

/// The checks' tolerances and the stress to relax at.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tolerances {
    /// The stress an imported state relaxes at, tension positive, in the
    /// file's frame and the scene's units, in place of the file's own (the
    /// CSV export's `# stress` line) or, where the file has none, of the
    /// Love–Weber stress of the imported overlaps.
    pub stress: Option<Sym2>,
    /// The largest overlap accepted, as a fraction of the smaller radius of
    /// the pair.
    pub overlap: f64,
    /// The largest pressure of the imported contact forces accepted, as a
    /// multiple of the scene's `p0` (`compaction.pressure_kbar·k̄`): above
    /// it, the file's lengths and the scene's stiffness are in different
    /// units.
    pub pressure: f64,
    /// How far outside `[0, 1]` a reduced coordinate may lie (rounding of
    /// a position written on the cell's edge).
    pub outside: f64,
}

impl Default for Tolerances {
    fn default() -> Tolerances {
        Tolerances {
            stress: None,
            overlap: 0.1,
            pressure: 10.0,
            outside: 1e-9,
        }
    }
}

/// The discs and cell of a file, as read, in the engine's frame.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct FilePacking {
    /// The file.
    pub path: PathBuf,
    /// The cell `H`, its columns the cell vectors.
    pub cell: Mat2,
    /// Centres.
    pub pos: Vec<Vec2>,
    /// Radii.
    pub radius: Vec<f64>,
    /// Velocities (absolute; zero where the file has none).
    pub vel: Vec<Vec2>,
    /// Angular velocities about z.
    pub spin: Vec<f64>,
    /// Rotations (rad; zero where the file has none).
    pub angle: Vec<f64>,
    /// The line of the file of each disc (1-based).
    pub line: Vec<u64>,
    /// The positions may lie anywhere and are wrapped into the cell (YADE
    /// keeps them unwrapped); else they must lie in it.
    pub wrap: bool,
    /// The stress the packing was at, if the file says (the CSV export's
    /// `# stress` line), tension positive, in the file's frame and units.
    pub stress: Option<Sym2>,
}

impl FilePacking {
    fn push(&mut self, line: u64, pos: Vec2, radius: f64, vel: Vec2, spin: f64, angle: f64) {
        self.line.push(line);
        self.pos.push(pos);
        self.radius.push(radius);
        self.vel.push(vel);
        self.spin.push(spin);
        self.angle.push(angle);
    }

    /// `file, line N` of disc `i`.
    fn at(&self, i: usize) -> String {
        format!("{}, line {}", self.path.display(), self.line[i])
    }
}

/// A number of `file` at `line`; the error names both and the field.
fn number(path: &Path, line: u64, field: &str, text: &str) -> Result<f64> {
    let v: f64 = text.trim().parse().map_err(|_| {
        anyhow::anyhow!(
            "{}, line {line}: {field} `{text}` is not a number",
            path.display()
        )
    })?;
    if !v.is_finite() {
        bail!(
            "{}, line {line}: {field} `{text}` is not finite",
            path.display()
        );
    }
    Ok(v)
}

/// Read `path` in `format`.
pub fn read(path: &Path, format: Format) -> Result<FilePacking> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    match format {
        Format::Csv => read_csv(&text, path),
        Format::Lammps => read_lammps(&text, path),
        Format::Yade => read_yade(&text, path),
    }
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

fn read_csv(text: &str, path: &Path) -> Result<FilePacking> {
    let mut vectors = [Vec2::ZERO; 2];
    for (k, key) in crate::export::CSV_CELL.iter().enumerate() {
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
    let stress = match comment_numbers(text, path, crate::export::CSV_STRESS)? {
        Some((_, v)) if v.len() == 3 => Some(Sym2::new(v[0], v[1], v[2])),
        Some((line, v)) => bail!(
            "{}, line {line}: `# {}` needs three numbers (xx yy xy), found {}",
            path.display(),
            crate::export::CSV_STRESS,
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

/// A line of a LAMMPS data file without its comment, split in words.
fn words(line: &str) -> Vec<&str> {
    line.split('#')
        .next()
        .unwrap_or("")
        .split_whitespace()
        .collect()
}

fn read_lammps(text: &str, path: &Path) -> Result<FilePacking> {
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

fn read_yade(text: &str, path: &Path) -> Result<FilePacking> {
    let mut p = FilePacking {
        path: path.to_owned(),
        wrap: true,
        ..FilePacking::default()
    };
    let mut cell = None;
    for (i, line) in text.lines().enumerate() {
        let line_no = i as u64 + 1;
        let w: Vec<&str> = line
            .split('#')
            .next()
            .unwrap_or("")
            .split_whitespace()
            .collect();
        let num = |k: usize, field: &str| number(path, line_no, field, w[k]);
        match w.as_slice() {
            [] => {}
            ["cell", _, _, _, _] => {
                cell = Some(Mat2::new(
                    num(1, "hxx")?,
                    num(2, "hxy")?,
                    num(3, "hyx")?,
                    num(4, "hyy")?,
                ));
            }
            [_, _, _] | [_, _, _, _, _, _] => {
                let (vel, spin) = if w.len() == 6 {
                    (Vec2::new(num(3, "vx")?, num(4, "vy")?), num(5, "wz")?)
                } else {
                    (Vec2::ZERO, 0.0)
                };
                p.push(
                    line_no,
                    Vec2::new(num(0, "x")?, num(1, "y")?),
                    num(2, "r")?,
                    vel,
                    spin,
                    0.0,
                );
            }
            _ => bail!(
                "{}, line {line_no}: expected `cell hxx hxy hyx hyy` or `x y r [vx vy wz]`, found {} values",
                path.display(),
                w.len()
            ),
        }
    }
    let Some(cell) = cell else {
        bail!(
            "{}: no `cell hxx hxy hyx hyy` line (O.cell.hSize)",
            path.display()
        )
    };
    p.cell = cell;
    Ok(p)
}

/// What the checks of an imported packing found.
#[derive(Debug, Clone, PartialEq)]
pub struct Checked {
    /// The packing under the scene's law, its contact forces evaluated at
    /// the imported positions (tangential springs at zero).
    pub assembly: Assembly,
    /// Pairs in contact.
    pub contacts: usize,
    /// The largest overlap over the smaller radius of its pair.
    pub max_overlap: f64,
    /// The pressure of the contact forces over the scene's `k̄`.
    pub p_over_kbar: f64,
    /// The stress an imported state relaxes at.
    pub target: Sym2,
    /// Where that stress comes from.
    pub target_from: &'static str,
}

/// At least two discs, every radius positive.
fn check_radii(p: &FilePacking) -> Result<()> {
    let n = p.pos.len();
    if n < 2 {
        bail!(
            "{}: {n} discs; a packing needs at least 2",
            p.path.display()
        );
    }
    for i in 0..n {
        if p.radius[i].is_nan() || p.radius[i] <= 0.0 {
            bail!(
                "{}: radius {}: a disc's radius must be positive",
                p.at(i),
                fmt(p.radius[i])
            );
        }
    }
    Ok(())
}

/// Check `p` and put it under `scene`'s law; errors name the file and the
/// line of the disc that is wrong.
pub fn check(p: &FilePacking, scene: &Scene, tol: &Tolerances) -> Result<Checked> {
    check_radii(p)?;
    let file = p.path.display();
    let n = p.pos.len();
    let h = p.cell;
    let (a, b) = (h.column(0), h.column(1));
    let area = a.cross(b);
    if !(area > 0.0 && area.is_finite()) {
        bail!(
            "{file}: the cell with vectors a = ({}, {}) and b = ({}, {}) is degenerate or left-handed",
            fmt(a.x),
            fmt(a.y),
            fmt(b.x),
            fmt(b.y)
        );
    }
    let cell = Cell { h, l: Mat2::ZERO };
    let largest = (0..n)
        .max_by(|&i, &j| p.radius[i].total_cmp(&p.radius[j]))
        .expect("n ≥ 2");
    let r_max = p.radius[largest];
    let [h0, h1] = cell.heights();
    let mean = p.radius.iter().sum::<f64>() / n as f64;
    let reach = 2.0 * r_max + scene.integration.skin * mean;
    if h0.min(h1) < reach {
        bail!(
            "{file}: the cell's smallest height {} is below 2·r_max + skin = {}: too small for the largest disc (radius {}, line {})",
            fmt(h0.min(h1)),
            fmt(reach),
            fmt(r_max),
            p.line[largest]
        );
    }
    let inv = h.inverse().expect("a cell of positive area");
    let mut pos = p.pos.clone();
    for (i, x) in pos.iter_mut().enumerate() {
        if p.wrap {
            *x = cell.wrap(*x);
            continue;
        }
        let s = inv.apply(*x);
        let out = |v: f64| !(-tol.outside..=1.0 + tol.outside).contains(&v);
        if out(s.x) || out(s.y) {
            bail!(
                "{}: the disc at ({}, {}) is outside the cell (reduced coordinates ({}, {}), not in [0, 1])",
                p.at(i),
                fmt(x.x),
                fmt(x.y),
                fmt(s.x),
                fmt(s.y)
            );
        }
    }
    let mut discs = Discs::at_rest(&pos, &p.radius, scene.packing.density);
    discs.vel.clone_from(&p.vel);
    discs.spin.clone_from(&p.spin);
    discs.angle.clone_from(&p.angle);
    let mut assembly = assembly_of(scene, discs, cell);
    evaluate_forces(&mut assembly).with_context(|| format!("{file}: the contact forces"))?;
    let s = &assembly.state;
    let c = &s.contacts;
    let mut worst: Option<(usize, f64)> = None;
    for k in c.active() {
        let pair = c.pair(k);
        let (i, j) = (pair.a as usize, pair.b as usize);
        let overlap = p.radius[i] + p.radius[j] - c.branch(k, &s.discs.pos, &h).norm();
        let relative = overlap / p.radius[i].min(p.radius[j]);
        if worst.is_none_or(|(_, w)| relative > w) {
            worst = Some((k, relative));
        }
    }
    let (sigma, _) = assembly.stress();
    let p_over_kbar = sigma.pressure() / scene.kbar();
    let max_overlap = worst.map_or(0.0, |(_, w)| w);
    let p0_over_kbar = scene.compaction.pressure_kbar;
    if p_over_kbar > tol.pressure * p0_over_kbar {
        let lines = worst.map_or(String::new(), |(k, _)| {
            let pair = c.pair(k);
            format!(
                ", the largest ({max_overlap:.3} of the smaller radius) at lines {} and {}",
                p.line[pair.a as usize], p.line[pair.b as usize]
            )
        });
        bail!(
            "{file}: at the scene's k̄ = {} the overlaps carry p = {p_over_kbar:.3e}·k̄, more than {} times the scene's p0 = {}·k̄{lines}: the file's lengths and the scene's stiffness are in different units",
            fmt(scene.kbar()),
            fmt(tol.pressure),
            fmt(p0_over_kbar)
        );
    }
    if let Some((k, w)) = worst.filter(|&(_, w)| w > tol.overlap) {
        let pair = c.pair(k);
        bail!(
            "{file}, lines {} and {}: the two discs overlap by {w:.3} of the smaller radius, beyond the tolerance {}: the discs are placed wrong, or the file's lengths and the scene's stiffness are in different units",
            p.line[pair.a as usize],
            p.line[pair.b as usize],
            fmt(tol.overlap)
        );
    }
    let (target, target_from) = match (tol.stress, p.stress) {
        (Some(s), _) => (s, "given"),
        (None, Some(s)) => (s, "the file's"),
        (None, None) => (sigma, "the imported contact forces'"),
    };
    assembly.servo.set_controls(stress_controls(&target));
    Ok(Checked {
        target,
        target_from,
        contacts: c.n_active(),
        assembly,
        max_overlap,
        p_over_kbar,
    })
}

/// The contact forces of `a` at its positions, with no motion: one step of
/// the engine with a time step of zero (positions, velocities and cell
/// unchanged; the tangential springs, which start at zero, stay there), the
/// step counter and clock then set back.
fn evaluate_forces(a: &mut Assembly) -> Result<()> {
    let dt = a.state.params.dt;
    a.state.params.dt = 0.0;
    let mut space = Lattice {
        h: a.cell.h,
        l: Mat2::ZERO,
    };
    let mut stepper = Stepper::new(execution_for(a.state.discs.len()));
    let out = stepper.step(&mut a.state, &mut space, Request::NONE);
    a.state.params.dt = dt;
    a.state.step = 0;
    a.state.time = 0.0;
    out?;
    Ok(())
}

/// The scene of an imported run: `scene` with `packing.source` set and the
/// file's disc count and radius range.
pub fn imported_scene(scene: &Scene, p: &FilePacking, as_: ImportAs) -> Result<Scene> {
    let mut s = scene.clone();
    s.packing.source = as_.source();
    s.packing.n = p.pos.len();
    s.packing.r_min = p.radius.iter().copied().fold(f64::INFINITY, f64::min);
    s.packing.r_max = p.radius.iter().copied().fold(0.0, f64::max);
    s.validate(&p.path.display().to_string())?;
    Ok(s)
}

/// What [`import`] did.
#[derive(Debug, Clone, PartialEq)]
pub struct Imported {
    /// The run's scene.
    pub scene: Scene,
    /// The checks' findings.
    pub checked: Checked,
}

/// Import `file` into the new run folder `run` as `as_`, under `scene`:
/// `RUN/scene.toml` and `RUN/import.bin`.
pub fn import(
    file: &Path,
    format: Format,
    scene: &Scene,
    as_: ImportAs,
    run: &RunDir,
    tol: &Tolerances,
) -> Result<Imported> {
    if run.scene().exists() {
        bail!(
            "{} is already a run folder (it has a scene.toml): import into a new folder",
            run.root().display()
        );
    }
    let packing = read(file, format)?;
    check_radii(&packing)?;
    let scene = imported_scene(scene, &packing, as_)?;
    let checked = check(&packing, &scene, tol)?;
    std::fs::create_dir_all(run.root())
        .with_context(|| format!("creating {}", run.root().display()))?;
    checked.assembly.save(&run.import())?;
    run_folder::write_atomic(&run.scene(), scene.to_toml().as_bytes())?;
    Ok(Imported { scene, checked })
}
