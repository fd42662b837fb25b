use crate::error::Result;
use crate::marching_cubes::oracle::evaluate_all;
use crate::marching_cubes::{GridSpec, MeshingStats, SdfOracle, polygonize_grid};
use crate::math::Point3;
use crate::shape::TriMesh;

/// Evaluate `oracle` at every point of `grid` and extract its zero level set.
pub fn extract_dense(grid: &GridSpec, oracle: &dyn SdfOracle) -> Result<(TriMesh, MeshingStats)> {
    grid.validate()?;
    let points = grid_points(grid);
    let values = evaluate_all(oracle, &points)?;
    let mesh = polygonize_grid(grid, &values);
    Ok((
        mesh,
        MeshingStats {
            resolution: grid.resolution,
            evaluated_points: points.len(),
            dense_points: points.len(),
            levels: 1,
        },
    ))
}

/// The points of `grid`, in the order [`polygonize_grid`] expects values.
pub fn grid_points(grid: &GridSpec) -> Vec<Point3> {
    let n = grid.points_per_axis();
    let mut points = Vec::with_capacity(n * n * n);
    for k in 0..n {
        for j in 0..n {
            for i in 0..n {
                points.push(grid.point(i, j, k));
            }
        }
    }
    points
}
