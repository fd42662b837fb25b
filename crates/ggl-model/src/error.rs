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
    /// A setting or argument outside its valid range (a config, a resolution, a step count).
    #[error("{0}")]
    InvalidSetting(String),
    /// A point cloud that cannot be reconstructed from (too few points, all in one place).
    #[error("{0}")]
    InvalidInput(String),
    /// A sampler that needs the latent prior, on a model folder that has none.
    #[error("{0}")]
    NoPrior(String),
    /// A prior and a VAE whose latents differ in shape.
    #[error("{0}")]
    LatentMismatch(String),
    /// An optimisation (sampler, fit, training) whose values stopped being finite.
    #[error("{0}")]
    Diverged(String),
    /// A field with no zero level set in the meshing box.
    #[error("{0}")]
    NoSurface(String),
    /// A run folder that is not what the operation needs (no checkpoint, an existing run, no
    /// training samples, not a model folder).
    #[error("{0}")]
    RunFolder(String),
    /// The config or train.json of a model embedded in the binary that does not parse.
    #[error("{0}")]
    Embedded(String),
    /// Weights or optimiser state that could not be serialised.
    #[error("{0}")]
    Serialize(String),
    /// Tensor data of an unexpected element type.
    #[error("tensor data: {0}")]
    TensorData(String),
}

/// An [`ModelError::InvalidSetting`] naming `what` unless every one of `sizes` is positive.
pub(crate) fn require_positive(what: &str, sizes: &[usize]) -> Result<()> {
    if sizes.contains(&0) {
        return Err(ModelError::InvalidSetting(format!(
            "{what} must all be positive"
        )));
    }
    Ok(())
}

/// `Result` with [`ModelError`].
pub type Result<T, E = ModelError> = std::result::Result<T, E>;
