//! Command-line arguments.

use std::path::PathBuf;

use clap::{Args, Parser, Subcommand, ValueEnum};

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

#[derive(Debug, Args)]
pub struct ImportFurnitureArgs {
    /// A folder holding an unpacked library (PluginFurnitureCatalog.properties and the models),
    /// as COLLECTION=FOLDER; repeat for several libraries.
    #[arg(long = "library", required = true, value_name = "COLLECTION=FOLDER")]
    pub libraries: Vec<String>,
    /// Output folder: OUT/<category>/<collection>-<id>.ply and OUT/index.json.
    #[arg(long)]
    pub out: PathBuf,
    /// Keep only these categories, comma-separated (chair, sofa, bed, table, lamp, bench,
    /// cabinet); all by default.
    #[arg(long)]
    pub categories: Option<String>,
    /// Largest fraction of near-surface probe points with an ambiguous winding number (an open
    /// surface) for a model to be kept.
    #[arg(long, default_value_t = 0.05)]
    pub max_ambiguous: f64,
}

#[derive(Debug, Args)]
pub struct SignsArgs {
    /// Mesh files (PLY, OBJ) or folders of them (searched one level deep).
    #[arg(required = true)]
    pub meshes: Vec<PathBuf>,
    /// Uniform points per mesh.
    #[arg(long, default_value_t = 4096)]
    pub volume: usize,
    /// Near-surface points per mesh.
    #[arg(long, default_value_t = 4096)]
    pub near: usize,
    /// Standard deviation of the near-surface offsets (unit-sphere frame).
    #[arg(long, default_value_t = 0.01)]
    pub near_std: f32,
    /// Seed of the points.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Also write every mesh's result as JSON.
    #[arg(long)]
    pub json: Option<PathBuf>,
}

#[derive(Debug, Args)]
pub struct SynthArgs {
    /// chair, table, airplane, car, or all.
    #[arg(long, default_value = "all")]
    pub category: String,
    /// Shapes per category.
    #[arg(long)]
    pub count: usize,
    /// Base seed; with the category, split and index it names each shape.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Output folder: one PLY per shape under OUT/<category>/, and OUT/index.json.
    #[arg(long)]
    pub out: PathBuf,
    /// train, val or test (the splits never share a shape).
    #[arg(long, default_value = "train")]
    pub split: String,
    /// Marching-cubes resolution (cells per axis over the unit box).
    #[arg(long, default_value_t = 256)]
    pub resolution: usize,
}

