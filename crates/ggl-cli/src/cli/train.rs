//! The arguments of `train vae` and `train prior`.

use std::path::PathBuf;

use clap::Args;

/// What every training run takes: its data, its run folder, its config and the overrides.
#[derive(Debug, Args)]
pub struct TrainRunArgs {
    /// Folder of prepared training samples (.npz, searched recursively).
    #[arg(long)]
    pub data: PathBuf,
    /// Run folder to write: config.json, model.bpk, checkpoints, loss.csv, loss.png.
    #[arg(short, long, visible_alias = "output")]
    pub out: PathBuf,
    /// JSON with optional "model" (architecture) and "train" (optimisation) sections.
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Optimiser steps (overrides the config; with --resume, the new total).
    #[arg(long)]
    pub steps: Option<usize>,
    /// Shapes (for the prior: latents) per step (overrides the config).
    #[arg(long)]
    pub batch: Option<usize>,
    /// Continue the run in --out from its last checkpoint (for the prior, on a finished run
    /// with no steps left, this only measures it, as with --held-out).
    #[arg(long)]
    pub resume: bool,
}

#[derive(Debug, Args)]
pub struct TrainVaeArgs {
    #[command(flatten)]
    pub run: TrainRunArgs,
    /// Shards of each batch differentiated at the same time on the CPU's threads (overrides
    /// the config; default 2; a resumed run keeps its own).
    #[arg(long)]
    pub shards: Option<usize>,
    /// Start from the weights of this VAE folder (model.bpk) instead of a fresh model, for
    /// the parameters the two share, or widened into this config's model when the folder's
    /// grid model is narrower (overrides the config's "init"; ignored with --resume).
    #[arg(long)]
    pub init: Option<PathBuf>,
    /// Train the decoder alone, the encoder's weights fixed, so that every latent (and a
    /// prior trained on them) stays as it was (sets the config's "freeze_encoder"; ignored
    /// with --resume).
    #[arg(long)]
    pub freeze_encoder: bool,
}

#[derive(Debug, Args)]
pub struct TrainPriorArgs {
    /// The trained VAE's run folder.
    #[arg(long)]
    pub vae: PathBuf,
    #[command(flatten)]
    pub run: TrainRunArgs,
    /// After training, measure the loss at each of --sigmas on encodings of these prepared
    /// held-out shapes and of the training shapes; printed, and written to OUT/sigma_loss.json.
    #[arg(long)]
    pub held_out: Option<PathBuf>,
    /// The noise levels of --held-out, comma-separated.
    #[arg(long, value_delimiter = ',', default_values_t = [0.02, 0.05, 0.2, 1.0, 10.0])]
    pub sigmas: Vec<f32>,
}
