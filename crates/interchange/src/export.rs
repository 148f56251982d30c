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
//!
//! The formats' own conventions are in their modules ([`crate::csv`],
//! [`crate::lammps`], [`crate::yade`]).

use anyhow::{Context, Result, bail};
use dem_cell::{Assembly, Cell};
use dem_core::Vec2;
use loading::StateRecord;
use run_folder::RunDir;
use std::path::{Path, PathBuf};

pub use crate::Format;

use run_folder::File;

/// The default output file: `RUN/export/<state>.csv` or `.data`.
pub fn default_path(run: &RunDir, state: &str, format: Format) -> PathBuf {
    run.export(state, format.extension())
}

/// Export state `state` of `run` in `format` to `out`.
pub fn export(run: &RunDir, state: &str, format: Format, out: &Path) -> Result<()> {
    let scene = scene::run_scene(run)?.scene;
    if format == Format::Vtk {
        let files = if scene.is_3d() {
            crate::vtk::write_checkpoint3(&state_checkpoint::<[f64; 6]>(run, state)?, state, out)?
        } else {
            crate::vtk::write_checkpoint(&state_checkpoint::<[f64; 3]>(run, state)?, state, out)?
        };
        let _ = files;
        return Ok(());
    }
    if scene.is_3d() {
        let text = match format {
            Format::Yade => crate::yade3d::export(run, state, true)?,
            Format::Lammps => {
                let path = state_checkpoint::<[f64; 6]>(run, state)?;
                let a = dem_cell::SphereAssembly::open(&path)
                    .with_context(|| format!("reading {}", path.display()))?;
                crate::lammps3d::write(&a, &title(run, state, &scene), scene.packing.density)?
            }
            Format::Csv => bail!(
                "a 3D state (dimension = 3) is exported for YADE, LAMMPS or VTK in this version: give --format yade, lammps or vtk"
            ),
            Format::Vtk => unreachable!("written above"),
        };
        run_folder::write_atomic(out, text.as_bytes())?;
        return Ok(());
    }
    if format == Format::Yade {
        let text = crate::yade::export(run, state, true)?;
        run_folder::write_atomic(out, text.as_bytes())?;
        return Ok(());
    }
    let path = state_checkpoint::<[f64; 3]>(run, state)?;
    let a = Assembly::load(&path).with_context(|| format!("reading {}", path.display()))?;
    let title = title(run, state, &scene);
    let text = match format {
        Format::Csv => crate::csv::write(&a, &title, scene.packing.density),
        Format::Lammps => crate::lammps::write(&a, &title, scene.packing.density)?,
        Format::Yade | Format::Vtk => unreachable!("written above"),
    };
    run_folder::write_atomic(out, text.as_bytes())?;
    Ok(())
}

/// The checkpoint of stored state `state` of `run` (its stress components
/// `C`), or an error listing the run's states.
fn state_checkpoint<C: serde::de::DeserializeOwned>(run: &RunDir, state: &str) -> Result<PathBuf> {
    let records: Vec<StateRecord<C>> = run.read_json(File::States, &[])?;
    if !records.iter().any(|r| r.name == state) {
        let names: Vec<&str> = records.iter().map(|r| r.name.as_str()).collect();
        bail!(
            "{} has no state `{state}`; its states: {}",
            run.root().display(),
            names.join(", ")
        );
    }
    Ok(run.require(File::StateCheckpoint, &[state])?)
}

/// The title line of an exported state.
fn title(run: &RunDir, state: &str, scene: &scene::Scene) -> String {
    format!(
        "noncoax state {state} of run {} (scene {})",
        run.root().display(),
        scene.name
    )
}

/// A number as text that reads back to the same `f64`.
pub(crate) fn n(v: f64) -> String {
    let a = v.abs();
    if v == 0.0 || (1e-4..1e7).contains(&a) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

/// Wrapped positions and absolute velocities of the discs of `a` in `cell`.
pub(crate) fn kinematics(a: &Assembly, cell: &Cell) -> (Vec<Vec2>, Vec<Vec2>) {
    let d = &a.state.discs;
    let pos: Vec<Vec2> = d.pos.iter().map(|&x| cell.wrap(x)).collect();
    let vel = pos
        .iter()
        .zip(&d.vel)
        .map(|(&x, &v)| v + a.cell.l.apply(x))
        .collect();
    (pos, vel)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_read_back_exactly() {
        for v in [0.0, 1.0 / 3.0, -2.5e-12, 7.0e9, 123.456] {
            assert_eq!(n(v).parse::<f64>().unwrap(), v);
        }
    }
}
