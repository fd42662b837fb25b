//! A virtual range scanner: the two kinds of benchmark input of the paper.
//!
//! *Sparse*: a few time-of-flight scans from random viewpoints around the object (as in
//! Points2Surf's BlenSor set-up: a regular grid of rays per scan, Gaussian noise along each
//! ray), merged in the object's frame, so density varies and occluded parts have no points.
//! *Incomplete*: a sparse scan cut by a random plane; a point at distance `d` beyond it
//! survives with probability `exp(-d / tau)`, so the cut has a soft edge and the far side is
//! empty.

use rand::RngExt;
use rand_distr::{Distribution, Normal, StandardNormal};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::math::{Point3, Real, Vector3};
use crate::query::MeshSdf;
use crate::rng::{derive_seed, seeded};
use crate::sampling::sample_surface;
use crate::shape::{PointCloud, TriMesh};

/// Which kind of scan.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
#[serde(rename_all = "lowercase")]
pub enum ScanMode {
    /// Merged range scans from a few viewpoints (the samplers' constant-sigma settings; on the
    /// command line also `constant`).
    #[cfg_attr(feature = "clap", value(alias = "constant"))]
    Sparse,
    /// A sparse scan with a region cut away by a plane (the samplers' cosine schedule; on the
    /// command line also `cosine`).
    #[cfg_attr(feature = "clap", value(alias = "cosine"))]
    Incomplete,
}

impl ScanMode {
    /// The lowercase name.
    pub fn name(self) -> &'static str {
        match self {
            ScanMode::Sparse => "sparse",
            ScanMode::Incomplete => "incomplete",
        }
    }
}

impl std::fmt::Display for ScanMode {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// Settings of the virtual scanner. Defaults follow Points2Surf's scanner (docs/REFERENCE.md).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ScanConfig {
    /// Sparse or incomplete.
    pub mode: ScanMode,
    /// Number of scans merged. Default 5.
    pub scans: usize,
    /// Noise std along each ray, as a fraction of the object's size (the diameter of its
    /// bounding sphere). Default 0.01.
    pub noise: Real,
    /// Rays per scan, horizontally. Default 176.
    pub rays_x: usize,
    /// Rays per scan, vertically. Default 144.
    pub rays_y: usize,
    /// Horizontal field of view in degrees. Default 43.6.
    pub fov_x_deg: Real,
    /// Vertical field of view in degrees. Default 34.6.
    pub fov_y_deg: Real,
    /// Camera distance from the object's centre, in bounding-sphere radii. Default 4.
    pub distance: Real,
    /// Least fraction of the surface beyond the cut plane. Default 0.2.
    pub cut_min: Real,
    /// Largest fraction of the surface beyond the cut plane. Default 0.5.
    pub cut_max: Real,
    /// Decay length of the cut's soft edge, as a fraction of the object's size. Default 0.02.
    pub tau: Real,
}

impl Default for ScanConfig {
    fn default() -> Self {
        ScanConfig {
            mode: ScanMode::Sparse,
            scans: 5,
            noise: 0.01,
            rays_x: 176,
            rays_y: 144,
            fov_x_deg: 43.6,
            fov_y_deg: 34.6,
            distance: 4.0,
            cut_min: 0.2,
            cut_max: 0.5,
            tau: 0.02,
        }
    }
}

/// One scanner position.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Viewpoint {
    /// Where the scanner is.
    pub eye: Point3,
    /// Its viewing direction (towards the object's centre).
    pub forward: Vector3,
    /// Its up direction.
    pub up: Vector3,
    /// Rays of this scan that hit the object.
    pub hits: usize,
}

/// The plane of an incomplete scan: points with `normal · p > offset` are beyond it.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct CutPlane {
    /// Unit normal, pointing into the removed side.
    pub normal: Vector3,
    /// Offset along the normal.
    pub offset: Real,
    /// Fraction of the object's surface beyond the plane (drawn in `[cut_min, cut_max]`).
    pub surface_fraction_beyond: Real,
    /// Decay length of the soft edge, in the mesh's units.
    pub tau: Real,
}

/// Everything drawn for one scan, for its JSON record.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ScanRecord {
    /// The settings.
    pub config: ScanConfig,
    /// The seed.
    pub seed: u64,
    /// Centre and radius of the object's bounding sphere (mesh units).
    pub center: Point3,
    /// Radius of the bounding sphere; the object's size is twice this.
    pub radius: Real,
    /// Noise std in mesh units.
    pub noise_std: Real,
    /// The scanner positions.
    pub viewpoints: Vec<Viewpoint>,
    /// The cut, for incomplete scans.
    pub plane: Option<CutPlane>,
    /// Points of the merged scans before the cut.
    pub points_before_cut: usize,
    /// Points written.
    pub points: usize,
}

fn random_unit<R: rand::Rng + ?Sized>(rng: &mut R) -> Vector3 {
    loop {
        let v = Vector3::new(
            StandardNormal.sample(rng),
            StandardNormal.sample(rng),
            StandardNormal.sample(rng),
        );
        if let Some(u) = v.try_normalize(1e-6) {
            return u;
        }
    }
}

