//! # probe
//!
//! The study's procedure (`docs/physics.md`): scenes, the loading programme that
//! makes and stores states, and the stress probes with their elastic twins
//! that give plastic strain increments, and the rotation of the principal
//! stress axes from stored states ([`rotation`]). It drives `dem-cell` and writes the
//! run folder ([`run::RunDir`]); it knows nothing of fitting or reports.

pub mod bench;
pub mod checkpointed;
pub mod directions;
pub mod keys;
pub mod memory;
pub mod probes;
pub mod programme;
pub mod progress;
pub mod rotation;
pub mod run;
pub mod scene;
pub mod statics;

pub use programme::{LoadingRow, Prepared, StateRecord, prepare, prepare_part, share_prepared};
pub use run::RunDir;
pub use scene::{Scene, SceneError};

use std::path::PathBuf;

/// Why a stage of the study could not be done.
#[derive(Debug, thiserror::Error)]
pub enum ProbeError {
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
    /// A file could not be read or written.
    #[error("{path}: {error}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The error.
        error: std::io::Error,
    },
    /// A file of the run folder is missing.
    #[error("{path} missing: run `{run}`")]
    Missing {
        /// The file.
        path: PathBuf,
        /// The command that makes it.
        run: String,
    },
    /// A file has the wrong format.
    #[error("{path}: {detail}")]
    Format {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        detail: String,
    },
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
    /// The scene needs more memory than this machine has.
    #[error("{0}")]
    TooLarge(String),
    /// A state was asked for that the run does not have.
    #[error("{0}")]
    MissingState(String),
}

impl From<std::convert::Infallible> for ProbeError {
    fn from(e: std::convert::Infallible) -> Self {
        match e {}
    }
}

/// Refuse to mix scenes in one run folder: if `RUN/scene.toml` exists it must
/// be the same scene.
pub fn check_scene_matches(scene: &Scene, run: &RunDir) -> Result<(), ProbeError> {
    let path = run.scene();
    if !path.exists() {
        return Ok(());
    }
    let text = std::fs::read_to_string(&path).map_err(|source| ProbeError::Io {
        path: path.clone(),
        error: source,
    })?;
    let existing = Scene::from_toml(&text, &path.display().to_string())?;
    if existing != *scene {
        let detail = first_difference(&existing, scene);
        return Err(ProbeError::SceneMismatch { path, detail });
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
