//! Training shapes and the random batches drawn from them.

use std::path::{Path, PathBuf};

use ggl_core::dataset::TrainingSample;
use ggl_core::math::Point3;
use rand::RngExt;
use rand::seq::index::sample as sample_indices;
use rand_distr::{Distribution, Exp, StandardNormal};
use serde::{Deserialize, Serialize};

use crate::vae::fps_queries;
use crate::{ModelError, Result};

/// The prepared shapes of a folder (every `.npz` below it; the first folder level under it
/// names the class, as `ggl data synth` and `ggl data prepare` lay them out).
pub struct ShapeSet {
    /// The samples, sorted by path.
    pub samples: Vec<TrainingSample>,
    /// Their files.
    pub paths: Vec<PathBuf>,
    /// Class index of each sample (into `classes`).
    pub class_of: Vec<usize>,
    /// Class names (sorted).
    pub classes: Vec<String>,
}

fn collect_npz(dir: &Path, out: &mut Vec<PathBuf>) -> Result<()> {
    let entries = std::fs::read_dir(dir).map_err(|e| ModelError::Io {
        path: dir.into(),
        source: e,
    })?;
    for entry in entries {
        let path = entry
            .map_err(|e| ModelError::Io {
                path: dir.into(),
                source: e,
            })?
            .path();
        if path.is_dir() {
            collect_npz(&path, out)?;
        } else if path.extension().and_then(|e| e.to_str()) == Some("npz") {
            out.push(path);
        }
    }
    Ok(())
}

impl ShapeSet {
    /// Load every `.npz` training sample below `dir`.
    pub fn load(dir: &Path) -> Result<Self> {
        let mut paths = Vec::new();
        collect_npz(dir, &mut paths)?;
        paths.sort();
        if paths.is_empty() {
            return Err(ModelError::RunFolder(format!(
                "{}: no .npz training samples (make them with `ggl data prepare`)",
                dir.display()
            )));
        }
        let class_name = |p: &Path| -> String {
            let rel = p.strip_prefix(dir).unwrap_or(p);
            let mut comps = rel.components();
            match (comps.next(), comps.next()) {
                (Some(first), Some(_)) => first.as_os_str().to_string_lossy().into_owned(),
                _ => "all".to_string(),
            }
        };
        let mut classes: Vec<String> = paths.iter().map(|p| class_name(p)).collect();
        classes.sort();
        classes.dedup();
        let class_of = paths
            .iter()
            .map(|p| classes.binary_search(&class_name(p)).unwrap_or(0))
            .collect();
        let samples = paths
            .iter()
            .map(|p| TrainingSample::read_npz(p).map_err(ModelError::from))
            .collect::<Result<Vec<_>>>()?;
        Ok(ShapeSet {
            samples,
            paths,
            class_of,
            classes,
        })
    }
}

/// How VAE batches are drawn. Counts follow docs/REFERENCE.md.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct BatchConfig {
    /// Input surface points per shape (reference 2048).
    pub input_points: usize,
    /// Uniform volume query points per shape (reference 1024).
    pub volume_points: usize,
    /// Near-surface query points per shape (reference 1024).
    pub near_points: usize,
    /// Extra near-surface query points per shape drawn from its gap points (`ggl data prepare
    /// --gap`: just outside the surface in the narrow gaps between parts), counted in the
    /// near-surface term with the others; a shape that has none gets ordinary near-surface
    /// points instead. Default 0.
    pub gap_points: usize,
    /// Extra near-surface query points per shape drawn from its thin-part points (`ggl data
    /// prepare --thin`: just inside the surface of thin parts), after the gap points and
    /// counted with them. Default 0.
    pub thin_points: usize,
    /// Surface query points per shape (reference: the input points; default 1024).
    pub surface_points: usize,
    /// Of the volume and near-surface points, how many per shape also carry the eikonal term
    /// (its spatial gradient costs about 3 evaluations). Default 512.
    pub eikonal_points: usize,
    /// Of the surface points, how many per shape also carry the normal term (the field's
    /// gradient matched to the surface normal, IGR's `‖∇f(x) − n(x)‖`; it costs as the
    /// eikonal points do). Default 0.
    pub normal_points: usize,
    /// Mean of the exponential distribution of the per-shape input noise std (unit-sphere
    /// frame). Default 0.005; 0 turns noise off.
    pub noise_std_mean: f32,
    /// Probability that a shape's input gets outliers. Default 0.5.
    pub outlier_probability: f64,
    /// Largest fraction of input points replaced by uniform outliers in `[-2, 2]^3`. Default 0.05.
    pub outlier_fraction_max: f32,
}

