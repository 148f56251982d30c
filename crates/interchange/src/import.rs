//! Import of another code's packing as the packing of a run folder
//! (`noncoax import FILE --scene SCENE --out RUN --as packing|state`,
//! `docs/import.md`): the discs and the periodic cell of a LAMMPS data file
//! (the `atom_style sphere` file [`lammps::write`](crate::lammps::write)
//! writes, triclinic included), of a plain CSV (the columns of
//! [`csv::write`](crate::csv::write)) or of the text a short YADE snippet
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

pub use crate::Format;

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
    pub(crate) fn push(
        &mut self,
        line: u64,
        pos: Vec2,
        radius: f64,
        vel: Vec2,
        spin: f64,
        angle: f64,
    ) {
        self.line.push(line);
        self.pos.push(pos);
        self.radius.push(radius);
        self.vel.push(vel);
        self.spin.push(spin);
        self.angle.push(angle);
    }

    /// `file, line N` of disc `i`.
    pub(crate) fn at(&self, i: usize) -> String {
        format!("{}, line {}", self.path.display(), self.line[i])
    }
}

/// A number of `file` at `line`; the error names both and the field.
pub(crate) fn number(path: &Path, line: u64, field: &str, text: &str) -> Result<f64> {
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
    if format == Format::Vtk {
        anyhow::bail!(
            "{}: VTK files are written for ParaView, not read: give --format csv|lammps|yade",
            path.display()
        );
    }
    let text =
        std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    match format {
        Format::Csv => crate::csv::read(&text, path),
        Format::Lammps => crate::lammps::read(&text, path),
        Format::Yade => crate::yade::read(&text, path),
        Format::Vtk => unreachable!("refused above"),
    }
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
    let cell: Cell = Cell { h, l: Mat2::ZERO };
    let largest = (0..n)
        .max_by(|&i, &j| p.radius[i].total_cmp(&p.radius[j]))
        .expect("n ≥ 2");
    let r_max = p.radius[largest];
    let height = cell.smallest_height();
    let mean = p.radius.iter().sum::<f64>() / n as f64;
    let reach = 2.0 * r_max + scene.integration.skin * mean;
    if height < reach {
        bail!(
            "{file}: the cell's smallest height {} is below 2·r_max + skin = {}: too small for the largest disc (radius {}, line {})",
            fmt(height),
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