#[derive(Debug, Args)]
pub struct RenderArgs {
    /// A mesh to draw (PLY, OBJ).
    #[arg(long)]
    pub mesh: Option<PathBuf>,
    /// A point cloud to draw next to the mesh (PLY, XYZ, NPY, NPZ, OBJ).
    #[arg(long)]
    pub points: Option<PathBuf>,
    /// Lay these shapes (meshes or clouds) out side by side, one column each.
    #[arg(long, num_args = 1.., value_name = "FILE")]
    pub grid: Vec<PathBuf>,
    /// Labels of the grid's columns, comma-separated (default: the file names).
    #[arg(long)]
    pub labels: Option<String>,
    /// The PNG to write.
    #[arg(long)]
    pub out: PathBuf,
    /// Side of each view in pixels.
    #[arg(long, default_value_t = 320)]
    pub size: usize,
    /// Views per shape, at evenly spread azimuths.
    #[arg(long, default_value_t = 1)]
    pub views: usize,
    /// Frame each shape on its own instead of one frame for all.
    #[arg(long)]
    pub own_frame: bool,
    /// Shapes per row of a grid (default: all in one row).
    #[arg(long, default_value_t = 0)]
    pub columns: usize,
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

#[derive(Debug, Args)]
pub struct ScanArgs {
    /// The mesh to scan (PLY, OBJ), in any frame and scale.
    #[arg(long)]
    pub input: PathBuf,
    /// sparse: merged scans from a few viewpoints; incomplete: the same, cut by a plane.
    #[arg(long, value_parser = ["sparse", "incomplete"])]
    pub mode: String,
    /// The point cloud to write (PLY, XYZ or NPY), in the mesh's frame.
    #[arg(long)]
    pub out: PathBuf,
    /// Seed of the viewpoints, the noise and the cut.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Number of scans merged.
    #[arg(long, default_value_t = 5)]
    pub scans: usize,
    /// Noise std along each ray, as a fraction of the object's size.
    #[arg(long, default_value_t = 0.01)]
    pub noise: f32,
    /// Also write every parameter drawn (viewpoints, plane) and the point count as JSON.
    #[arg(long)]
    pub json: Option<PathBuf>,
}

#[derive(Debug, Subcommand)]
pub enum TrainCommand {
    /// Train the shape VAE on `ggl data prepare` output.
    Vae(TrainVaeArgs),
    /// Train the latent denoiser on encodings of a trained VAE.
    Prior(TrainPriorArgs),
}

#[derive(Debug, Args)]
pub struct TrainVaeArgs {
    /// Folder of prepared training samples (.npz, searched recursively).
    #[arg(long)]
    pub data: PathBuf,
    /// Run folder to write: config.json, model.bpk, checkpoints, loss.csv, loss.png.
    #[arg(long)]
    pub out: PathBuf,
    /// JSON with optional "model" (architecture) and "train" (optimisation) sections.
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Optimiser steps (overrides the config; with --resume, the new total).
    #[arg(long)]
    pub steps: Option<usize>,
    /// Shapes per step (overrides the config).
    #[arg(long)]
    pub batch: Option<usize>,
    /// Shards of each batch differentiated at the same time on the CPU's threads (overrides
    /// the config; default 2; a resumed run keeps its own).
    #[arg(long)]
    pub shards: Option<usize>,
    /// Continue the run in --out from its last checkpoint.
    #[arg(long)]
    pub resume: bool,
    /// Start from the weights of this VAE folder (model.bpk) instead of a fresh model, for
    /// the parameters the two share (overrides the config's "init"; ignored with --resume).
    #[arg(long)]
    pub init: Option<PathBuf>,
}

#[derive(Debug, Args)]
pub struct TrainPriorArgs {
    /// The trained VAE's run folder.
    #[arg(long)]
    pub vae: PathBuf,
    /// Folder of prepared training samples (.npz, searched recursively).
    #[arg(long)]
    pub data: PathBuf,
    /// Run folder to write.
    #[arg(long)]
    pub out: PathBuf,
    /// JSON with optional "model" (architecture) and "train" (optimisation) sections.
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Optimiser steps (overrides the config; with --resume, the new total).
    #[arg(long)]
    pub steps: Option<usize>,
    /// Latents per step (overrides the config).
    #[arg(long)]
    pub batch: Option<usize>,
    /// Continue the run in --out from its last checkpoint (on a finished run with no steps
    /// left, this only measures it, as with --held-out).
    #[arg(long)]
    pub resume: bool,
    /// After training, measure the loss at each of --sigmas on encodings of these prepared
    /// held-out shapes and of the training shapes; printed, and written to OUT/sigma_loss.json.
    #[arg(long)]
    pub held_out: Option<PathBuf>,
    /// The noise levels of --held-out, comma-separated.
    #[arg(long, value_delimiter = ',', default_values_t = [0.02, 0.05, 0.2, 1.0, 10.0])]
    pub sigmas: Vec<f32>,
}

#[derive(Debug, Args)]
pub struct ReconstructArgs {
    /// The point cloud (PLY, OBJ, XYZ, NPY, NPZ), in any frame and scale.
    #[arg(long)]
    pub input: PathBuf,
    /// The mesh to write (PLY or OBJ), in the input's frame.
    #[arg(long)]
    pub output: PathBuf,
    /// constant: the settings for sparse scans (sigma held constant); cosine: those for
    /// incomplete scans (sigma annealed by a cosine, then held). --preset says whose.
    #[arg(long, default_value = "constant", value_parser = ["constant", "cosine"])]
    pub schedule: String,
    #[command(flatten)]
    pub settings: SamplerArgs,
    /// gg-langevin, map, dps, daps or encoder (with the learned model); with no model: poisson,
    /// screened Poisson reconstruction (normals estimated from the points and oriented along a
    /// spanning tree unless the input has them; the --poisson-* options), or igr, a neural
    /// signed distance fitted to the points alone (IGR; --steps, --lr and --lambda apply, and
    /// the --igr-* options), or diffcd, the same fit with DiffCD's symmetric Chamfer loss
    /// (IGR's terms and the distance from the zero set to the points; --diffcd-weight).
    #[arg(long, default_value = "gg-langevin", value_parser = ["gg-langevin", "map", "dps", "daps", "encoder", "poisson", "igr", "diffcd"])]
    pub sampler: String,
    /// IGR: hidden layers of the network, the point fed again at the middle one (IGR's
    /// paper: 8).
    #[arg(long, default_value_t = 4)]
    pub igr_layers: usize,
    /// IGR: their width (IGR's paper: 512).
    #[arg(long, default_value_t = 128)]
    pub igr_width: usize,
    /// IGR: cloud points per step (IGR's paper: 16384).
    #[arg(long, default_value_t = 1024)]
    pub igr_points: usize,
    /// IGR: steps over which the learning rate halves (IGR's paper: 2000).
    #[arg(long, default_value_t = 2000)]
    pub igr_half_life: usize,
    /// DiffCD: weight of the surface-to-points half of the Chamfer distance (the other half,
    /// IGR's |f| at the points, has weight 1).
    #[arg(long, default_value_t = 1.0)]
    pub diffcd_weight: f32,
    /// Poisson: the finest grid has 2^DEPTH cells across the points' box (Open3D's depth).
    #[arg(long, default_value_t = 8)]
    pub poisson_depth: usize,
    /// Poisson: weight of the screening term that pulls the surface to the points (0:
    /// unscreened).
    #[arg(long, default_value_t = 4.0)]
    pub poisson_screening: f32,
    /// Poisson: neighbours per point for normals, their orientation and the point's area.
    #[arg(long, default_value_t = 30)]
    pub poisson_neighbors: usize,
    /// Poisson: remove the vertices whose point density is below this quantile (0 keeps the
    /// whole watertight surface; 0.01-0.1 removes what the points do not support).
    #[arg(long, default_value_t = 0.0)]
    pub poisson_trim: f32,
    /// Poisson: estimate normals even where the input has its own.
    #[arg(long)]
    pub poisson_estimate_normals: bool,
    /// Weight of the Siren surface-area term.
    #[arg(long, default_value_t = 0.0)]
    pub mu: f32,
    /// GG-Langevin only: denoise the last latent once with the prior (z - sigma eps_hat),
    /// which the paper does not do.
    #[arg(long)]
    pub final_denoise: bool,
    /// Taubin smoothing iterations of the output mesh (lambda 0.5, mu -0.53); 0, the
    /// default, keeps the marching-cubes mesh as the paper does.
    #[arg(long, default_value_t = 0)]
    pub smooth: usize,
    /// Seed.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Independent samples; with more than one, OUTPUT's stem gets `-spread.ply` with each
    /// vertex's mean distance to the other samples' surfaces, and `-sample<k>` meshes.
    #[arg(long, default_value_t = 1)]
    pub samples: usize,
    /// Marching-cubes resolution.
    #[arg(long, default_value_t = 256)]
    pub resolution: usize,
    /// Model folder with vae/ and prior/ run folders (default: the model built into ggl).
    #[arg(long)]
    pub model: Option<PathBuf>,
    /// How the cloud is brought into the model's box: object (the paper's: scale by the
    /// largest point norm about the cloud's own origin), world (centre on the bounding box;
    /// an incomplete scan is scaled to radius 0.5 so that its completion fits), or auto
    /// (object when the cloud looks centred on its origin).
    #[arg(long, value_enum, default_value_t = FrameArg::Auto)]
    pub frame: FrameArg,
    /// Write a JSON report: settings, seed, loss trace, timings.
    #[arg(long)]
    pub json: Option<PathBuf>,
    /// Write a picture of the input and the reconstruction; with --samples K, also of the
    /// reconstruction coloured by its spread (dark blue: the samples agree; red: they differ
    /// by a tenth of the input's radius or more).
    #[arg(long)]
    pub preview: Option<PathBuf>,
}

#[derive(Debug, Args)]
pub struct SampleArgs {
    /// Shapes to draw.
    #[arg(long, default_value_t = 8)]
    pub count: usize,
    /// Output folder: sample-<k>.ply per shape, grid.png and report.json.
    #[arg(long)]
    pub out: PathBuf,
    /// Noise levels of the reverse diffusion (Heun steps).
    #[arg(long, default_value_t = 64)]
    pub steps: usize,
    /// Stochasticity of the reverse diffusion (0: the probability-flow ODE).
    #[arg(long, default_value_t = 0.0)]
    pub churn: f32,
    /// Starting sigma.
    #[arg(long, default_value_t = 20.0)]
    pub sigma_max: f32,
    /// Seed.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Marching-cubes resolution.
    #[arg(long, default_value_t = 128)]
    pub resolution: usize,
    /// Model folder with vae/ and prior/ run folders (default: the model built into ggl).
    #[arg(long)]
    pub model: Option<PathBuf>,
}

#[derive(Debug, Args)]
pub struct BenchArgs {
    /// Test shapes: a `ggl data synth --split test` folder (index.json), the paper's
    /// benchmark layout (datalist.json, scans/<id>.npy, gt_points/<id>.npz), or any folder of
    /// meshes (PLY, OBJ; a subfolder's name is its meshes' category), each brought into the
    /// unit sphere before it is scanned.
    #[arg(long)]
    pub data: PathBuf,
    /// sparse, incomplete, or clean (dense clean surface samples: the VAE's own quality).
    #[arg(long, default_value = "sparse", value_parser = ["sparse", "incomplete", "clean"])]
    pub mode: String,
    /// Comma-separated: gg-langevin, map, dps, daps, encoder; poisson (screened Poisson with
    /// normals from the points), igr and diffcd (a network fitted to the scan alone, with
    /// IGR's or DiffCD's loss), which need no model; sphere (a trivial reference).
    #[arg(long, default_value = "encoder,map,dps,daps,gg-langevin")]
    pub samplers: String,
    /// Shapes per category (the first in id order; 0: all).
    #[arg(long, default_value_t = 5)]
    pub per_category: usize,
    /// Output folder; an interrupted run resumes from it.
    #[arg(long, default_value = "bench")]
    pub out: PathBuf,
    /// The settings of every sampler (DPS keeps its own noise levels and step size).
    #[command(flatten)]
    pub settings: SamplerArgs,
    /// Denoise GG-Langevin's last latent once with the prior (not in the paper).
    #[arg(long)]
    pub final_denoise: bool,
    /// Taubin smoothing iterations of every sampler's mesh (not in the paper).
    #[arg(long, default_value_t = 0)]
    pub smooth: usize,
    /// Base seed of scans and samplers.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Marching-cubes resolution (the paper evaluates on a 257^3 grid).
    #[arg(long, default_value_t = 256)]
    pub resolution: usize,
    /// Shapes reconstructed at the same time (default: the number of cores).
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Shapes in the picture grid.
    #[arg(long, default_value_t = 4)]
    pub pictures: usize,
    /// Model folder with vae/ and prior/ run folders (default: the model built into ggl).
    #[arg(long)]
    pub model: Option<PathBuf>,
}

#[derive(Debug, Args)]
pub struct DemoArgs {
    /// Output folder: scan.ply, mesh.ply, ground_truth.ply, report.json and demo.png.
    #[arg(long, default_value = "demo")]
    pub out: PathBuf,
    /// chair, table, airplane or car.
    #[arg(long, default_value = "chair")]
    pub category: String,
    /// Which held-out (test split) shape of the category.
    #[arg(long, default_value_t = 0)]
    pub index: usize,
    /// sparse or incomplete scan (incomplete: the cosine schedule; sparse: the constant one).
    #[arg(long, default_value = "incomplete", value_parser = ["sparse", "incomplete"])]
    pub mode: String,
    #[command(flatten)]
    pub settings: SamplerArgs,
    /// Seed of the scan and the sampler.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Marching-cubes resolution.
    #[arg(long, default_value_t = 192)]
    pub resolution: usize,
    /// Model folder with vae/ and prior/ run folders (default: the model built into ggl).
    #[arg(long)]
    pub model: Option<PathBuf>,
}

/// The choices of `--frame` ([`ggl_model::reconstruct::InputFrame`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum FrameArg {
    /// Object when the cloud looks centred on its origin, world otherwise.
    Auto,
    /// Scale by the largest point norm about the cloud's own origin (the paper's).
    #[value(alias = "max-norm")]
    Object,
    /// Centre on the bounding box (a cloud in an arbitrary world frame).
    #[value(alias = "unit-sphere")]
    World,
}