impl Default for BatchConfig {
    fn default() -> Self {
        BatchConfig {
            input_points: 2048,
            volume_points: 1024,
            near_points: 1024,
            gap_points: 0,
            thin_points: 0,
            surface_points: 1024,
            eikonal_points: 512,
            normal_points: 0,
            noise_std_mean: 0.005,
            outlier_probability: 0.5,
            outlier_fraction_max: 0.05,
        }
    }
}

/// One shape's part of a batch, as flat `xyz` arrays.
pub struct ShapeBatch {
    /// `[input_points * 3]`
    pub input: Vec<f32>,
    /// `[tokens * 3]`: farthest-point sample of the input.
    pub queries: Vec<f32>,
    /// Query points `[(volume + near + gap + thin + surface) * 3]`.
    pub points: Vec<f32>,
    /// Their target signed distances (0 on the surface).
    pub sdf: Vec<f32>,
    /// The outward normals of the surface points (the last `surface_points` of `points`),
    /// `[surface_points * 3]`.
    pub normals: Vec<f32>,
}

fn pick<R: rand::Rng + ?Sized>(rng: &mut R, len: usize, n: usize) -> Vec<usize> {
    if n <= len {
        sample_indices(rng, len, n).into_vec()
    } else {
        (0..n).map(|_| rng.random_range(0..len)).collect()
    }
}

fn push(out: &mut Vec<f32>, p: &Point3) {
    out.extend_from_slice(&[p.x, p.y, p.z]);
}

/// Draw the encoder's input for one shape: surface points with noise and outliers.
pub fn draw_input<R: rand::Rng + ?Sized>(
    s: &TrainingSample,
    cfg: &BatchConfig,
    augment: bool,
    rng: &mut R,
) -> Vec<Point3> {
    let idx = pick(rng, s.surface_points.len(), cfg.input_points);
    let mut pts: Vec<Point3> = idx.iter().map(|&i| s.surface_points[i]).collect();
    if augment {
        if cfg.noise_std_mean > 0.0 {
            let std: f32 = Exp::new(1.0 / cfg.noise_std_mean)
                .expect("positive rate")
                .sample(rng);
            for p in &mut pts {
                for k in 0..3 {
                    let e: f32 = StandardNormal.sample(rng);
                    p[k] += std * e;
                }
            }
        }
        if rng.random::<f64>() < cfg.outlier_probability {
            let frac: f32 = rng.random::<f32>() * cfg.outlier_fraction_max;
            let n = (frac * pts.len() as f32) as usize;
            for i in pick(rng, pts.len(), n.min(pts.len())) {
                pts[i] = Point3::new(
                    rng.random_range(-2.0..2.0),
                    rng.random_range(-2.0..2.0),
                    rng.random_range(-2.0..2.0),
                );
            }
        }
    }
    pts
}

/// Draw one shape's VAE batch.
pub fn draw_shape_batch<R: rand::Rng + ?Sized>(
    s: &TrainingSample,
    cfg: &BatchConfig,
    tokens: usize,
    rng: &mut R,
) -> Result<ShapeBatch> {
    let input_pts = draw_input(s, cfg, true, rng);
    let queries = fps_queries(&input_pts, tokens)?;
    let mut input = Vec::with_capacity(input_pts.len() * 3);
    for p in &input_pts {
        push(&mut input, p);
    }
    let mut points = Vec::new();
    let mut sdf = Vec::new();
    for i in pick(rng, s.volume_points.len(), cfg.volume_points) {
        push(&mut points, &s.volume_points[i]);
        sdf.push(s.volume_sdf[i]);
    }
    for i in pick(rng, s.near_points.len(), cfg.near_points) {
        push(&mut points, &s.near_points[i]);
        sdf.push(s.near_sdf[i]);
    }
    // Drawn only when asked for, so that runs without them keep their random stream. A shape
    // without such points gets near-surface points in their place.
    for (count, narrow, narrow_sdf) in [
        (cfg.gap_points, &s.gap_points, &s.gap_sdf),
        (cfg.thin_points, &s.thin_points, &s.thin_sdf),
    ] {
        if count == 0 {
            continue;
        }
        let (from, from_sdf) = if narrow.is_empty() {
            (&s.near_points, &s.near_sdf)
        } else {
            (narrow, narrow_sdf)
        };
        for i in pick(rng, from.len(), count) {
            push(&mut points, &from[i]);
            sdf.push(from_sdf[i]);
        }
    }
    let mut normals = Vec::with_capacity(cfg.surface_points * 3);
    for i in pick(rng, s.surface_points.len(), cfg.surface_points) {
        push(&mut points, &s.surface_points[i]);
        sdf.push(0.0);
        let n = s.surface_normals[i];
        normals.extend_from_slice(&[n.x, n.y, n.z]);
    }
    Ok(ShapeBatch {
        input,
        queries,
        points,
        sdf,
        normals,
    })
}
