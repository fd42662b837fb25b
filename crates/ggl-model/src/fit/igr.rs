//! IGR (Gropp et al. 2020, eq. 2): fit an [`SdfNet`] to one point cloud, no learned prior,
//!
//! `loss = mean_i |f(x_i)| + tau mean_i |grad f(x_i) - n_i| + lambda E_x (|grad f(x)| - 1)^2`,
//!
//! the normal term only when the fit has normals (the cloud's own or, by default, estimated
//! from its points and oriented as screened Poisson does: [`FitNormals`]), the eikonal
//! expectation over the cloud's points jittered by each one's distance to its `k`-th neighbour
//! (IGR: the 50th) and over uniform points of the box `[-1, 1]^3`.
//!
//! Each step's points are split over [`IgrFitConfig::shards`] threads, each differentiating
//! its share of the loss on its own fork of the network; the gradients are summed in shard
//! order, so a fit is the same from run to run.

use std::time::Instant;

use burn::module::Module;
use burn::optim::AdamConfig;
use burn::tensor::{Device, Tensor, TensorData};
use ggl_core::marching_cubes::{GridSpec, HierarchicalConfig, extract_hierarchical};
use ggl_core::math::{Point3, Real, Vector3};
use ggl_core::metrics::NearestNeighbors;
use ggl_core::rng::{derive_seed, seeded};
use ggl_core::surface::normals::oriented_normals;
use ggl_core::{Normalization, PointCloud, TriMesh};
use rand::RngExt;
use rand::seq::index::sample as sample_indices;
use rand_distr::{Distribution, StandardNormal};
use rayon::prelude::*;
use serde::Serialize;

use crate::device::default_device;
use crate::fit::config::{FitNormals, IgrFitConfig};
use crate::fit::diffcd::{project_to_zero_set, surface_to_scan_weights, tensor2};
use crate::fit::net::SdfNet;
use crate::train::session::sharded;
use crate::{ModelError, Result};

/// What a fit did.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct IgrFitReport {
    /// Steps taken.
    pub steps: usize,
    /// `(step, loss, surface term, eikonal term)` every 50 steps and at the end.
    pub trace: Vec<(usize, f32, f32, f32)>,
    /// DiffCD's surface-to-scan distance at the same steps (empty for IGR).
    pub surface_to_scan: Vec<f32>,
    /// The normal term's normals: `"input"`, `"estimated"` or `"none"`.
    pub normals: &'static str,
    /// Seconds of fitting.
    pub fit_s: f64,
    /// Seconds of meshing.
    pub mesh_s: f64,
}

/// The least number of points a fit takes.
pub const MIN_FIT_POINTS: usize = 100;

/// Each point's distance to its `k`-th nearest other point.
fn local_spread(points: &[Point3], k: usize) -> Result<Vec<Real>> {
    let nn = NearestNeighbors::new(points)?;
    let k = k.min(points.len() - 1).max(1);
    Ok(points
        .iter()
        .map(|p| {
            nn.nearest_k(p, k + 1)
                .last()
                .map_or(0.0, |&(_, d)| d)
                .max(1e-4)
        })
        .collect())
}

/// The normals of the normal term, as `config.normals` says, and which they are.
fn fit_normals(
    cloud: &PointCloud,
    config: &IgrFitConfig,
) -> Result<(Option<Vec<Vector3>>, &'static str)> {
    if config.tau == 0.0 {
        return Ok((None, "none"));
    }
    Ok(match (config.normals, &cloud.normals) {
        (FitNormals::Off, _) | (FitNormals::Input, None) => (None, "none"),
        (_, Some(n)) => (Some(n.clone()), "input"),
        (FitNormals::Estimate, None) => (
            Some(oriented_normals(
                &cloud.points,
                config.normal_neighbors,
                config.off_plane_penalty,
                &config.visibility,
            )?),
            "estimated",
        ),
    })
}

/// One step's points: the cloud's (indices `idx` and positions), the eikonal points (the
/// cloud's jittered, then the uniform ones) and, for DiffCD, the eikonal points moved onto
/// the zero set.
struct StepPoints {
    idx: Vec<usize>,
    surface: Vec<Point3>,
    eikonal: Vec<Point3>,
    zero_set: Vec<Point3>,
}

/// The range of shard `k` of `shards` over `len` items.
fn share(len: usize, k: usize, shards: usize) -> std::ops::Range<usize> {
    len * k / shards..len * (k + 1) / shards
}

