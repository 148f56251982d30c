//! The run folder: where every stage reads and writes.
//!
//! ```text
//! RUN/scene.toml            the scene as run, defaults filled in
//! RUN/loading.csv           the loading curve
//! RUN/loading.bin           rolling checkpoint of the loading (resume point)
//! RUN/states.json           one object per state (compacted and stored)
//! RUN/states/<name>.bin     checkpoint of each state
//! RUN/probes/<state>/*.json one result file per finished probe run
//! RUN/probes/<state>.csv    one row per probe direction
//! RUN/checks.json           engine self-checks per state
//! RUN/rotation/<state>.csv  the rotation of the principal stress axes, one row per step
//! RUN/rotation/<state>.bin  its rolling checkpoint (resume point)
//! RUN/fits.json, baselines.json, report.md, figures/, tables/, vtk/,
//! timings.json, slurm/       written by the later stages (root package)
//! ```

use crate::ProbeError;
use serde::{Serialize, de::DeserializeOwned};
use std::path::{Path, PathBuf};

/// A run folder.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RunDir {
    root: PathBuf,
}

impl RunDir {
    /// The run folder at `root` (not created).
    pub fn new(root: impl Into<PathBuf>) -> RunDir {
        RunDir { root: root.into() }
    }
    /// Its path.
    pub fn root(&self) -> &Path {
        &self.root
    }
    /// `RUN/scene.toml`.
    pub fn scene(&self) -> PathBuf {
        self.root.join("scene.toml")
    }
    /// `RUN/loading.csv`.
    pub fn loading_csv(&self) -> PathBuf {
        self.root.join("loading.csv")
    }
    /// `RUN/loading.bin`.
    pub fn loading_checkpoint(&self) -> PathBuf {
        self.root.join("loading.bin")
    }
    /// `RUN/states.json`.
    pub fn states_json(&self) -> PathBuf {
        self.root.join("states.json")
    }
    /// `RUN/states/<name>.bin`.
    pub fn state(&self, name: &str) -> PathBuf {
        self.root.join("states").join(format!("{name}.bin"))
    }
    /// `RUN/probes/<state>/`.
    pub fn probe_dir(&self, state: &str) -> PathBuf {
        self.root.join("probes").join(state)
    }
    /// `RUN/probes/<state>.csv`.
    pub fn probe_csv(&self, state: &str) -> PathBuf {
        self.root.join("probes").join(format!("{state}.csv"))
    }
    /// `RUN/elastic.json`: the static elastic tensor of every state.
    pub fn elastic_json(&self) -> PathBuf {
        self.root.join("elastic.json")
    }
    /// `RUN/checks.json`.
    pub fn checks_json(&self) -> PathBuf {
        self.root.join("checks.json")
    }
    /// `RUN/rotation/<state>.csv`.
    pub fn rotation_csv(&self, state: &str) -> PathBuf {
        self.root.join("rotation").join(format!("{state}.csv"))
    }
    /// `RUN/rotation/<state>.bin`.
    pub fn rotation_checkpoint(&self, state: &str) -> PathBuf {
        self.root.join("rotation").join(format!("{state}.bin"))
    }
}

/// Write `bytes` to `path` atomically (temporary file, then rename), making
/// the folder if needed.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), ProbeError> {
    let io = |source| ProbeError::Io {
        path: path.to_owned(),
        error: source,
    };
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).map_err(io)?;
    }
    let tmp = path.with_extension(format!(
        "{}.tmp",
        path.extension().and_then(|e| e.to_str()).unwrap_or("")
    ));
    std::fs::write(&tmp, bytes).map_err(io)?;
    std::fs::rename(&tmp, path).map_err(io)
}

/// Write `value` as pretty JSON, atomically.
pub fn write_json<T: Serialize + ?Sized>(path: &Path, value: &T) -> Result<(), ProbeError> {
    let mut text = serde_json::to_string_pretty(value).map_err(|e| ProbeError::Format {
        path: path.to_owned(),
        detail: e.to_string(),
    })?;
    text.push('\n');
    write_atomic(path, text.as_bytes())
}

/// Read JSON from `path`; errors name the file.
pub fn read_json<T: DeserializeOwned>(path: &Path) -> Result<T, ProbeError> {
    let text = std::fs::read_to_string(path).map_err(|source| ProbeError::Io {
        path: path.to_owned(),
        error: source,
    })?;
    serde_json::from_str(&text).map_err(|e| ProbeError::Format {
        path: path.to_owned(),
        detail: e.to_string(),
    })
}

/// Write rows as CSV, atomically.
pub fn write_csv<T: Serialize>(path: &Path, rows: &[T]) -> Result<(), ProbeError> {
    let mut w = csv::Writer::from_writer(Vec::new());
    for r in rows {
        w.serialize(r).map_err(|e| ProbeError::Format {
            path: path.to_owned(),
            detail: e.to_string(),
        })?;
    }
    let bytes = w.into_inner().map_err(|e| ProbeError::Format {
        path: path.to_owned(),
        detail: e.to_string(),
    })?;
    write_atomic(path, &bytes)
}

/// Read CSV rows; errors name the file and row.
pub fn read_csv<T: DeserializeOwned>(path: &Path) -> Result<Vec<T>, ProbeError> {
    let mut r = csv::Reader::from_path(path).map_err(|e| ProbeError::Format {
        path: path.to_owned(),
        detail: e.to_string(),
    })?;
    r.deserialize()
        .enumerate()
        .map(|(i, row)| {
            row.map_err(|e| ProbeError::Format {
                path: path.to_owned(),
                detail: format!("row {}: {e}", i + 1),
            })
        })
        .collect()
}
