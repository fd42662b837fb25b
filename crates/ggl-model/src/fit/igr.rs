//! IGR (Gropp et al. 2020, eq. 2): fit an [`SdfNet`] to one point cloud, no learned prior,
//!
//! `loss = mean_i |f(x_i)| + tau mean_i |grad f(x_i) - n_i| + lambda E_x (|grad f(x)| - 1)^2`,
//!
//! the normal term only when the cloud has normals, the eikonal expectation over the cloud's
//! points jittered by each one's distance to its `k`-th neighbour (IGR: the 50th) and over
//! uniform points of the box `[-1, 1]^3`.

use std::time::Instant;

use burn::module::Module;
use burn::optim::{AdamConfig, GradientsParams};
use burn::tensor::{Device, Tensor, TensorData};
use ggl_core::marching_cubes::{GridSpec, HierarchicalConfig, extract_hierarchical};
use ggl_core::math::{Point3, Real, Vector3};
use ggl_core::metrics::NearestNeighbors;
use ggl_core::rng::{derive_seed, seeded};
use ggl_core::{Normalization, PointCloud, TriMesh};
use rand::RngExt;
use rand::seq::index::sample as sample_indices;
use rand_distr::{Distribution, StandardNormal};
use serde::{Deserialize, Serialize};

use crate::device::default_device;
use crate::fit::diffcd::{project_to_zero_set, surface_to_scan_weights, tensor2};
use crate::fit::net::{SdfNet, SdfNetConfig};
use crate::{ModelError, Result};

/// Settings of an IGR fit. IGR's own: 100 000 steps of 16 384 points, Adam at 0.005 halved
/// every 2000 steps; the defaults are a budget of about a minute on a 2-core CPU.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct IgrFitConfig {
    /// The network.
    pub net: SdfNetConfig,
    /// Adam steps. Default 1000.
    pub steps: usize,
    /// Adam's learning rate at the start (IGR: 0.005).
    pub lr: f64,
    /// Steps over which the learning rate halves (IGR: 2000).
    pub lr_half_life: usize,
    /// Cloud points per step (IGR: 16 384). Default 1024.
    pub points: usize,
    /// Weight lambda of the eikonal term (IGR: 0.1).
    pub lambda: f32,
    /// Weight tau of the normal term (IGR: 1), used when the cloud has normals.
    pub tau: f32,
    /// The neighbour whose distance is a point's jitter for the eikonal samples (IGR: 50).
    pub jitter_neighbor: usize,
    /// Uniform eikonal points per step, as a fraction of `points` (IGR: 1/8).
    pub uniform_fraction: f32,
    /// Weight of an off-surface term `mean exp(-alpha |f|)` on the uniform points, which
    /// pushes the zero set away from where there are no points (SIREN's; not IGR's, 0).
    pub mu: f32,
    /// Its sharpness alpha (SIREN: 100).
    pub alpha: f32,
    /// Weight of DiffCD's surface-to-scan term, the mean distance from the zero set to the
    /// cloud ([`crate::fit::diffcd`]): 0 for IGR, 1 for DiffCD (the symmetric Chamfer
    /// distance, both halves weighted alike).
    pub surface_to_scan: f32,
    /// Newton steps that move the eikonal points onto the zero set for that term. Default 2.
    pub newton_steps: usize,
    /// Zero-set points whose last Newton residual `|f| / |grad f|` is above this are not
    /// on the surface yet and are left out of the term. Default 0.02.
    pub newton_tolerance: f32,
    /// Seed of the points drawn at each step.
    pub seed: u64,
}

impl Default for IgrFitConfig {
    fn default() -> Self {
        IgrFitConfig {
            net: SdfNetConfig::default(),
            steps: 1000,
            lr: 0.005,
            lr_half_life: 2000,
            points: 1024,
            lambda: 0.1,
            tau: 1.0,
            jitter_neighbor: 50,
            uniform_fraction: 0.125,
            mu: 0.0,
            alpha: 100.0,
            surface_to_scan: 0.0,
            newton_steps: 2,
            newton_tolerance: 0.02,
            seed: 0,
        }
    }
}

impl IgrFitConfig {
    /// DiffCD's fit: IGR's with the surface-to-scan term at weight 1.
    pub fn diffcd() -> Self {
        IgrFitConfig {
            surface_to_scan: 1.0,
            ..Default::default()
        }
    }
}

impl IgrFitConfig {
    /// Refuse settings that cannot fit.
    pub fn validate(&self) -> Result<()> {
        self.net.validate()?;
        let bad = |m: &str| Err(ModelError::InvalidSetting(format!("IGR fit: {m}")));
        if self.steps == 0 || self.points == 0 {
            return bad("steps and points must be at least 1");
        }
        if !(self.lr.is_finite() && self.lr > 0.0) || self.lr_half_life == 0 {
            return bad("the learning rate and its half-life must be positive");
        }
        if !(self.lambda >= 0.0
            && self.tau >= 0.0
            && self.lambda.is_finite()
            && self.tau.is_finite())
        {
            return bad("lambda and tau must be finite and non-negative");
        }
        if !(0.0..=4.0).contains(&self.uniform_fraction) || self.jitter_neighbor == 0 {
            return bad("uniform_fraction must be in 0..=4 and jitter_neighbor at least 1");
        }
        if !(self.surface_to_scan >= 0.0 && self.surface_to_scan.is_finite()) {
            return bad("the surface-to-scan weight must be finite and non-negative");
        }
        if self.surface_to_scan > 0.0
            && (self.newton_steps == 0
                || !(self.newton_tolerance.is_finite() && self.newton_tolerance > 0.0))
        {
            return bad(
                "the surface-to-scan term needs at least 1 Newton step and a positive tolerance",
            );
        }
        Ok(())
    }
}

