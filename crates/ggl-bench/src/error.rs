//! The error type of `ggl-bench`.

use std::path::PathBuf;

use ggl_model::ModelError;

/// Everything that can go wrong in a benchmark.
#[derive(Debug, thiserror::Error)]
pub enum BenchError {
    /// A file or folder could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// A data set, settings or case file whose content is not what the benchmark expects.
    #[error("{path}: {message}")]
    File {
        /// The file or folder.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// A run folder resumed with other settings than those it was made with.
    #[error(
        "{path} was made with other settings ({recorded}); resume with those or use another output folder"
    )]
    SettingsChanged {
        /// Its settings.json.
        path: PathBuf,
        /// The settings it records.
        recorded: String,
    },
    /// A run folder made by a ggl that did not record the model and the preset's values, so
    /// that its cases cannot be told to belong to this run.
    #[error(
        "{path} does not record the model and the preset's values its cases ran with (an older ggl made it); use another output folder"
    )]
    SettingsUnrecorded {
        /// Its settings.json.
        path: PathBuf,
    },
    /// A benchmark with no method to run.
    #[error("no samplers to run")]
    NoMethods,
    /// A shape with neither a scan nor a mesh to scan.
    #[error("{id}: no scan and no mesh to scan")]
    NoScan {
        /// The shape.
        id: String,
    },
    /// An input cloud too small to reconstruct from.
    #[error("{id}: the input has {points} points")]
    TooFewPoints {
        /// The shape.
        id: String,
        /// Its points.
        points: usize,
    },
    /// A method that panicked on a shape.
    #[error("{what} panicked: {message}")]
    Panicked {
        /// The method and the shape.
        what: String,
        /// The panic's message.
        message: String,
    },
    /// An error of the model layer.
    #[error(transparent)]
    Model(#[from] ModelError),
    /// An error of the geometry layer.
    #[error(transparent)]
    Core(#[from] ggl_core::Error),
}

impl BenchError {
    pub(crate) fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        BenchError::Io {
            path: path.into(),
            source,
        }
    }

    pub(crate) fn file(path: impl Into<PathBuf>, message: impl std::fmt::Display) -> Self {
        BenchError::File {
            path: path.into(),
            message: message.to_string(),
        }
    }
}

/// `Result` with [`BenchError`].
pub type Result<T, E = BenchError> = std::result::Result<T, E>;
