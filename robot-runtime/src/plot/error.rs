//! The error type of every plot and animation writer.

use std::io;
use std::path::{Path, PathBuf};

/// An error while drawing or writing a plot or animation; every variant names the
/// output file.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// The input data or options are unusable (empty, NaN, mismatched lengths, ...).
    #[error("{path}: invalid plot input: {reason}")]
    InvalidInput {
        /// The file that was to be written.
        path: PathBuf,
        /// What is wrong with the input.
        reason: String,
    },
    /// Rendering failed (font or drawing backend).
    #[error("{path}: drawing failed: {reason}")]
    Draw {
        /// The file that was to be written.
        path: PathBuf,
        /// The backend's message.
        reason: String,
    },
    /// Encoding the PNG or GIF failed.
    #[error("{path}: encoding failed: {reason}")]
    Encode {
        /// The file that was to be written.
        path: PathBuf,
        /// The encoder's message.
        reason: String,
    },
    /// Creating, writing or renaming the file failed.
    #[error("{path}: {source}")]
    Io {
        /// The file that was to be written.
        path: PathBuf,
        /// The underlying I/O error.
        #[source]
        source: io::Error,
    },
}

impl PlotError {
    /// The output file the error is about.
    pub fn path(&self) -> &Path {
        match self {
            PlotError::InvalidInput { path, .. }
            | PlotError::Draw { path, .. }
            | PlotError::Encode { path, .. }
            | PlotError::Io { path, .. } => path,
        }
    }

    pub(crate) fn invalid(path: &Path, reason: impl Into<String>) -> Self {
        PlotError::InvalidInput {
            path: path.to_path_buf(),
            reason: reason.into(),
        }
    }

    pub(crate) fn draw(path: &Path, reason: impl ToString) -> Self {
        PlotError::Draw {
            path: path.to_path_buf(),
            reason: reason.to_string(),
        }
    }

    pub(crate) fn encode(path: &Path, reason: impl ToString) -> Self {
        PlotError::Encode {
            path: path.to_path_buf(),
            reason: reason.to_string(),
        }
    }

    pub(crate) fn io(path: &Path, source: io::Error) -> Self {
        PlotError::Io {
            path: path.to_path_buf(),
            source,
        }
    }
}