/// What a fit did.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct IgrFitReport {
    /// Steps taken.
    pub steps: usize,
    /// `(step, loss, surface term, eikonal term)` every 50 steps and at the end.
    pub trace: Vec<(usize, f32, f32, f32)>,
    /// DiffCD's surface-to-scan distance at the same steps (empty for IGR).
    pub surface_to_scan: Vec<f32>,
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
    let mut trace = Vec::new();
    for step in 0..config.steps {
        let idx = sample_indices(&mut rng, pts.len(), n).into_vec();
        let surface: Vec<Point3> = idx.iter().map(|&i| pts[i]).collect();
        let mut eik: Vec<Point3> = idx
            .iter()
            .map(|&i| {
                let s = spread[i];
                let mut g = || -> Real { StandardNormal.sample(&mut rng) };
                pts[i] + Vector3::new(g(), g(), g()) * s
            })
            .collect();
        eik.extend((0..uniform).map(|_| {
            Point3::new(
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
            )
        }));
        // DiffCD: the eikonal points moved onto the current zero set.
        let zero_set = if diffcd {
            project_to_zero_set(&net.valid(), &eik, config.newton_steps, &plain)
        } else {
            Vec::new()
        };
        // One pass over all three sets: the cloud's points, the eikonal points, the zero set.
        let (e_start, z_start) = (n, n + eik.len());
        let mut all = surface;
        all.extend_from_slice(&eik);
        all.extend_from_slice(&zero_set);
        let (f, grad) = net.forward_with_gradient(tensor2(&all, device));
        let on_surface = f.clone().slice(0..n).abs().mean();
        let norm = grad
            .clone()
            .powi_scalar(2)
            .sum_dim(1)
            .sqrt()
            .squeeze_dim::<1>(1);
        let eikonal = norm
            .slice(e_start..z_start)
            .sub_scalar(1.0)
            .powi_scalar(2)
            .mean();
        let mut loss = on_surface.clone() + eikonal.clone().mul_scalar(config.lambda);
        let mut to_scan = None;
        if let Some(index) = &scan_index {
            let (loss_term, distance) =
                surface_to_scan_term(&f, &grad, &zero_set, z_start, pts, index, config);
            loss = loss + loss_term.mul_scalar(config.surface_to_scan);
            to_scan = Some(distance);
        }
        if config.mu > 0.0 && uniform > 0 {
            let off = f
                .clone()
                .slice(e_start + n..z_start)
                .abs()
                .mul_scalar(-config.alpha)
                .exp()
                .mean();
            loss = loss + off.mul_scalar(config.mu);
        }
        if let (Some(normals), true) = (&cloud.normals, config.tau > 0.0) {
            let target: Vec<Point3> = idx.iter().map(|&i| Point3::from(normals[i])).collect();
            let diff = grad.slice(0..n) - tensor2(&target, device);
            let term = diff.powi_scalar(2).sum_dim(1).sqrt().mean();
            loss = loss + term.mul_scalar(config.tau);
        }
        let value = |t: &Tensor<1>| t.clone().into_scalar::<f32>();
        let l = value(&loss);
        if !l.is_finite() {
            return Err(ModelError::Diverged(format!(
                "the IGR fit diverged at step {step}; lower the learning rate"
            )));
        }
        if step % 50 == 0 || step + 1 == config.steps {
            trace.push((step, l, value(&on_surface), value(&eikonal)));
            to_scan_trace.extend(to_scan);
        }
        let lr = config.lr * 0.5f64.powf(step as f64 / config.lr_half_life as f64);
        let grads = GradientsParams::from_grads(loss.backward(), &net);
        net = optim.step(lr, net, grads);
        on_step(step, l);
    }
    let report = IgrFitReport {
        steps: config.steps,
        trace,
        surface_to_scan: to_scan_trace,
        fit_s: started.elapsed().as_secs_f64(),
        mesh_s: 0.0,
    };
    Ok((net.valid(), report))
}

/// DiffCD's surrogate `mean_j c_j f(y_j)` over the zero-set points `y` (rows from `start` of
/// the pass's values `f` and gradients `grad`), the points whose Newton residual is above the
/// tolerance left out; and the surface-to-scan distance.
fn surface_to_scan_term(
    f: &Tensor<1>,
    grad: &Tensor<2>,
    y: &[Point3],
    start: usize,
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
    let m = y.len().max(1) as f32;
    let c = Tensor::<1>::from_data(TensorData::new(c, [y.len()]), &fy.device());
    ((fy * c).sum().div_scalar(m), distance)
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