/// The sampler settings that `reconstruct`, `demo` and `bench` share: a preset and the numbers
/// that override it.
#[derive(Debug, Args)]
pub struct SamplerArgs {
    #[arg(long, value_enum, default_value_t = PresetArg::Tuned, help = preset_help())]
    pub preset: PresetArg,
    /// Sampler steps (for DAPS: levels x inner steps in all; default: the preset's).
    #[arg(long)]
    pub steps: Option<usize>,
    /// Sigma of the constant schedule, or the start of the cosine one (default: the preset's).
    #[arg(long)]
    pub sigma: Option<f32>,
    /// The end of the cosine schedule, which decays over 4/5 of the steps (default: the
    /// preset's).
    #[arg(long)]
    pub sigma_end: Option<f32>,
    /// Learning rate (beta) of the guidance step (default: the preset's).
    #[arg(long)]
    pub lr: Option<f32>,
    /// Weight of the eikonal term (default: the preset's).
    #[arg(long)]
    pub lambda: Option<f32>,
}

impl SamplerArgs {
    /// The preset and its overrides; the other fields of [`ggl_model::settings::Overrides`]
    /// take their defaults.
    pub fn overrides(&self) -> ggl_model::settings::Overrides {
        ggl_model::settings::Overrides {
            preset: self.preset.into(),
            steps: self.steps,
            sigma: self.sigma,
            sigma_end: self.sigma_end,
            lr: self.lr,
            lambda: self.lambda,
            ..Default::default()
        }
    }
}