/// Fit a network to `cloud`, given in the unit-sphere frame; `on_step(step, loss)` after each
/// step. Returns the network on the plain (non-recording) device.
pub fn fit_igr(
    cloud: &PointCloud,
    config: &IgrFitConfig,
    device: &Device,
    on_step: &mut dyn FnMut(usize, f32),
) -> Result<(SdfNet, IgrFitReport)> {
    config.validate()?;
    let pts = &cloud.points;
    // Too few points, non-finite ones, or all on one line or plane: no surface to fit.
    ggl_core::surface::normals::check_cloud(pts, MIN_FIT_POINTS)?;
    let started = Instant::now();
    let (normals, normals_from) = fit_normals(cloud, config)?;
    let spread = local_spread(pts, config.jitter_neighbor)?;
    let diffcd = config.surface_to_scan > 0.0;
    let scan_index = if diffcd {
        Some(NearestNeighbors::new(pts)?)
    } else {
        None
    };
    let plain = default_device();
    let mut to_scan_trace = Vec::new();
    let mut net = SdfNet::new(&config.net, device)?;
    let mut optim = AdamConfig::new().init();
    let mut rng = seeded(derive_seed(config.seed, "igr-fit"));
    let n = config.points.min(pts.len());
    let uniform = (config.points as f32 * config.uniform_fraction).round() as usize;
    let shards = config.shards.clamp(1, n);
    let mut trace = Vec::new();
    for step in 0..config.steps {
        let idx = sample_indices(&mut rng, pts.len(), n).into_vec();
        let surface: Vec<Point3> = idx.iter().map(|&i| pts[i]).collect();
        let mut eikonal: Vec<Point3> = idx
            .iter()
            .map(|&i| {
                let s = spread[i];
                let mut g = || -> Real { StandardNormal.sample(&mut rng) };
                pts[i] + Vector3::new(g(), g(), g()) * s
            })
            .collect();
        eikonal.extend((0..uniform).map(|_| {
            Point3::new(
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
            )
        }));
        // DiffCD: the eikonal points moved onto the current zero set, on the threads in turn.
        let zero_set = if diffcd {
            let valid = net.valid();
            let chunk = eikonal.len().div_ceil(shards).max(1);
            eikonal
                .par_chunks(chunk)
                .map(|c| project_to_zero_set(&valid, c, config.newton_steps, &plain))
                .collect::<Vec<_>>()
                .concat()
        } else {
            Vec::new()
        };
        let batch = StepPoints {
            idx,
            surface,
            eikonal,
            zero_set,
        };
        let index = scan_index.as_ref();
        let normals = normals.as_deref();
        let grads = sharded(&net, shards, |net, k| {
            shard_loss(net, &batch, k, shards, pts, normals, index, config, device)
        })?;
        let l = grads.total as f32;
        if !l.is_finite() {
            return Err(ModelError::Diverged(format!(
                "the IGR fit diverged at step {step}; lower the learning rate"
            )));
        }
        if step % 50 == 0 || step + 1 == config.steps {
            trace.push((step, l, grads.parts[0] as f32, grads.parts[1] as f32));
            if diffcd {
                to_scan_trace.push(grads.parts[2] as f32);
            }
        }
        let lr = config.lr * 0.5f64.powf(step as f64 / config.lr_half_life as f64);
        net = optim.step(lr, net, grads.grads);
        on_step(step, l);
    }
    let report = IgrFitReport {
        steps: config.steps,
        trace,
        surface_to_scan: to_scan_trace,
        normals: normals_from,
        fit_s: started.elapsed().as_secs_f64(),
        mesh_s: 0.0,
    };
    Ok((net.valid(), report))
}

