use rand::seq::index::sample as sample_indices;
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::io::Shape;
use crate::math::Real;
use crate::metrics::NearestNeighbors;
use crate::rng::{derive_seed, seeded};
use crate::sampling::sample_surface;
use crate::shape::PointCloud;

/// How shapes are compared.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct MetricsConfig {
    /// Points sampled on each shape (a mesh is sampled; a cloud is subsampled). Paper: 30,000.
    pub samples: usize,
    /// Seed of the sampling.
    pub seed: u64,
    /// Distance under which a point counts as matched for the F-score. Default 0.02.
    pub fscore_threshold: Real,
}

impl Default for MetricsConfig {
    fn default() -> Self {
        MetricsConfig {
            samples: 30_000,
            seed: 0,
            fscore_threshold: 0.02,
        }
    }
}

/// Distances between a predicted and a ground-truth shape.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ShapeMetrics {
    /// Chamfer distance ×100: `0.5 * (mean_p min_q |p-q| + mean_q min_p |q-p|) * 100`.
    pub cd_x100: f64,
    /// Chamfer angle in degrees: the same symmetric mean of `acos |n_p · n_q|` over nearest
    /// neighbours; `None` when a side has no normals.
    pub ca_deg: Option<f64>,
    /// F-score at the threshold: harmonic mean of precision and recall.
    pub fscore: f64,
    /// Fraction of predicted points within the threshold of the ground truth.
    pub precision: f64,
    /// Fraction of ground-truth points within the threshold of the prediction.
    pub recall: f64,
    /// Symmetric mean of squared nearest distances (not ×100).
    pub cd_squared: f64,
    /// Largest nearest distance in either direction.
    pub hausdorff: f64,
}

/// One direction of the comparison: mean distance, mean angle, fraction within the
/// threshold, mean squared distance, largest distance.
fn one_way(
    from: &PointCloud,
    to: &PointCloud,
    index: &NearestNeighbors,
    threshold: Real,
) -> (f64, Option<f64>, f64, f64, f64) {
    let nn = index.nearest(&from.points);
    let n = nn.len() as f64;
    let mut sum = 0.0f64;
    let mut sum_sq = 0.0f64;
    let mut within = 0usize;
    let mut max = 0.0f64;
    for &(_, d) in &nn {
        let d = d as f64;
        sum += d;
        sum_sq += d * d;
        max = max.max(d);
        within += (d < threshold as f64) as usize;
    }
    let angle = match (&from.normals, &to.normals) {
        (Some(nf), Some(nt)) => {
            let s: f64 = nn
                .iter()
                .enumerate()
                .map(|(i, &(j, _))| {
                    let a = nf[i].try_normalize(0.0);
                    let b = nt[j].try_normalize(0.0);
                    match (a, b) {
                        (Some(a), Some(b)) => (a.dot(&b).abs().min(1.0) as f64).acos().to_degrees(),
                        // A zero normal carries no direction: count it as the worst case.
                        _ => 90.0,
                    }
                })
                .sum();
            Some(s / n)
        }
        _ => None,
    };
    (sum / n, angle, within as f64 / n, sum_sq / n, max)
}

/// Compare two point sets (with normals, for the Chamfer angle).
pub fn chamfer(pred: &PointCloud, gt: &PointCloud, fscore_threshold: Real) -> Result<ShapeMetrics> {
    if pred.is_empty() || gt.is_empty() {
        return Err(Error::InvalidGeometry(
            "cannot compare an empty point set".into(),
        ));
    }
    let pred_index = NearestNeighbors::new(&pred.points)?;
    let gt_index = NearestNeighbors::new(&gt.points)?;
    let (d_pg, a_pg, precision, s_pg, h_pg) = one_way(pred, gt, &gt_index, fscore_threshold);
    let (d_gp, a_gp, recall, s_gp, h_gp) = one_way(gt, pred, &pred_index, fscore_threshold);
    let fscore = if precision + recall > 0.0 {
        2.0 * precision * recall / (precision + recall)
    } else {
        0.0
    };
    Ok(ShapeMetrics {
        cd_x100: 0.5 * (d_pg + d_gp) * 100.0,
        ca_deg: a_pg.zip(a_gp).map(|(a, b)| 0.5 * (a + b)),
        fscore,
        precision,
        recall,
        cd_squared: 0.5 * (s_pg + s_gp),
        hausdorff: h_pg.max(h_gp),
    })
}

/// The points a shape contributes to the metrics: `n` area-weighted samples with face normals
/// for a mesh, `n` points drawn without replacement for a cloud (which needs at least `n`).
pub fn sample_for_metrics(shape: &Shape, n: usize, seed: u64) -> Result<PointCloud> {
    let mut rng = seeded(seed);
    match shape {
        Shape::Mesh(m) => sample_surface(m, n, &mut rng),
        Shape::Points(c) => {
            if c.len() < n {
                return Err(Error::InvalidGeometry(format!(
                    "point cloud has {} points, fewer than the {n} samples asked for",
                    c.len()
                )));
            }
            if c.len() == n {
                return Ok(c.clone());
            }
            let idx = sample_indices(&mut rng, c.len(), n);
            Ok(PointCloud {
                points: idx.iter().map(|i| c.points[i]).collect(),
                normals: c
                    .normals
                    .as_ref()
                    .map(|nr| idx.iter().map(|i| nr[i]).collect()),
            })
        }
    }
}

/// Sample both shapes as [`MetricsConfig`] says and compare them (the prediction with the
/// seed `derive_seed(seed, "pred")`, the ground truth with `derive_seed(seed, "gt")`).
pub fn evaluate_shapes(pred: &Shape, gt: &Shape, config: &MetricsConfig) -> Result<ShapeMetrics> {
    let p = sample_for_metrics(pred, config.samples, derive_seed(config.seed, "pred"))?;
    let g = sample_for_metrics(gt, config.samples, derive_seed(config.seed, "gt"))?;
    chamfer(&p, &g, config.fscore_threshold)
}
