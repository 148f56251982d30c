//! # loading
//!
//! The programmes that make and move states (`docs/physics.md`): the
//! packing (random, or another code's, imported), its compaction, the
//! isobaric loading and the stored states ([`programme`]), and the rotation
//! of the principal stress axes from stored states ([`rotation`]), both as
//! checkpointed runs that resume where they stopped ([`checkpointed`]).
//! It drives `dem-cell` on the settings of a [`Scene`] and writes its part
//! of the run folder ([`RunDir`]); the engine's throughput on a scene's
//! packing is measured here too ([`bench`]).

pub mod bench;
pub mod checkpointed;
pub mod programme;
pub mod progress;
pub mod recipe;
pub mod rotation;

pub use programme::{
    LoadingRow, Prepared, StateRecord, prepare, prepare_part, share_prepared, stored_states,
    stored_states_of,
};

use run_folder::{FolderError, RunDir};
use scene::{Scene, SceneError};
use std::path::PathBuf;

/// Why a stage of the study could not be done.
#[derive(Debug, thiserror::Error)]
pub enum StageError {
    /// The scene is invalid.
    #[error(transparent)]
    InvalidScene(#[from] SceneError),
    /// The scene cannot be realised (for example a packing too dense to place).
    #[error("scene: {0}")]
    Scene(String),
    /// The engine or the cell stopped.
    #[error(transparent)]
    Cell(#[from] dem_cell::CellError),
    /// A checkpoint could not be read or written.
    #[error(transparent)]
    Checkpoint(#[from] dem_core::CheckpointError),
    /// A file of the run folder could not be read or written.
    #[error(transparent)]
    Folder(#[from] FolderError),
    /// A stage missed equilibrium within its step cap.
    #[error("{stage} did not reach equilibrium: {detail}")]
    NotConverged {
        /// The stage.
        stage: String,
        /// Its outcome and what to change.
        detail: String,
    },
    /// The loading peaked below a stored ratio.
    #[error(
        "the stress ratio peaked at η = {peak:.4} below the stored ratio {target} (axial strain {strain:.4} reached loading.max_axial_strain): lower loading.stored_ratios or raise loading.max_axial_strain"
    )]
    PeakBelowTarget {
        /// Largest η seen.
        peak: f64,
        /// The ratio not reached.
        target: f64,
        /// Axial strain at the stop.
        strain: f64,
    },
    /// The run folder holds another scene.
    #[error(
        "{path} holds a run of a different scene ({detail}); choose another output folder or remove it"
    )]
    SceneMismatch {
        /// The run folder's scene file.
        path: PathBuf,
        /// The first difference.
        detail: String,
    },
    /// A state was asked for that the run does not have.
    #[error("{0}")]
    MissingState(String),
}

impl From<std::convert::Infallible> for StageError {
    fn from(e: std::convert::Infallible) -> Self {
        match e {}
    }
}

/// Refuse to mix scenes in one run folder: if `RUN/scene.toml` exists it must
/// be the same scene.
pub fn check_scene_matches(scene: &Scene, run: &RunDir) -> Result<(), StageError> {
    let path = run.scene();
    if !path.exists() {
        return Ok(());
    }
    let text = std::fs::read_to_string(&path).map_err(|source| FolderError::Io {
        path: path.clone(),
        error: source,
    })?;
    let existing = Scene::from_toml(&text, &path.display().to_string())?;
    if existing != *scene {
        let detail = first_difference(&existing, scene);
        return Err(StageError::SceneMismatch { path, detail });
    }
    Ok(())
}

/// The first line where the TOML of two scenes differs, as
/// "`there` there, `here` here".
pub(crate) fn first_difference(there: &Scene, here: &Scene) -> String {
    let (a, b) = (there.to_toml(), here.to_toml());
    a.lines()
        .zip(b.lines())
        .find(|(x, y)| x != y)
        .map(|(x, y)| format!("`{x}` there, `{y}` here"))
        .unwrap_or_else(|| "they differ".into())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn prepare_refuses_before_allocating() {
        let Some(total) = scene::memory::total() else {
            eprintln!("no /proc/meminfo here: the check is skipped, so is this test");
            return;
        };
        let mut scene = Scene::resolve("quick").unwrap();
        // Far beyond any machine: allocating it would fail or swap for
        // hours, so an answer at once shows that nothing was allocated.
        scene.packing.n = (total / scene::memory::BYTES_PER_DISC * 1000) as usize;
        let dir = tempfile::tempdir().unwrap();
        let run = RunDir::new(dir.path().join("run"));
        let t = std::time::Instant::now();
        let err = crate::prepare(&scene, &run).unwrap_err().to_string();
        assert!(err.contains("more than this machine's"), "{err}");
        assert!(t.elapsed().as_secs_f64() < 1.0);
        assert!(!run.root().exists(), "the run folder was made");
    }
}
