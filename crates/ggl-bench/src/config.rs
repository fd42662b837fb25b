//! What a benchmark measures: its input, its rows (methods) and their settings, and what one
//! case (a shape with a method) gives.

pub use ggl_core::sampler::Method;
use ggl_core::sampler::Overrides;
use ggl_core::scan::ScanMode;
use serde::{Deserialize, Serialize};

/// The input of a benchmark.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
#[serde(rename_all = "kebab-case")]
pub enum BenchInput {
    /// Sparse scans (the constant schedule).
    Sparse,
    /// Incomplete scans (the cosine schedule).
    Incomplete,
    /// Clean, dense samples of the ground-truth surface (the sparse settings): with the
    /// encoder, the VAE's own reconstruction quality.
    Clean,
}

impl BenchInput {
    /// The folder name.
    pub fn name(self) -> &'static str {
        match self {
            BenchInput::Sparse => "sparse",
            BenchInput::Incomplete => "incomplete",
            BenchInput::Clean => "clean",
        }
    }

    /// The scan mode whose settings the samplers take (clean input takes the sparse ones).
    pub fn settings(self) -> ScanMode {
        match self {
            BenchInput::Incomplete => ScanMode::Incomplete,
            _ => ScanMode::Sparse,
        }
    }
}

/// How a benchmark runs.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BenchConfig {
    /// The input.
    pub input: BenchInput,
    /// The rows.
    pub methods: Vec<Method>,
    /// The preset and the user's overrides of it, the same for all samplers (except that DPS
    /// keeps its noise levels and its step size).
    pub overrides: Overrides,
    /// Base seed of scans and samplers.
    pub seed: u64,
    /// Marching-cubes resolution.
    pub resolution: usize,
    /// Points sampled on each surface for the metrics (the paper's evaluation: 30,000).
    pub metric_points: usize,
    /// Points of a clean input.
    pub clean_points: usize,
    /// Shapes reconstructed at the same time.
    pub jobs: usize,
    /// The model's fingerprint (`LatentModel::digest`): a run folder resumed with another
    /// model is refused.
    pub model: String,
}

/// The outcome of one shape and one method.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CaseResult {
    /// The shape.
    pub id: String,
    /// Its category.
    pub category: String,
    /// The method's name.
    pub method: String,
    /// Chamfer distance x100 (None when the method failed).
    pub cd_x100: Option<f64>,
    /// Chamfer angle in degrees.
    pub ca_deg: Option<f64>,
    /// F-score at 0.02 of the shape's frame.
    pub fscore: Option<f64>,
    /// Wall seconds: encoding, sampling and meshing.
    pub seconds: f64,
    /// Seconds per sampler step (0 without steps).
    pub per_step_s: f64,
    /// Points in the input.
    pub input_points: usize,
    /// Why it failed, if it did.
    pub error: Option<String>,
}
