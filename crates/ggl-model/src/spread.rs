//! How much independent samples of a reconstruction disagree, vertex by vertex: where the
//! completion is uncertain.

use ggl_core::TriMesh;
use ggl_core::math::{Point3, Real};
use ggl_core::query::MeshSdf;
use serde::Serialize;

use crate::Result;

/// The mean spread of a mesh's vertices where the input has points and where it has none.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct SpreadSummary {
    /// A vertex counts as covered when an input point lies within this distance.
    pub radius: Real,
    /// The mean spread of the covered vertices (0 when there are none).
    pub covered: Real,
    /// The mean spread of the others (0 when there are none).
    pub uncovered: Real,
    /// How many vertices are covered.
    pub covered_vertices: usize,
    /// How many are not.
    pub uncovered_vertices: usize,
}

/// Split `spread` (one value per vertex of `mesh`) by whether an `input` point lies within
/// `radius` of the vertex: what the scan shows should be certain, what it misses need not be.
pub fn spread_summary(
    mesh: &TriMesh,
    spread: &[Real],
    input: &[Point3],
    radius: Real,
) -> Result<SpreadSummary> {
    let nn = ggl_core::metrics::NearestNeighbors::new(input)?;
    let (mut sums, mut counts) = ([0.0f64; 2], [0usize; 2]);
    for ((_, d), s) in nn.nearest(&mesh.vertices).into_iter().zip(spread) {
        let k = usize::from(d > radius);
        sums[k] += *s as f64;
        counts[k] += 1;
    }
    let mean = |k: usize| (sums[k] / counts[k].max(1) as f64) as Real;
    Ok(SpreadSummary {
        radius,
        covered: mean(0),
        uncovered: mean(1),
        covered_vertices: counts[0],
        uncovered_vertices: counts[1],
    })
}

/// For each vertex of `mesh`, its mean distance to the surfaces of `others`: where the
/// samples disagree, the completion is uncertain.
pub fn vertex_spread(mesh: &TriMesh, others: &[TriMesh]) -> Result<Vec<Real>> {
    let mut spread = vec![0.0; mesh.vertices.len()];
    if others.is_empty() {
        return Ok(spread);
    }
    for o in others {
        let sdf = MeshSdf::new(o)?;
        for (s, d) in spread.iter_mut().zip(sdf.distances(&mesh.vertices)) {
            *s += d / others.len() as Real;
        }
    }
    Ok(spread)
}
