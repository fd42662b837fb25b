//! The error type of `ggl-core`.

use std::path::PathBuf;

/// Everything that can go wrong in `ggl-core`.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// Reading or writing a file failed at the operating-system level.
    #[error("{path}: {source}")]
    Io {
        /// The file concerned.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
    /// A file was read but its content is not what ggl expects.
    #[error("{path}: {message}")]
    Format {
        /// The file concerned.
        path: PathBuf,
        /// What is wrong with it.
        message: String,
    },
    /// A file extension ggl cannot read or write.
    #[error("{path}: unsupported file type (expected one of {expected})")]
    UnsupportedFormat {
        /// The file concerned.
        path: PathBuf,
        /// The extensions that would work.
        expected: &'static str,
    },
    /// Geometry that cannot be used (empty, non-finite, out-of-range indices, ...).
    #[error("{0}")]
    InvalidGeometry(String),
    /// An argument or configuration value is out of its valid range.
    #[error("{0}")]
    InvalidArgument(String),
}

/// `Result` with [`Error`] as its error.
pub type Result<T, E = Error> = std::result::Result<T, E>;

impl Error {
    pub(crate) fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Error::Io {
            path: path.into(),
            source,
        }
    }

    pub(crate) fn format(path: impl Into<PathBuf>, message: impl Into<String>) -> Self {
        Error::Format {
            path: path.into(),
            message: message.into(),
        }
    }

    /// Attach a file path to an error about geometry read from that file.
    pub fn in_file(self, path: impl Into<PathBuf>) -> Self {
        match self {
            Error::InvalidGeometry(message) | Error::InvalidArgument(message) => Error::Format {
                path: path.into(),
                message,
            },
            other => other,
        }
    }
}
