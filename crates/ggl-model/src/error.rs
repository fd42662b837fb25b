//! The error type of `ggl-model`.

use std::path::PathBuf;

/// Everything that can go wrong in `ggl-model`.
#[derive(Debug, thiserror::Error)]
pub enum ModelError {
    /// A file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// A config file is not valid JSON for its type.
    #[error("{path}: invalid config: {message}")]
    Config {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// Weights that do not load into the architecture of their config.
    #[error("{what}: weights do not match the config: {message}")]
    Weights {
        /// The file or the embedded model.
        what: String,
        /// What burn said.
        message: String,
    },
    /// An error of the geometry layer (data, I/O).
    #[error(transparent)]
    Core(#[from] ggl_core::Error),
    /// An invalid argument or setting.
    #[error("{0}")]
    Invalid(String),
}

/// `Result` with [`ModelError`].
pub type Result<T, E = ModelError> = std::result::Result<T, E>;