/// The choices of `--preset` ([`ggl_core::sampler::Preset`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum PresetArg {
    /// Measured best for the built-in model (BENCHMARKS.md, "Choosing the defaults").
    Tuned,
    /// The paper's settings.
    Paper,
}

impl From<PresetArg> for ggl_core::sampler::Preset {
    fn from(p: PresetArg) -> Self {
        match p {
            PresetArg::Tuned => Self::Tuned,
            PresetArg::Paper => Self::Paper,
        }
    }
}

/// The help of `--preset`, written from the preset table so that it cannot go stale.
fn preset_help() -> String {
    use ggl_core::sampler::Preset;
    use ggl_core::scan::ScanMode;
    let row = |p: Preset, m: ScanMode| {
        let d = p.defaults(m);
        let sigma = match d.sigma_end {
            None => format!("sigma {}", d.sigma),
            Some(end) => format!("sigma {} -> {end} (cosine)", d.sigma),
        };
        format!(
            "{} steps, {sigma}, lr {}, lambda {}",
            d.steps, d.lr, d.lambda
        )
    };
    let mut text = String::from(
        "Which settings the sampler starts from; the options below override them one by one.",
    );
    for (p, what) in [
        (Preset::Tuned, "measured best for the built-in model"),
        (Preset::Paper, "the paper's"),
    ] {
        text.push_str(&format!(
            " {p}: {what}; sparse scans: {}; incomplete scans: {}.",
            row(p, ScanMode::Sparse),
            row(p, ScanMode::Incomplete)
        ));
    }
    text
}

impl From<FrameArg> for ggl_model::reconstruct::InputFrame {
    fn from(f: FrameArg) -> Self {
        match f {
            FrameArg::Auto => Self::Auto,
            FrameArg::Object => Self::Object,
            FrameArg::World => Self::World,
        }
    }
}
