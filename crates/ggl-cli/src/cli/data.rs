//! The arguments of the data commands (`data prepare|synth|import-furniture|signs`), and of
//! `scan`, `render` and `eval`.

use std::path::PathBuf;

use clap::Args;
use clap::builder::PossibleValuesParser;
use ggl_core::dataset::furniture::FURNITURE_CATEGORIES;
use ggl_core::scan::ScanMode;
use ggl_core::synth::{Category, Split};

use crate::cli::shared::MeshArgs;

#[derive(Debug, Args)]
pub struct ImportFurnitureArgs {
    /// A folder holding an unpacked library (PluginFurnitureCatalog.properties and the models),
    /// as COLLECTION=FOLDER; repeat for several libraries.
    #[arg(long = "library", required = true, value_name = "COLLECTION=FOLDER", value_parser = library)]
    pub libraries: Vec<(String, PathBuf)>,
    /// Output folder: OUT/<category>/<collection>-<id>.ply and OUT/index.json.
    #[arg(short, long, visible_alias = "output")]
    pub out: PathBuf,
    /// Keep only these categories, comma-separated; all by default.
    #[arg(long, value_delimiter = ',', value_parser = PossibleValuesParser::new(FURNITURE_CATEGORIES))]
    pub categories: Vec<String>,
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
    /// The categories, comma-separated, or all.
    #[arg(long, value_delimiter = ',', default_value = "all", value_parser = categories)]
    pub category: Vec<Categories>,
    /// Shapes per category.
    #[arg(long)]
    pub count: usize,
    /// Base seed; with the category, split and index it names each shape.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Output folder: one PLY per shape under OUT/<category>/, and OUT/index.json.
    #[arg(short, long, visible_alias = "output")]
    pub out: PathBuf,
    /// The split (the splits never share a shape).
    #[arg(long, value_enum, default_value_t = Split::Train)]
    pub split: Split,
    #[command(flatten)]
    pub mesh: MeshArgs,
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
    #[arg(long, value_delimiter = ',')]
    pub labels: Option<Vec<String>>,
    /// The PNG to write.
    #[arg(short, long, visible_alias = "output")]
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
    #[arg(short, long, visible_alias = "output")]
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
    /// Extra points just outside the surface in the narrow gaps between parts (between a
    /// chair's slats, legs and stretchers, around a car's wheels), per mesh; training draws
    /// them with `gap_points`. A mesh with few gaps gets fewer (16 candidates are tried per
    /// point). 0: none.
    #[arg(long, default_value_t = 0)]
    pub gap: usize,
    /// Extra points just inside the surface in thin parts (slats, legs, thin plates), per
    /// mesh; training draws them with `thin_points`. 0: none.
    #[arg(long, default_value_t = 0)]
    pub thin: usize,
    /// Standard deviation of the gap and thin-part points' offsets.
    #[arg(long, default_value_t = 0.02)]
    pub narrow_std: f32,
    /// A gap or a part narrower than about twice this counts: the ball of this radius
    /// touching the surface from that side holds other surface.
    #[arg(long, default_value_t = 0.04)]
    pub narrow_radius: f32,
}

#[derive(Debug, Args)]
pub struct NormalsArgs {
    /// The point cloud (PLY, XYZ, NPY, NPZ, OBJ); normals it carries are replaced.
    #[arg(short, long)]
    pub input: PathBuf,
    /// The cloud with its normals (PLY, XYZ or NPY).
    #[arg(short, long, visible_alias = "out")]
    pub output: PathBuf,
    /// Neighbours of each point for its normal and its orientation.
    #[arg(long, default_value_t = 30)]
    pub neighbors: usize,
    /// Penalty on orienting a normal from a neighbour that lies off its tangent plane (across
    /// a thin part); 0 is Hoppe's minimum spanning tree alone.
    #[arg(long, default_value_t = 1.0)]
    pub off_plane_penalty: f32,
    /// Virtual cameras around the cloud whose views flip the normals they see from their other
    /// side (the far face of a thin part that the spanning tree gave the near face's side); 0
    /// orients by the spanning tree alone.
    #[arg(long, default_value_t = 64)]
    pub visibility_views: usize,
    /// Least share of the views behind a point that must see it for its normal to flip.
    #[arg(long, default_value_t = 0.4)]
    pub visibility_min_seen: f32,
}

#[derive(Debug, Args)]
pub struct ScanArgs {
    /// The mesh to scan (PLY, OBJ), in any frame and scale.
    #[arg(short, long)]
    pub input: PathBuf,
    /// The kind of scan.
    #[arg(long, value_enum)]
    pub mode: ScanMode,
    /// The point cloud to write (PLY, XYZ or NPY), in the mesh's frame.
    #[arg(short, long, visible_alias = "output")]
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

/// `COLLECTION=FOLDER` of `--library`.
fn library(spec: &str) -> Result<(String, PathBuf), String> {
    match spec.split_once('=') {
        Some((c, f)) if !c.is_empty() && !f.is_empty() => Ok((c.to_string(), PathBuf::from(f))),
        Some(("", _)) => Err("the collection name is empty".into()),
        _ => Err("expected COLLECTION=FOLDER".into()),
    }
}

/// One value of `data synth --category`: a category, or all of them.
#[derive(Clone, Debug)]
pub struct Categories(pub Vec<Category>);

fn categories(s: &str) -> Result<Categories, String> {
    if s == "all" {
        return Ok(Categories(Category::ALL.to_vec()));
    }
    s.parse::<Category>()
        .map(|c| Categories(vec![c]))
        .map_err(|e| format!("{e}, or all"))
}
