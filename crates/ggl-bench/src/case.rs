//! One case: a shape's input cloud, one method's reconstruction of it, and the metrics
//! against the ground truth.

use std::time::Instant;

use ggl_core::io::{Shape, read_point_cloud, write_point_cloud};
use ggl_core::marching_cubes::{GridSpec, extract_dense};
use ggl_core::math::{Point3, Real};
use ggl_core::metrics::{chamfer, sample_for_metrics};
use ggl_core::rng::{derive_seed, seeded};
use ggl_core::sampler::{Overrides, SamplerKind};
use ggl_core::sampling::sample_surface;
use ggl_core::scan::{ScanConfig, scan_mesh};
use ggl_core::surface::{PoissonConfig, poisson_reconstruct};
use ggl_core::{Normalization, PointCloud, TriMesh};
use ggl_model::fit::{IgrFitConfig, reconstruct_igr};
use ggl_model::latent::LatentModel;
use ggl_model::reconstruct::{ReconstructConfig, reconstruct};

use crate::config::{BenchConfig, BenchInput, CaseResult, Method};
use crate::dataset::{BenchShape, GroundTruth};
use crate::guard::catch_panic;
use crate::layout::{RunLayout, mkdirs};
use crate::{BenchError, Result};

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
        return Err(BenchError::NoScan {
            id: shape.id.clone(),
        });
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
        .ok_or_else(|| ggl_core::Error::InvalidGeometry("the point cloud is empty".into()))?;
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
            Ok(reconstruct_igr(cloud, &fit, cfg.resolution, &mut |_, _| {})?.0)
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
            let mut rc = ReconstructConfig::new(cfg.input.settings(), kind, &overrides)?;
            rc.seed = derive_seed(cfg.seed, &format!("bench-sampler/{}", shape.id));
            rc.resolution = cfg.resolution;
            let r = reconstruct(model, cloud, &rc, 0, &mut |_| {})?;
            result.per_step_s = r.timings.per_step_s;
            Ok(r.mesh)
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