/// Shard `k`'s part of a step's loss (eq. 2, with DiffCD's and SIREN's terms when they are
/// on), each term's sum over the shard's points divided by the count over the whole step, so
/// that the shards add up to the step's loss; with its parts: the surface term, the eikonal
/// term and DiffCD's surface-to-scan distance (0 without it).
#[allow(clippy::too_many_arguments)]
fn shard_loss(
    net: &SdfNet,
    batch: &StepPoints,
    k: usize,
    shards: usize,
    pts: &[Point3],
    normals: Option<&[Vector3]>,
    scan_index: Option<&NearestNeighbors>,
    config: &IgrFitConfig,
    device: &Device,
) -> Result<(Tensor<1>, Vec<Tensor<1>>)> {
    let (n, m) = (batch.surface.len(), batch.eikonal.len());
    let (s, e) = (share(n, k, shards), share(m, k, shards));
    let z = share(batch.zero_set.len(), k, shards);
    let (ns, ne) = (s.len(), e.len());
    // One pass over the shard's three sets: the cloud's points, the eikonal points, the zero set.
    let mut all = batch.surface[s.clone()].to_vec();
    all.extend_from_slice(&batch.eikonal[e.clone()]);
    all.extend_from_slice(&batch.zero_set[z.clone()]);
    let (f, grad) = net.forward_with_gradient(tensor2(&all, device));
    let on_surface = f.clone().slice(0..ns).abs().sum().div_scalar(n as f32);
    let norm = grad
        .clone()
        .powi_scalar(2)
        .sum_dim(1)
        .sqrt()
        .squeeze_dim::<1>(1);
    let eikonal = norm
        .slice(ns..ns + ne)
        .sub_scalar(1.0)
        .powi_scalar(2)
        .sum()
        .div_scalar(m as f32);
    let mut loss = on_surface.clone() + eikonal.clone().mul_scalar(config.lambda);
    let mut distance = 0.0;
    if let Some(index) = scan_index {
        let y = &batch.zero_set[z];
        let total = batch.zero_set.len();
        let (term, d) = surface_to_scan_term(&f, &grad, y, ns + ne, total, pts, index, config);
        loss = loss + term.mul_scalar(config.surface_to_scan);
        distance = d;
    }
    // SIREN's off-surface term on the uniform points, the eikonal points from `n` on.
    let uniform = m - n;
    let u = e.start.max(n)..e.end.max(n);
    if config.mu > 0.0 && !u.is_empty() {
        let rows = ns + u.start - e.start..ns + u.end - e.start;
        let off = f
            .clone()
            .slice(rows)
            .abs()
            .mul_scalar(-config.alpha)
            .exp()
            .sum()
            .div_scalar(uniform as f32);
        loss = loss + off.mul_scalar(config.mu);
    }
    if let Some(normals) = normals {
        let target: Vec<Point3> = batch.idx[s]
            .iter()
            .map(|&i| Point3::from(normals[i]))
            .collect();
        let diff = grad.slice(0..ns) - tensor2(&target, device);
        let term = diff
            .powi_scalar(2)
            .sum_dim(1)
            .sqrt()
            .sum()
            .div_scalar(n as f32);
        loss = loss + term.mul_scalar(config.tau);
    }
    let distance = Tensor::<1>::from_data(TensorData::new(vec![distance], [1]), device);
    Ok((loss, vec![on_surface, eikonal, distance]))
}

/// DiffCD's surrogate `mean_j c_j f(y_j)` over the zero-set points `y` (rows from `start` of
/// the pass's values `f` and gradients `grad`; the mean over all `total` of the step's), the
/// points whose Newton residual is above the tolerance left out; and these points' share of
/// the surface-to-scan distance.
#[allow(clippy::too_many_arguments)]
fn surface_to_scan_term(
    f: &Tensor<1>,
    grad: &Tensor<2>,
    y: &[Point3],
    start: usize,
    total: usize,
    points: &[Point3],
    index: &NearestNeighbors,
    config: &IgrFitConfig,
) -> (Tensor<1>, f32) {
    let end = start + y.len();
    let fy = f.clone().slice(start..end);
    let values = fy.clone().into_data().try_to_vec::<f32>().expect("f32");
    let g = grad.clone().slice(start..end);
    let g = g.into_data().try_to_vec::<f32>().expect("f32");
    let (c, distance) =
        surface_to_scan_weights(y, &values, &g, config.newton_tolerance, points, index);
    let m = total.max(1) as f32;
    let c = Tensor::<1>::from_data(TensorData::new(c, [y.len()]), &fy.device());
    ((fy * c).sum().div_scalar(m), distance * y.len() as f32 / m)
}

/// The zero level set of a fitted network over `[-1, 1]^3`, by hierarchical marching cubes.
pub fn mesh_net(net: &SdfNet, resolution: usize) -> Result<TriMesh> {
    let device = default_device();
    let oracle = |p: &[Point3]| net.evaluate(p, &device);
    let hier = HierarchicalConfig {
        band: 2.0,
        ..Default::default()
    };
    let (mesh, _) = extract_hierarchical(&GridSpec::cube(resolution), &oracle, &hier)?;
    if mesh.triangles.is_empty() {
        return Err(ModelError::NoSurface(
            "the fitted field has no zero level set inside [-1, 1]^3".into(),
        ));
    }
    Ok(mesh)
}

/// IGR end to end: bring `cloud` (any frame) into the unit sphere, fit, mesh at `resolution`,
/// map the mesh back.
pub fn reconstruct_igr(
    cloud: &PointCloud,
    config: &IgrFitConfig,
    resolution: usize,
    on_step: &mut dyn FnMut(usize, f32),
) -> Result<(TriMesh, IgrFitReport)> {
    let frame = Normalization::unit_sphere(&cloud.points).ok_or_else(|| {
        ModelError::InvalidInput("the point cloud is empty or all its points coincide".into())
    })?;
    let unit = PointCloud {
        points: cloud
            .points
            .iter()
            .map(|p| frame.normalize_point(p))
            .collect(),
        normals: cloud.normals.clone(),
    };
    let device = crate::device::autodiff_device();
    let (net, mut report) = fit_igr(&unit, config, &device, on_step)?;
    let t = Instant::now();
    let mesh = mesh_net(&net, resolution)?;
    report.mesh_s = t.elapsed().as_secs_f64();
    Ok((mesh.denormalized(&frame), report))
}
