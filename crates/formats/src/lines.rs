//! The one error of the line-oriented readers (discharge logs, bench runs, propeller
//! tables): the file could not be read, or a line of it could not be used, by number.

use std::path::Path;

#[derive(Debug, thiserror::Error)]
pub enum LineError {
    #[error("{path}: {source}")]
    Io {
        path: String,
        source: std::io::Error,
    },
    #[error("{path}:{line}: {msg}")]
    Bad {
        path: String,
        line: usize,
        msg: String,
    },
}

impl LineError {
    /// Line `line` (from 1) of `path` says `msg`.
    pub fn bad(path: &Path, line: usize, msg: impl std::fmt::Display) -> Self {
        LineError::Bad {
            path: path.display().to_string(),
            line,
            msg: msg.to_string(),
        }
    }
}

/// The text of `path`, or the error naming it.
pub fn read(path: &Path) -> Result<String, LineError> {
    std::fs::read_to_string(path).map_err(|source| LineError::Io {
        path: path.display().to_string(),
        source,
    })
}
