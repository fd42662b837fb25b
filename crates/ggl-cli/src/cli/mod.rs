//! Command-line arguments: the commands, and one file of argument structs per family of
//! commands.

mod data;
mod run;
mod shared;
mod train;

use clap::{Parser, Subcommand};

pub use data::{
    EvalArgs, ImportFurnitureArgs, NormalsArgs, PrepareArgs, RenderArgs, ScanArgs, SignsArgs,
    SynthArgs,
};
pub use run::{BenchArgs, DemoArgs, ReconstructArgs, SampleArgs};
pub use train::{TrainPriorArgs, TrainRunArgs, TrainVaeArgs};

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
    /// Draw meshes and point clouds into a PNG.
    Render(RenderArgs),
    /// Simulate a sparse or incomplete range scan of a mesh.
    Scan(ScanArgs),
    /// Estimate and orient the normals of a point cloud (as `--sampler poisson` does).
    Normals(NormalsArgs),
    /// Reconstruct a complete surface from a point cloud with GG-Langevin (or a baseline).
    Reconstruct(ReconstructArgs),
    /// Reconstruct a held-out synthetic shape from an incomplete scan with the built-in model,
    /// and compare with the ground truth.
    Demo(DemoArgs),
    /// Benchmark the samplers on held-out shapes: the paper's Table 1 and sampler ablation.
    Bench(BenchArgs),
    /// Draw unconditional shapes from the prior (reverse diffusion from noise).
    Sample(SampleArgs),
    /// Train the VAE or the latent prior.
    #[command(subcommand)]
    Train(TrainCommand),
}

#[derive(Debug, Subcommand)]
pub enum DataCommand {
    /// Turn every mesh of a folder into VAE training samples (.npz).
    Prepare(PrepareArgs),
    /// Generate procedural shapes: chairs, tables, airplanes and cars.
    Synth(SynthArgs),
    /// Import furniture models from unpacked Sweet Home 3D libraries into per-category folders
    /// of unit-sphere meshes, with names, creators and licences in OUT/index.json.
    ImportFurniture(ImportFurnitureArgs),
    /// Check how often the signed distance that `data prepare` computes gets inside and
    /// outside right, against the exact winding number.
    Signs(SignsArgs),
}

#[derive(Debug, Subcommand)]
pub enum TrainCommand {
    /// Train the shape VAE on `ggl data prepare` output.
    Vae(TrainVaeArgs),
    /// Train the latent denoiser on encodings of a trained VAE.
    Prior(TrainPriorArgs),
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::CommandFactory;
    use std::path::Path;

    #[test]
    fn the_argument_definitions_are_consistent() {
        Cli::command().debug_assert();
    }

    #[test]
    fn input_and_output_take_short_flags_and_either_long_name() {
        for args in [
            ["ggl", "reconstruct", "-i", "scan.ply", "-o", "mesh.ply"],
            [
                "ggl",
                "reconstruct",
                "--input",
                "scan.ply",
                "--out",
                "mesh.ply",
            ],
        ] {
            let Command::Reconstruct(r) = Cli::try_parse_from(args).unwrap().command else {
                panic!("{args:?} is not `reconstruct`");
            };
            assert_eq!(r.input, Path::new("scan.ply"));
            assert_eq!(r.output, Path::new("mesh.ply"));
        }
        let args = ["ggl", "train", "vae", "--data", "d", "--output", "run"];
        let Command::Train(TrainCommand::Vae(t)) = Cli::try_parse_from(args).unwrap().command
        else {
            panic!("{args:?} is not `train vae`");
        };
        assert_eq!(t.run.out, Path::new("run"));
    }
}
