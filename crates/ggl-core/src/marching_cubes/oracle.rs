use rayon::prelude::*;
use serde::Serialize;

use crate::error::{Error, Result};
use crate::math::{Point3, Real};

/// Something that returns signed distance values (negative inside) for a batch of points.
///
/// Closures `Fn(&[Point3]) -> Vec<Real>` implement it, and so does a neural decoder.
pub trait SdfOracle: Sync {
    /// One value per point, in order.
    fn evaluate(&self, points: &[Point3]) -> Vec<Real>;

    /// Largest batch to hand to [`SdfOracle::evaluate`] at once.
    fn batch_size(&self) -> usize {
        16_384
    }

    /// Whether batches may be evaluated on several threads at once (an oracle that
    /// parallelises internally says no).
    fn parallel_batches(&self) -> bool {
        true
    }
}

impl<F> SdfOracle for F
where
    F: Fn(&[Point3]) -> Vec<Real> + Sync,
{
    fn evaluate(&self, points: &[Point3]) -> Vec<Real> {
        self(points)
    }
}

/// What a meshing run did.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct MeshingStats {
    /// Cells per axis of the final grid.
    pub resolution: usize,
    /// Points at which the oracle was evaluated.
    pub evaluated_points: usize,
    /// Points a dense grid of the same resolution evaluates.
    pub dense_points: usize,
    /// Grid levels visited (1 for a dense grid).
    pub levels: usize,
}

impl MeshingStats {
    /// Evaluated points as a fraction of the dense grid's.
    pub fn evaluated_fraction(&self) -> f64 {
        self.evaluated_points as f64 / self.dense_points.max(1) as f64
    }
}

/// Evaluate `oracle` at `points` in batches, checking that every value is finite.
pub(crate) fn evaluate_all(oracle: &dyn SdfOracle, points: &[Point3]) -> Result<Vec<Real>> {
    let batch = oracle.batch_size().max(1);
    let run = |chunk: &[Point3]| -> Result<Vec<Real>> {
        let v = oracle.evaluate(chunk);
        if v.len() != chunk.len() {
            return Err(Error::InvalidArgument(format!(
                "signed distance oracle returned {} values for {} points",
                v.len(),
                chunk.len()
            )));
        }
        if let Some(i) = v.iter().position(|x| !x.is_finite()) {
            let p = chunk[i];
            return Err(Error::InvalidGeometry(format!(
                "signed distance is {} at ({}, {}, {})",
                v[i], p.x, p.y, p.z
            )));
        }
        Ok(v)
    };
    let parts: Vec<Vec<Real>> = if oracle.parallel_batches() {
        points.par_chunks(batch).map(run).collect::<Result<_>>()?
    } else {
        points.chunks(batch).map(run).collect::<Result<_>>()?
    };
    Ok(parts.concat())
}
