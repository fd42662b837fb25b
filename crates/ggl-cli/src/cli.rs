//! Command-line arguments.

use std::path::PathBuf;

use clap::{Args, Parser, Subcommand};

/// ggl: complete 3D surfaces from sparse, noisy or incomplete point clouds, by
/// geometry-guided Langevin dynamics in the latent space of a shape VAE.
#[derive(Debug, Parser)]
#[command(name = "ggl", version, about, propagate_version = true)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Compare a predicted shape with the ground truth: Chamfer distance, Chamfer angle, F-score.
    Eval(EvalArgs),
    /// Make and prepare training data.
    #[command(subcommand)]
    Data(DataCommand),
}

#[derive(Debug, Subcommand)]
pub enum DataCommand {
    /// Turn every mesh of a folder into VAE training samples (.npz).
    Prepare(PrepareArgs),
}

#[derive(Debug, Args)]
pub struct EvalArgs {
    /// Predicted shape: a mesh (PLY, OBJ) or a point cloud (PLY, XYZ, NPY, NPZ).
    #[arg(long)]
    pub pred: PathBuf,
    /// Ground truth: a mesh, or points with normals (NPZ with `points` and `normals`, PLY, ...).
    #[arg(long)]
    pub gt: PathBuf,
    /// Points sampled on each shape (a point cloud needs at least this many).
    #[arg(long, default_value_t = 30_000)]
    pub samples: usize,
    /// Seed of the sampling.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Distance threshold of the F-score, in the shapes' units.
    #[arg(long, default_value_t = 0.02)]
    pub fscore_threshold: f32,
    /// Also write the numbers as JSON (keys `cd_x100`, `ca_deg`, `fscore`, ...).
    #[arg(long)]
    pub json: Option<PathBuf>,
}

#[derive(Debug, Args)]
pub struct PrepareArgs {
    /// Folder of meshes (PLY, OBJ).
    #[arg(long)]
    pub meshes: PathBuf,
    /// Folder to write one .npz per mesh into (created if missing).
    #[arg(long)]
    pub out: PathBuf,
    /// Surface points (with normals) per mesh.
    #[arg(long, default_value_t = 32_768)]
    pub surface: usize,
    /// Uniform points in [-1,1]^3 with signed distances, per mesh.
    #[arg(long, default_value_t = 32_768)]
    pub volume: usize,
    /// Near-surface points with signed distances, per mesh.
    #[arg(long, default_value_t = 32_768)]
    pub near: usize,
    /// Standard deviation of the near-surface offsets (unit-sphere frame).
    #[arg(long, default_value_t = 0.01)]
    pub near_std: f32,
    /// Base seed (each mesh's stream is derived from it and the file name).
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
}
