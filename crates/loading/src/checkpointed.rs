//! The checkpointed programme: a resumable computation whose whole progress
//! is one value, saved as a versioned checkpoint file after the tables it
//! writes. The loading programme (`programme`) and the rotation of the
//! principal axes (`rotation`) are its users: each loads its progress or
//! starts it, counts its units of work (steps, rows), saves every so many
//! and at the end, and a run stopped anywhere resumes from the last save.

use crate::StageError;
use bincode::{Decode, Encode};
use dem_cell::{CellDim, Tensor};
use dem_core::Two;
use std::path::{Path, PathBuf};

/// The progress of a programme: what its checkpoint holds, and the kind
/// and format version of that file.
pub trait Progress: Encode + Decode<()> {
    /// The checkpoint's kind (`noncoax/loading`, …).
    const KIND: &'static str;
    /// Its format version; a file of another version is refused, naming
    /// both.
    const VERSION: u32;
}

/// The tables a programme writes with each save, before the checkpoint.
pub type Tables<'a, P> = Box<dyn Fn(&P) -> Result<(), StageError> + 'a>;

/// The checkpoint of one programme: its file, the tables saved with it,
/// how many units of work pass between saves and how many have passed
/// since the last.
pub struct Checkpoint<'a, P> {
    path: PathBuf,
    tables: Tables<'a, P>,
    every: u64,
    since: u64,
}

impl<'a, P: Progress> Checkpoint<'a, P> {
    /// The checkpoint at `path`, saved with `tables` every `every` units of
    /// work.
    pub fn new(path: PathBuf, tables: Tables<'a, P>, every: u64) -> Self {
        Checkpoint {
            path,
            tables,
            every,
            since: 0,
        }
    }

    /// The progress saved at `path`, where the file exists.
    pub fn read(path: &Path) -> Result<Option<P>, StageError> {
        if !path.exists() {
            return Ok(None);
        }
        Ok(Some(
            dem_core::checkpoint::load(path, P::KIND, P::VERSION)?.0,
        ))
    }

    /// The file.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The progress saved at the checkpoint, or a new one from `start`
    /// (not saved: the caller saves where its programme wants).
    pub fn load_or_start(
        &self,
        start: impl FnOnce() -> Result<P, StageError>,
    ) -> Result<P, StageError> {
        match Self::read(&self.path)? {
            Some(p) => Ok(p),
            None => start(),
        }
    }

    /// Save `progress` now: its tables, then the checkpoint.
    pub fn save(&mut self, progress: &P) -> Result<(), StageError> {
        (self.tables)(progress)?;
        dem_core::checkpoint::save(&self.path, P::KIND, P::VERSION, progress)?;
        self.since = 0;
        Ok(())
    }

    /// Count one unit of work done since the last save.
    pub fn tick(&mut self) {
        self.since += 1;
    }

    /// True once `every` units of work have passed since the last save.
    pub fn due(&self) -> bool {
        self.since >= self.every
    }

    /// Save where it is due.
    pub fn save_if_due(&mut self, progress: &P) -> Result<(), StageError> {
        if self.due() {
            self.save(progress)?;
        }
        Ok(())
    }

    /// The final save, where any work was done since the last.
    pub fn finish(&mut self, progress: &P) -> Result<(), StageError> {
        if self.since > 0 {
            self.save(progress)?;
        }
        Ok(())
    }
}

/// What a programme measures of its assembly at a row of its table: the
/// stress (the servo's measure, else the virial), the cell strain, the
/// state summary and the kinetic energy over `p0` times the cell's area
/// (volume). The loading curve's and the rotation's rows are built from it.
#[derive(Debug, Clone)]
pub struct Measured<D: CellDim<K> = Two, const K: usize = 3> {
    /// The assembly's step count.
    pub step: u64,
    /// Stress.
    pub sigma: D::Sym,
    /// `p`.
    pub p: f64,
    /// `q`.
    pub q: f64,
    /// `η = q/p` (0 where undefined).
    pub eta: f64,
    /// Cell strain from the reference.
    pub eps: D::Sym,
    /// Porosity, coordination, fabric.
    pub summary: dem_cell::Summary,
    /// Kinetic energy over `p0` times the cell's area (volume).
    pub kinetic_ratio: f64,
}

impl<D: CellDim<K>, const K: usize> Measured<D, K> {
    /// Measure `a` (stresses in units of `p0` for the kinetic ratio).
    pub fn of(a: &dem_cell::Assembly<D, K>, p0: f64) -> Measured<D, K> {
        let sigma = a
            .servo
            .measured_stress::<D::Sym>()
            .unwrap_or_else(|| a.stress().0);
        let eps = a.strain();
        let summary = a.summary();
        Measured {
            step: a.state.step,
            sigma,
            p: sigma.pressure(),
            q: sigma.q(),
            eta: sigma.eta().unwrap_or(0.0),
            eps,
            summary,
            kinetic_ratio: a.state.discs.kinetic_energy() / (p0 * a.cell.volume()),
        }
    }
}
