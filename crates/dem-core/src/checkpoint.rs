//! Versioned, checksummed binary checkpoints (bincode 2).
//!
//! A file is `MAGIC`, a format version (`u32`), a kind string naming what is
//! stored, the payload length and its CRC-32, then the payload. Loading checks
//! each and says which check failed and for which file.

use bincode::{Decode, Encode};
use std::io::{Read, Write};
use std::path::{Path, PathBuf};

/// First bytes of every checkpoint file.
pub const MAGIC: &[u8; 8] = b"NONCOAX\x01";

/// Why a checkpoint could not be written or read.
#[derive(Debug, thiserror::Error)]
pub enum CheckpointError {
    /// Reading or writing the file failed.
    #[error("checkpoint {path}: {error}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        error: std::io::Error,
    },
    /// The file is not a checkpoint of this program.
    #[error("checkpoint {path}: not a noncoax checkpoint (bad magic bytes)")]
    NotACheckpoint {
        /// The file.
        path: PathBuf,
    },
    /// The file was written by a newer format version.
    #[error(
        "checkpoint {path}: format version {found} is newer than this build reads ({supported}); update noncoax"
    )]
    NewerVersion {
        /// The file.
        path: PathBuf,
        /// Version in the file.
        found: u32,
        /// Newest version this build reads.
        supported: u32,
    },
    /// The file was written by an older format version this build no longer
    /// reads.
    #[error(
        "checkpoint {path}: format version {found} is older than this build reads ({oldest} to {newest}); run the stage that wrote it again"
    )]
    OlderVersion {
        /// The file.
        path: PathBuf,
        /// Version in the file.
        found: u32,
        /// Oldest version read.
        oldest: u32,
        /// Newest version read.
        newest: u32,
    },
    /// The file holds another kind of state.
    #[error("checkpoint {path}: holds a `{found}`, expected a `{expected}`")]
    WrongKind {
        /// The file.
        path: PathBuf,
        /// Kind in the file.
        found: String,
        /// Kind asked for.
        expected: String,
    },
    /// The payload is truncated or corrupted.
    #[error("checkpoint {path}: corrupted or truncated ({detail})")]
    Corrupt {
        /// The file.
        path: PathBuf,
        /// What did not match.
        detail: String,
    },
}

fn config() -> impl bincode::config::Config {
    bincode::config::standard()
}

/// Write `value` of kind `kind` at format `version`, atomically (through a
/// temporary file renamed into place).
pub fn save<T: Encode>(
    path: &Path,
    kind: &str,
    version: u32,
    value: &T,
) -> Result<(), CheckpointError> {
    let io = |source| CheckpointError::Io {
        path: path.to_owned(),
        error: source,
    };
    let payload =
        bincode::encode_to_vec(value, config()).map_err(|e| CheckpointError::Corrupt {
            path: path.to_owned(),
            detail: e.to_string(),
        })?;
    let mut buf = Vec::with_capacity(payload.len() + 64);
    buf.extend_from_slice(MAGIC);
    buf.extend_from_slice(&version.to_le_bytes());
    buf.extend_from_slice(&(kind.len() as u32).to_le_bytes());
    buf.extend_from_slice(kind.as_bytes());
    buf.extend_from_slice(&(payload.len() as u64).to_le_bytes());
    buf.extend_from_slice(&crc32fast::hash(&payload).to_le_bytes());
    buf.extend_from_slice(&payload);
    if let Some(dir) = path.parent() {
        if !dir.as_os_str().is_empty() {
            std::fs::create_dir_all(dir).map_err(io)?;
        }
    }
    let tmp = path.with_extension("tmp");
    {
        let mut f = std::fs::File::create(&tmp).map_err(io)?;
        f.write_all(&buf).map_err(io)?;
        f.sync_all().map_err(io)?;
    }
    std::fs::rename(&tmp, path).map_err(io)
}

/// Read a value of kind `kind` written at format version `supported`
/// (formats are not converted: an older or newer file is refused with a
/// clear error). Returns the value and the version it was written at.
pub fn load<T: Decode<()>>(
    path: &Path,
    kind: &str,
    supported: u32,
) -> Result<(T, u32), CheckpointError> {
    load_range(path, kind, supported..=supported)
}

/// Read a value of kind `kind` written at a format version within `versions`.
pub fn load_range<T: Decode<()>>(
    path: &Path,
    kind: &str,
    versions: std::ops::RangeInclusive<u32>,
) -> Result<(T, u32), CheckpointError> {
    let supported = *versions.end();
    let mut bytes = Vec::new();
    std::fs::File::open(path)
        .and_then(|mut f| f.read_to_end(&mut bytes))
        .map_err(|source| CheckpointError::Io {
            path: path.to_owned(),
            error: source,
        })?;
    let corrupt = |detail: &str| CheckpointError::Corrupt {
        path: path.to_owned(),
        detail: detail.to_owned(),
    };
    if bytes.len() < MAGIC.len() || &bytes[..MAGIC.len()] != MAGIC {
        return Err(CheckpointError::NotACheckpoint {
            path: path.to_owned(),
        });
    }
    let mut at = MAGIC.len();
    let mut take = |n: usize| -> Result<&[u8], CheckpointError> {
        let s = bytes
            .get(at..at + n)
            .ok_or_else(|| corrupt("header truncated"))?;
        at += n;
        Ok(s)
    };
    let version = u32::from_le_bytes(take(4)?.try_into().expect("4 bytes"));
    if version > supported {
        return Err(CheckpointError::NewerVersion {
            path: path.to_owned(),
            found: version,
            supported,
        });
    }
    if version < *versions.start() {
        return Err(CheckpointError::OlderVersion {
            path: path.to_owned(),
            found: version,
            oldest: *versions.start(),
            newest: supported,
        });
    }
    let klen = u32::from_le_bytes(take(4)?.try_into().expect("4 bytes")) as usize;
    if klen > 256 {
        return Err(corrupt("kind string too long"));
    }
    let found = String::from_utf8_lossy(take(klen)?).into_owned();
    if found != kind {
        return Err(CheckpointError::WrongKind {
            path: path.to_owned(),
            found,
            expected: kind.to_owned(),
        });
    }
    let len = u64::from_le_bytes(take(8)?.try_into().expect("8 bytes")) as usize;
    let crc = u32::from_le_bytes(take(4)?.try_into().expect("4 bytes"));
    let payload = take(len).map_err(|_| corrupt("payload truncated"))?;
    if crc32fast::hash(payload) != crc {
        return Err(corrupt("checksum mismatch"));
    }
    let (value, used) =
        bincode::decode_from_slice(payload, config()).map_err(|e| corrupt(&e.to_string()))?;
    if used != len {
        return Err(corrupt("trailing bytes in payload"));
    }
    Ok((value, version))
}
