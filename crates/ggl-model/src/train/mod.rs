//! Training loops with checkpoints, resume and loss logs.

pub mod checkpoint;
pub mod data;
mod latent_cache;
pub mod log;
mod normal_term;
mod prior;
mod prior_eval;
mod schedule;
pub(crate) mod session;
mod vae;

pub use normal_term::normal_term;
pub use prior::{TrainPriorConfig, train_prior};
pub use prior_eval::{SigmaLoss, SigmaLossConfig, prior_sigma_losses};
pub use schedule::{LrDecay, LrSchedule};
pub use vae::{TrainVaeConfig, train_vae};

/// What a training loop reports after each step.
#[derive(Clone, Debug)]
pub struct StepReport {
    /// Steps done.
    pub step: usize,
    /// Steps in all.
    pub steps: usize,
    /// The step's loss.
    pub loss: f64,
    /// Its named parts.
    pub parts: Vec<(String, f64)>,
    /// Throughput since this invocation started (or resumed) the run.
    pub steps_per_second: f64,
}

/// The end of a training run.
#[derive(Clone, Copy, Debug)]
pub struct TrainSummary {
    /// Steps done in all.
    pub steps: usize,
    /// Training seconds in all (over every resume of the run).
    pub seconds: f64,
    /// The last step's loss.
    pub final_loss: f64,
}
