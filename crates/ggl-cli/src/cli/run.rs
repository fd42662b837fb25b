//! The arguments of the commands that reconstruct: `reconstruct`, `demo`, `bench` and
//! `sample`.

use std::path::PathBuf;

use clap::Args;
use clap::builder::{PossibleValuesParser, TypedValueParser};
use ggl_bench::BenchInput;
use ggl_core::sampler::Method;
use ggl_core::scan::ScanMode;
use ggl_core::surface::PoissonBoundary;
use ggl_core::synth::Category;
use ggl_model::fit::FitNormals;

use crate::cli::shared::{ExtrasArgs, FrameArg, MeshArgs, ModelArgs, SamplerArgs};

/// A parser of a method by name: any of [`Method::ALL`] that `keep` keeps.
fn method_parser(keep: fn(&Method) -> bool) -> impl TypedValueParser<Value = Method> {
    let names: Vec<&str> = Method::ALL
        .iter()
        .filter(|m| keep(m))
        .map(|m| m.name())
        .collect();
    PossibleValuesParser::new(names).map(|s| s.parse::<Method>().expect("a listed name"))
}

#[derive(Debug, Args)]
pub struct ReconstructArgs {
    /// The point cloud (PLY, OBJ, XYZ, NPY, NPZ), in any frame and scale.
    #[arg(short, long)]
    pub input: PathBuf,
    /// The mesh to write (PLY or OBJ), in the input's frame.
    #[arg(short, long, visible_alias = "out")]
    pub output: PathBuf,
    /// The kind of scan, which picks the sampler's settings: sparse (also `constant`: sigma
    /// held constant) or incomplete (also `cosine`: sigma annealed by a cosine, then held).
    /// --preset says whose settings; `--schedule` is another name of this option.
    #[arg(long, alias = "schedule", value_enum, default_value_t = ScanMode::Sparse)]
    pub mode: ScanMode,
    #[command(flatten)]
    pub settings: SamplerArgs,
    /// gg-langevin, map, dps, daps or encoder (with the learned model); with no model: poisson,
    /// screened Poisson reconstruction (normals estimated from the points, oriented along a
    /// spanning tree and checked against views from around the cloud, unless the input has
    /// them; the --poisson-* options), or igr, a neural
    /// signed distance fitted to the points alone (IGR; --steps, --lr and --lambda apply, and
    /// the --igr-* options), or diffcd, the same fit with DiffCD's symmetric Chamfer loss
    /// (IGR's terms and the distance from the zero set to the points; --diffcd-weight).
    #[arg(long, default_value = "gg-langevin", value_parser = method_parser(|m| *m != Method::Sphere))]
    pub sampler: Method,
    #[command(flatten)]
    pub fit: FitArgs,
    #[command(flatten)]
    pub poisson: PoissonArgs,
    /// Weight of the Siren surface-area term.
    #[arg(long, default_value_t = 0.0)]
    pub mu: f32,
    #[command(flatten)]
    pub extras: ExtrasArgs,
    /// Seed.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Independent samples; with more than one, OUTPUT's stem gets `-spread.ply` with each
    /// vertex's mean distance to the other samples' surfaces, and `-sample<k>` meshes.
    #[arg(long, default_value_t = 1)]
    pub samples: usize,
    #[command(flatten)]
    pub mesh: MeshArgs,
    #[command(flatten)]
    pub model: ModelArgs,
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

/// The options of `--sampler igr` and `--sampler diffcd`.
#[derive(Debug, Args)]
pub struct FitArgs {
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
    /// IGR and DiffCD: steps over which the learning rate halves (IGR's paper: 2000; default
    /// 250 for igr, 2000 for diffcd).
    #[arg(long)]
    pub igr_half_life: Option<usize>,
    /// IGR: radius of the sphere the network starts as, in the frame where the points fill
    /// the unit sphere (IGR's geometric initialisation).
    #[arg(long, default_value_t = 0.5)]
    pub igr_radius: f32,
    /// IGR and DiffCD: the normals of the fit's normal term: the input's, else estimated from
    /// the points and oriented as for Poisson (estimate, IGR's default); the input's only
    /// (input, DiffCD's default); none (off).
    #[arg(long, value_enum)]
    pub igr_normals: Option<FitNormals>,
    /// IGR and DiffCD: virtual cameras around the cloud that flip the estimated normals they
    /// see from their other side (the far face of a thin part: without this a table top's
    /// underside points up and the top swells into a slab); 0 orients by the spanning tree
    /// alone.
    #[arg(long, default_value_t = 64)]
    pub igr_visibility_views: usize,
    /// IGR and DiffCD: weight tau of the normal term (IGR's paper: 1).
    #[arg(long, default_value_t = 1.0)]
    pub igr_tau: f32,
    /// DiffCD: weight of the surface-to-points half of the Chamfer distance (the other half,
    /// IGR's |f| at the points, has weight 1).
    #[arg(long, default_value_t = 1.0)]
    pub diffcd_weight: f32,
}

/// The options of `--sampler poisson`.
#[derive(Debug, Args)]
pub struct PoissonArgs {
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
    /// Poisson: penalty on orienting a normal from a neighbour that lies off its tangent plane
    /// (across a thin part); 0 is Hoppe's minimum spanning tree alone.
    #[arg(long, default_value_t = 1.0)]
    pub poisson_off_plane_penalty: f32,
    /// Poisson: virtual cameras around the cloud that flip the estimated normals they see
    /// from their other side (the far face of a thin part); 0 orients by the spanning tree
    /// alone.
    #[arg(long, default_value_t = 64)]
    pub poisson_visibility_views: usize,
    /// Poisson: the function at the box's faces: held at the outside value (dirichlet), or
    /// free (neumann, where an open region's surface may run out to the box).
    #[arg(long, value_enum, default_value_t = PoissonBoundary::Dirichlet)]
    pub poisson_boundary: PoissonBoundary,
    /// Poisson: remove the vertices whose point density is below this quantile (0 keeps the
    /// whole watertight surface; 0.01-0.1 removes what the points do not support).
    #[arg(long, default_value_t = 0.0)]
    pub poisson_trim: f32,
    /// Poisson: estimate normals even where the input has its own.
    #[arg(long)]
    pub poisson_estimate_normals: bool,
}

#[derive(Debug, Args)]
pub struct SampleArgs {
    /// Shapes to draw.
    #[arg(long, default_value_t = 8)]
    pub count: usize,
    /// Output folder: sample-<k>.ply per shape, grid.png and report.json.
    #[arg(short, long, visible_alias = "output")]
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
    #[command(flatten)]
    pub mesh: MeshArgs,
    #[command(flatten)]
    pub model: ModelArgs,
}

#[derive(Debug, Args)]
pub struct BenchArgs {
    /// Test shapes: a `ggl data synth --split test` folder (index.json), the paper's
    /// benchmark layout (datalist.json, scans/<id>.npy, gt_points/<id>.npz), or any folder of
    /// meshes (PLY, OBJ; a subfolder's name is its meshes' category), each brought into the
    /// unit sphere before it is scanned.
    #[arg(long)]
    pub data: PathBuf,
    /// The input: sparse or incomplete scans, or clean (dense clean surface samples: the VAE's
    /// own quality).
    #[arg(long, value_enum, default_value_t = BenchInput::Sparse)]
    pub mode: BenchInput,
    /// Comma-separated: gg-langevin, map, dps, daps, encoder; poisson (screened Poisson with
    /// normals from the points), igr and diffcd (a network fitted to the scan alone, with
    /// IGR's or DiffCD's loss), which need no model; sphere (a trivial reference).
    #[arg(long, value_delimiter = ',', default_value = "encoder,map,dps,daps,gg-langevin", value_parser = method_parser(|_| true))]
    pub samplers: Vec<Method>,
    /// Shapes per category (the first in id order; 0: all).
    #[arg(long, default_value_t = 5)]
    pub per_category: usize,
    /// Output folder; an interrupted run resumes from it.
    #[arg(short, long, visible_alias = "output", default_value = "bench")]
    pub out: PathBuf,
    /// The settings of every sampler (DPS keeps its own noise levels and step size).
    #[command(flatten)]
    pub settings: SamplerArgs,
    #[command(flatten)]
    pub extras: ExtrasArgs,
    /// Base seed of scans and samplers.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    #[command(flatten)]
    pub mesh: MeshArgs,
    /// Shapes reconstructed at the same time (default: the number of cores).
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Shapes in the picture grid.
    #[arg(long, default_value_t = 4)]
    pub pictures: usize,
    #[command(flatten)]
    pub model: ModelArgs,
}

#[derive(Debug, Args)]
pub struct DemoArgs {
    /// Output folder: scan.ply, mesh.ply, ground_truth.ply, report.json and demo.png.
    #[arg(short, long, visible_alias = "output", default_value = "demo")]
    pub out: PathBuf,
    /// The category of the held-out shape.
    #[arg(long, value_enum, default_value_t = Category::Chair)]
    pub category: Category,
    /// Which held-out (test split) shape of the category.
    #[arg(long, default_value_t = 0)]
    pub index: usize,
    /// The kind of scan (incomplete: the cosine schedule; sparse: the constant one).
    #[arg(long, value_enum, default_value_t = ScanMode::Incomplete)]
    pub mode: ScanMode,
    #[command(flatten)]
    pub settings: SamplerArgs,
    #[command(flatten)]
    pub mesh: MeshArgs,
    #[command(flatten)]
    pub model: ModelArgs,
    /// Seed of the scan and the sampler.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
}
