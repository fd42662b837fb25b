//! The benchmark of the paper's Table 1 and its sampler ablation: scan held-out shapes,
//! reconstruct each with each sampler, compare with the ground truth (CD, CA), and lay the
//! numbers out as the paper does. Every case is written to its own file as it finishes, so an
//! interrupted run resumes where it stopped.

mod dataset;
mod guard;
mod report;

use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

use ggl_core::io::Shape;
use ggl_core::io::{
    read_mesh, read_point_cloud, write_json_atomically, write_mesh, write_point_cloud,
};
use ggl_core::marching_cubes::{GridSpec, extract_dense};
use ggl_core::math::{Point3, Real};
use ggl_core::metrics::{chamfer, sample_for_metrics};
use ggl_core::rng::{derive_seed, seeded};
use ggl_core::sampling::sample_surface;
use ggl_core::scan::{ScanConfig, scan_mesh};
use ggl_core::surface::{PoissonConfig, poisson_reconstruct};
use ggl_core::{Normalization, PointCloud, TriMesh};
use serde::{Deserialize, Serialize};

pub use dataset::{BenchShape, GroundTruth, Layout, load_shapes};
pub use report::{Cell, Row, Summary, grid_picture, summarize};

use crate::bench::guard::{catch_panic, into_inner, lock};
use crate::fit::{IgrFitConfig, reconstruct_igr};
use crate::latent::LatentModel;
use crate::reconstruct::{MIN_POINTS, reconstruct};
use crate::settings::{Overrides, SamplerKind, ScanMode, reconstruct_config};
use crate::{ModelError, Result};

/// The input of a benchmark.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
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

/// A row of the tables: a sampler, or a sphere (the trivial reference).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Method {
    /// One of the samplers.
    Sampler(SamplerKind),
    /// The sphere around the input's centre whose radius is the inputs' mean distance from it.
    Sphere,
    /// Screened Poisson reconstruction with its default settings and normals estimated from
    /// the points ([`ggl_core::surface::poisson_reconstruct`]): no learned model.
    Poisson,
    /// A network fitted to the input alone with IGR's loss and its defaults
    /// ([`crate::fit::reconstruct_igr`]): no learned model.
    Igr,
    /// The same fit with DiffCD's loss ([`crate::fit::IgrFitConfig::diffcd`]).
    DiffCd,
}