/// Scan `mesh` (in its own frame, at any scale). Returns the points, in the mesh's frame,
/// and what was drawn.
pub fn scan_mesh(
    mesh: &TriMesh,
    config: &ScanConfig,
    seed: u64,
) -> Result<(PointCloud, ScanRecord)> {
    if config.scans == 0 || config.rays_x == 0 || config.rays_y == 0 {
        return Err(Error::InvalidArgument(
            "scans and rays per scan must be positive".into(),
        ));
    }
    if !(config.noise >= 0.0 && config.noise.is_finite()) {
        return Err(Error::InvalidArgument(format!(
            "noise must be non-negative, got {}",
            config.noise
        )));
    }
    let cut_ok = 0.0 < config.cut_min && config.cut_min <= config.cut_max && config.cut_max < 1.0;
    if !cut_ok || config.tau.is_nan() || config.tau <= 0.0 {
        return Err(Error::InvalidArgument(
            "cut fractions must satisfy 0 < min <= max < 1, and tau > 0".into(),
        ));
    }
    let (_, frame) = mesh.normalized()?;
    let (center, radius) = (Point3::from(frame.center), frame.scale);
    let size = 2.0 * radius;
    let sdf = MeshSdf::new(mesh)?;
    let mut rng = seeded(seed);
    let noise_std = config.noise * size;
    let normal = Normal::new(0.0, noise_std.max(Real::MIN_POSITIVE)).expect("finite std");
    let tx = (config.fov_x_deg.to_radians() / 2.0).tan();
    let ty = (config.fov_y_deg.to_radians() / 2.0).tan();
    let mut points = Vec::new();
    let mut viewpoints = Vec::new();
    for _ in 0..config.scans {
        let dir = random_unit(&mut rng);
        let eye = center + dir * (config.distance * radius);
        let forward = -dir;
        let world_up = if forward.y.abs() < 0.95 {
            Vector3::y()
        } else {
            Vector3::x()
        };
        let right = forward.cross(&world_up).normalize();
        let up = right.cross(&forward);
        let far = (config.distance + 2.0) * radius;
        // Cast the ray grid in parallel; hits come back in ray order.
        let hits: Vec<Option<(Vector3, Real)>> = (0..config.rays_x * config.rays_y)
            .into_par_iter()
            .map(|r| {
                let (i, j) = (r % config.rays_x, r / config.rays_x);
                let u = 2.0 * (i as Real + 0.5) / config.rays_x as Real - 1.0;
                let v = 1.0 - 2.0 * (j as Real + 0.5) / config.rays_y as Real;
                let d = (forward + right * (u * tx) + up * (v * ty)).normalize();
                sdf.ray_cast(&eye, &d, far).map(|h| (d, h.t))
            })
            .collect();
        let mut count = 0;
        for (d, t) in hits.into_iter().flatten() {
            // Time-of-flight noise: along the ray.
            let e: Real = if noise_std > 0.0 {
                normal.sample(&mut rng)
            } else {
                0.0
            };
            points.push(eye + d * (t + e));
            count += 1;
        }
        viewpoints.push(Viewpoint {
            eye,
            forward,
            up,
            hits: count,
        });
    }
    let before = points.len();
    if before == 0 {
        return Err(Error::InvalidGeometry("no scanner ray hit the mesh".into()));
    }
    let plane = match config.mode {
        ScanMode::Sparse => None,
        ScanMode::Incomplete => {
            let n = random_unit(&mut rng);
            let fraction =
                config.cut_min + (config.cut_max - config.cut_min) * rng.random::<Real>();
            // The offset that puts `fraction` of the surface area beyond the plane.
            let mut srng = seeded(derive_seed(seed, "cut-plane-surface"));
            let surface = sample_surface(mesh, 20_000, &mut srng)?;
            let mut s: Vec<Real> = surface.points.iter().map(|p| n.dot(&p.coords)).collect();
            s.sort_by(|a, b| a.total_cmp(b));
            let k = (((1.0 - fraction) * s.len() as Real) as usize).min(s.len() - 1);
            let tau = config.tau * size;
            let plane = CutPlane {
                normal: n,
                offset: s[k],
                surface_fraction_beyond: fraction,
                tau,
            };
            points.retain(|p| {
                let d = n.dot(&p.coords) - plane.offset;
                // Draw for every point, so the stream does not depend on which are beyond.
                let u: Real = rng.random();
                d <= 0.0 || u < (-d / tau).exp()
            });
            Some(plane)
        }
    };
    if points.is_empty() {
        return Err(Error::InvalidGeometry(
            "the cut removed every scanned point".into(),
        ));
    }
    let record = ScanRecord {
        config: *config,
        seed,
        center,
        radius,
        noise_std,
        viewpoints,
        plane,
        points_before_cut: before,
        points: points.len(),
    };
    Ok((
        PointCloud {
            points,
            normals: None,
        },
        record,
    ))
}