impl Method {
    /// Its name on the command line and in files.
    pub fn name(self) -> &'static str {
        match self {
            Method::Sampler(k) => k.name(),
            Method::Sphere => "sphere",
            Method::Poisson => "poisson",
            Method::Igr => "igr",
            Method::DiffCd => "diffcd",
        }
    }

    /// Parse a name.
    pub fn parse(s: &str) -> Result<Self> {
        match s {
            "sphere" => Ok(Method::Sphere),
            "poisson" => Ok(Method::Poisson),
            "igr" => Ok(Method::Igr),
            "diffcd" => Ok(Method::DiffCd),
            _ => s.parse().map(Method::Sampler),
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
    /// Points sampled on each surface for the metrics (docs/REFERENCE.md: 30,000).
    pub metric_points: usize,
    /// Points of a clean input.
    pub clean_points: usize,
    /// Shapes reconstructed at the same time.
    pub jobs: usize,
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

/// Where a run keeps its files: `out/<input>/{scans,meshes,cases}/`.
pub struct RunLayout {
    root: PathBuf,
}

impl RunLayout {
    /// The layout of `out` for `input`.
    pub fn new(out: &Path, input: BenchInput) -> Self {
        RunLayout {
            root: out.join(input.name()),
        }
    }
    /// The folder of this input.
    pub fn root(&self) -> &Path {
        &self.root
    }
    /// The input cloud of a shape.
    pub fn scan(&self, id: &str) -> PathBuf {
        self.root.join("scans").join(format!("{id}.ply"))
    }
    /// The mesh of a case.
    pub fn mesh(&self, id: &str, method: Method) -> PathBuf {
        self.root
            .join("meshes")
            .join(id)
            .join(format!("{}.ply", method.name()))
    }
    /// The result of a case.
    pub fn case(&self, id: &str, method: Method) -> PathBuf {
        self.root
            .join("cases")
            .join(id)
            .join(format!("{}.json", method.name()))
    }
}

fn mkdirs(path: &Path) -> Result<()> {
    if let Some(parent) = path.parent() {
        std::fs::create_dir_all(parent).map_err(|e| ModelError::Io {
            path: parent.into(),
            source: e,
        })?;
    }
    Ok(())
}

/// The input cloud of a shape: the data set's scan, or a scan of the ground truth with a
/// seed fixed by the base seed, the shape and the input kind (kept in the run folder).
pub fn input_cloud(
    shape: &BenchShape,
    cfg: &BenchConfig,
    layout: &RunLayout,
) -> Result<PointCloud> {
    if let Some(scan) = &shape.scan {
        return Ok(scan.clone());
    }
    let path = layout.scan(&shape.id);
    if path.is_file() {
        return Ok(read_point_cloud(&path)?);
    }
    let GroundTruth::Mesh(mesh) = &shape.gt else {
        return Err(ModelError::Invalid(format!(
            "{}: no scan and no mesh to scan",
            shape.id
        )));
    };
    let seed = derive_seed(
        cfg.seed,
        &format!("bench-input/{}/{}", cfg.input.name(), shape.id),
    );
    let cloud = match cfg.input {
        BenchInput::Clean => {
            let mut rng = seeded(seed);
            let c = sample_surface(mesh, cfg.clean_points, &mut rng)?;
            PointCloud::new(c.points, None)?
        }
        other => {
            let scan = ScanConfig {
                mode: other.settings(),
                ..Default::default()
            };
            scan_mesh(mesh, &scan, seed)?.0
        }
    };
    mkdirs(&path)?;
    write_point_cloud(&path, &cloud)?;
    Ok(cloud)
}

/// The sphere of [`Method::Sphere`], meshed in the cloud's frame.
fn sphere(cloud: &PointCloud, resolution: usize) -> Result<TriMesh> {
    let frame = Normalization::unit_sphere(&cloud.points)
        .ok_or_else(|| ModelError::Invalid("the point cloud is empty".into()))?;
    let pts: Vec<Point3> = cloud
        .points
        .iter()
        .map(|p| frame.normalize_point(p))
        .collect();
    let r = pts.iter().map(|p| p.coords.norm()).sum::<Real>() / pts.len() as Real;
    let field = |q: &[Point3]| -> Vec<Real> { q.iter().map(|p| p.coords.norm() - r).collect() };
    let (mesh, _) = extract_dense(&GridSpec::cube(resolution.min(128)), &field)?;
    Ok(mesh.denormalized(&frame))
}

fn metrics_seed(shape: &BenchShape, cfg: &BenchConfig) -> u64 {
    derive_seed(cfg.seed, &format!("bench-metrics/{}", shape.id))
}

/// The ground truth's side of the metrics, the same for every method of a shape.
pub fn ground_truth_points(shape: &BenchShape, cfg: &BenchConfig) -> Result<PointCloud> {
    let (n, seed) = (
        cfg.metric_points,
        derive_seed(metrics_seed(shape, cfg), "gt"),
    );
    Ok(match &shape.gt {
        GroundTruth::Mesh(m) => sample_surface(m, n, &mut seeded(seed))?,
        GroundTruth::Points(c) => {
            sample_for_metrics(&Shape::Points(c.clone()), n.min(c.len()), seed)?
        }
    })
}

/// Run one case (no files). `gt` is [`ground_truth_points`] of the shape, or why it failed.
pub fn run_case(
    model: &LatentModel,
    shape: &BenchShape,
    cloud: &PointCloud,
    gt: std::result::Result<&PointCloud, &str>,
    method: Method,
    cfg: &BenchConfig,
) -> (CaseResult, Option<TriMesh>) {
    let started = Instant::now();
    let mut result = CaseResult {
        id: shape.id.clone(),
        category: shape.category.clone(),
        method: method.name().into(),
        cd_x100: None,
        ca_deg: None,
        fscore: None,
        seconds: 0.0,
        per_step_s: 0.0,
        input_points: cloud.len(),
        error: None,
    };
    let what = format!("{} on {}", method.name(), shape.id);
    let mesh = catch_panic(&what, || match method {
        Method::Sphere => sphere(cloud, cfg.resolution),
        Method::Poisson => Ok(poisson_reconstruct(cloud, &PoissonConfig::default())?.0),
        Method::Igr | Method::DiffCd => {
            let base = if method == Method::DiffCd {
                IgrFitConfig::diffcd()
            } else {
                IgrFitConfig::default()
            };
            let fit = IgrFitConfig {
                seed: derive_seed(cfg.seed, &format!("bench-{}/{}", method.name(), shape.id)),
                ..base
            };
            reconstruct_igr(cloud, &fit, cfg.resolution, &mut |_, _| {}).map(|(m, _)| m)
        }
        Method::Sampler(kind) => {
            // DPS's 500 steps are its noise schedule rather than a budget, and its step size
            // is its own: keep them.
            let dps = kind == SamplerKind::Dps;
            let overrides = Overrides {
                steps: cfg.overrides.steps.filter(|_| !dps),
                lr: cfg.overrides.lr.filter(|_| !dps),
                ..cfg.overrides
            };
            reconstruct_config(cfg.input.settings(), kind, &overrides).and_then(|mut rc| {
                rc.seed = derive_seed(cfg.seed, &format!("bench-sampler/{}", shape.id));
                rc.resolution = cfg.resolution;
                let r = reconstruct(model, cloud, &rc, 0, &mut |_| {})?;
                result.per_step_s = r.timings.per_step_s;
                Ok(r.mesh)
            })
        }
    });
    result.seconds = started.elapsed().as_secs_f64();
    let mesh = match mesh {
        Ok(m) => m,
        Err(e) => {
            result.error = Some(e.to_string());
            return (result, None);
        }
    };
    let pred_seed = derive_seed(metrics_seed(shape, cfg), "pred");
    let metrics = gt.map_err(str::to_string).and_then(|g| {
        let p = sample_surface(&mesh, cfg.metric_points, &mut seeded(pred_seed))
            .map_err(|e| e.to_string())?;
        chamfer(&p, g, 0.02 * frame_size(g)).map_err(|e| e.to_string())
    });
    match metrics {
        Ok(m) => {
            result.cd_x100 = Some(m.cd_x100);
            result.ca_deg = m.ca_deg;
            result.fscore = Some(m.fscore);
        }
        Err(e) => result.error = Some(e),
    }
    (result, Some(mesh))
}

/// The F-score threshold scales with the shape: 0.02 of its bounding-sphere radius
/// (1 for ggl's unit-sphere shapes).
fn frame_size(gt: &PointCloud) -> Real {
    Normalization::unit_sphere(&gt.points).map_or(1.0, |f| f.scale)
}

/// Run every case of `shapes` x `cfg.methods` not already in the run folder, `cfg.jobs`
/// shapes at a time. `on_case(done, total, result)` reports each finished case (cases found
/// done count at once).
pub fn run_bench(
    model: &LatentModel,
    shapes: &[BenchShape],
    cfg: &BenchConfig,
    out: &Path,
    on_case: &(dyn Fn(usize, usize, &CaseResult) + Sync),
) -> Result<Vec<CaseResult>> {
    if cfg.methods.is_empty() {
        return Err(ModelError::Invalid("no samplers to run".into()));
    }
    let layout = RunLayout::new(out, cfg.input);
    check_settings(&layout, cfg)?;
    let total = shapes.len() * cfg.methods.len();
    let done = AtomicUsize::new(0);
    let next = AtomicUsize::new(0);
    let results: Mutex<Vec<CaseResult>> = Mutex::new(Vec::new());
    let failure: Mutex<Option<ModelError>> = Mutex::new(None);
    let work = || {
        loop {
            let i = next.fetch_add(1, Ordering::SeqCst);
            if i >= shapes.len() || lock(&failure).is_some() {
                return;
            }
            let shape = &shapes[i];
            let outcome = (|| -> Result<()> {
                let mut cloud: Option<PointCloud> = None;
                let mut gt: Option<std::result::Result<PointCloud, String>> = None;
                for &method in &cfg.methods {
                    let case_path = layout.case(&shape.id, method);
                    let result = if let Some(r) = read_case(&case_path)? {
                        r
                    } else {
                        let c = match &cloud {
                            Some(c) => c,
                            None => cloud.insert(input_cloud(shape, cfg, &layout)?),
                        };
                        if c.len() < MIN_POINTS {
                            return Err(ModelError::Invalid(format!(
                                "{}: the input has {} points",
                                shape.id,
                                c.len()
                            )));
                        }
                        let g = gt.get_or_insert_with(|| {
                            ground_truth_points(shape, cfg).map_err(|e| e.to_string())
                        });
                        let (r, mesh) = run_case(
                            model,
                            shape,
                            c,
                            g.as_ref().map_err(|e| e.as_str()),
                            method,
                            cfg,
                        );
                        if let Some(m) = mesh {
                            let p = layout.mesh(&shape.id, method);
                            mkdirs(&p)?;
                            write_mesh(&p, &m)?;
                        }
                        mkdirs(&case_path)?;
                        write_json_atomically(&case_path, &r)?;
                        r
                    };
                    let d = done.fetch_add(1, Ordering::SeqCst) + 1;
                    on_case(d, total, &result);
                    lock(&results).push(result);
                }
                Ok(())
            })();
            if let Err(e) = outcome {
                *lock(&failure) = Some(e);
                return;
            }
        }
    };
    std::thread::scope(|s| {
        for _ in 0..cfg.jobs.clamp(1, 64) {
            s.spawn(work);
        }
    });
    if let Some(e) = into_inner(failure) {
        return Err(e);
    }
    let mut results = into_inner(results);
    results.sort_by(|a, b| (&a.category, &a.id, &a.method).cmp(&(&b.category, &b.id, &b.method)));
    Ok(results)
}

/// Record the settings of a run folder, or check that a resumed run keeps them (the methods
/// and the number of jobs may change).
fn check_settings(layout: &RunLayout, cfg: &BenchConfig) -> Result<()> {
    let path = layout.root().join("settings.json");
    let key = |c: &BenchConfig| {
        serde_json::json!({
            "input": c.input,
            "overrides": c.overrides,
            "seed": c.seed,
            "resolution": c.resolution,
            "metric_points": c.metric_points,
            "clean_points": c.clean_points,
        })
    };
    if path.is_file() {
        let text = std::fs::read_to_string(&path).map_err(|e| ModelError::Io {
            path: path.clone(),
            source: e,
        })?;
        let mut old: serde_json::Value = serde_json::from_str(&text)
            .map_err(|e| ModelError::Invalid(format!("{}: {e}", path.display())))?;
        // Overrides added since the folder was made take their defaults.
        if let Some(o) = old.get_mut("overrides")
            && let Ok(parsed) = serde_json::from_value::<Overrides>(o.clone())
        {
            *o = serde_json::to_value(parsed).expect("serialisable");
        }
        if old != key(cfg) {
            return Err(ModelError::Invalid(format!(
                "{} was made with other settings ({old}); resume with those or use another output folder",
                path.display()
            )));
        }
        return Ok(());
    }
    mkdirs(&path)?;
    write_json_atomically(&path, &key(cfg))?;
    Ok(())
}

/// A case already in the run folder, if any.
fn read_case(path: &Path) -> Result<Option<CaseResult>> {
    if !path.is_file() {
        return Ok(None);
    }
    let text = std::fs::read_to_string(path).map_err(|e| ModelError::Io {
        path: path.into(),
        source: e,
    })?;
    serde_json::from_str(&text)
        .map(Some)
        .map_err(|e| ModelError::Invalid(format!("{}: {e}", path.display())))
}

/// The mesh of a finished case, if it was written.
pub fn case_mesh(layout: &RunLayout, id: &str, method: Method) -> Option<TriMesh> {
    read_mesh(&layout.mesh(id, method)).ok()
}
