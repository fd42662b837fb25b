//! Normals of a bare point cloud: estimated by PCA over each point's nearest neighbours and
//! oriented consistently along a minimum spanning tree (Hoppe et al. 1992, as Open3D's
//! `orient_normals_consistent_tangent_plane` and PCL do).

use std::cmp::Reverse;
use std::collections::BinaryHeap;

use nalgebra::{Matrix3, SymmetricEigen};
use rayon::prelude::*;

use crate::error::{Error, Result};
use crate::math::{Point3, Real, Vector3};
use crate::metrics::NearestNeighbors;
use crate::surface::visibility::{VisibilityConfig, flip_by_visibility, median_spacing};

/// Each point's `k` nearest neighbours (itself excluded), nearest first, with distances.
pub fn knn_graph(points: &[Point3], k: usize) -> Result<Vec<Vec<(usize, Real)>>> {
    let nn = NearestNeighbors::new(points)?;
    Ok(points
        .par_iter()
        .enumerate()
        .map(|(i, p)| {
            let mut found = nn.nearest_k(p, k + 1);
            found.retain(|&(j, _)| j != i);
            found.truncate(k);
            found
        })
        .collect())
}

/// The direction of least spread of `points` (the eigenvector of the smallest eigenvalue of
/// their covariance) and the three eigenvalues, smallest first.
pub fn principal_normal<'a>(points: impl Iterator<Item = &'a Point3>) -> (Vector3, [f64; 3]) {
    let pts: Vec<[f64; 3]> = points
        .map(|p| [p.x as f64, p.y as f64, p.z as f64])
        .collect();
    let n = pts.len().max(1) as f64;
    let mut mean = [0f64; 3];
    for p in &pts {
        (0..3).for_each(|a| mean[a] += p[a] / n);
    }
    let mut cov = Matrix3::<f64>::zeros();
    for p in &pts {
        let d = nalgebra::Vector3::new(p[0] - mean[0], p[1] - mean[1], p[2] - mean[2]);
        cov += d * d.transpose() / n;
    }
    let eig = SymmetricEigen::new(cov);
    let mut order = [0usize, 1, 2];
    order.sort_by(|&a, &b| eig.eigenvalues[a].total_cmp(&eig.eigenvalues[b]));
    let v = eig.eigenvectors.column(order[0]);
    (
        Vector3::new(v[0] as Real, v[1] as Real, v[2] as Real).normalize(),
        order.map(|i| eig.eigenvalues[i].max(0.0)),
    )
}

/// An unoriented normal at every point: the direction of least spread of the point and its
/// neighbours in `graph` ([`knn_graph`]).
pub fn estimate_normals(points: &[Point3], graph: &[Vec<(usize, Real)>]) -> Vec<Vector3> {
    graph
        .par_iter()
        .enumerate()
        .map(|(i, nbrs)| {
            let (n, _) = principal_normal(
                std::iter::once(&points[i]).chain(nbrs.iter().map(|&(j, _)| &points[j])),
            );
            if n.iter().all(|v| v.is_finite()) {
                n
            } else {
                Vector3::z()
            }
        })
        .collect()
}

/// Flip `normals` so that neighbours agree: a minimum spanning tree over the symmetric
/// neighbour graph is grown from the highest point of each connected piece, whose normal is
/// made to point up (+z), and each point takes the side of its parent in the tree (Hoppe et
/// al. 1992).
///
/// An edge from point i to point j, `d` the unit direction between them, weighs
/// `1 - |n_i . n_j| + off_plane_penalty * max(|n_i . d|, |n_j . d|)`: Hoppe's weight (nearly
/// parallel neighbours first) plus a penalty for a neighbour that lies off the tangent planes.
/// A point on the other side of a thin part (a slat, a sheet, a table top) is such a
/// neighbour: its normal is antiparallel, so Hoppe's weight alone takes that edge among the
/// first and gives the far side the near side's orientation. With the penalty the tree
/// crosses a gap only where nothing else connects the two sides. 0 is Hoppe's weight alone;
/// [`crate::surface::poisson::PoissonConfig`]'s default is 1 (the README's "Screened Poisson"
/// has the measurements).
pub fn orient_normals(
    points: &[Point3],
    normals: &mut [Vector3],
    graph: &[Vec<(usize, Real)>],
    off_plane_penalty: Real,
) {
    let n = points.len();
    let mut adjacency: Vec<Vec<usize>> = graph
        .iter()
        .map(|nbrs| nbrs.iter().map(|&(j, _)| j).collect())
        .collect();
    for (i, nbrs) in graph.iter().enumerate() {
        for &(j, _) in nbrs {
            adjacency[j].push(i);
        }
    }
    for a in &mut adjacency {
        a.sort_unstable();
        a.dedup();
    }
    // Seeds in order of height, so that each piece starts at its highest point.
    let mut by_height: Vec<usize> = (0..n).collect();
    by_height.sort_by(|&a, &b| points[b].z.total_cmp(&points[a].z).then(a.cmp(&b)));
    let mut done = vec![false; n];
    let mut heap: BinaryHeap<Reverse<(OrderedWeight, usize, usize)>> = BinaryHeap::new();
    for seed in by_height {
        if done[seed] {
            continue;
        }
        if normals[seed].z < 0.0 {
            normals[seed] = -normals[seed];
        }
        done[seed] = true;
        let push = |heap: &mut BinaryHeap<_>, i: usize, normals: &[Vector3], done: &[bool]| {
            for &j in &adjacency[i] {
                if !done[j] {
                    let d = points[j] - points[i];
                    let len = d.norm();
                    let off = if len > 0.0 {
                        (normals[i].dot(&d).abs()).max(normals[j].dot(&d).abs()) / len
                    } else {
                        0.0
                    };
                    let w = 1.0 - normals[i].dot(&normals[j]).abs() + off_plane_penalty * off;
                    heap.push(Reverse((OrderedWeight(w), j, i)));
                }
            }
        };
        push(&mut heap, seed, normals, &done);
        while let Some(Reverse((_, j, parent))) = heap.pop() {
            if done[j] {
                continue;
            }
            if normals[j].dot(&normals[parent]) < 0.0 {
                normals[j] = -normals[j];
            }
            done[j] = true;
            push(&mut heap, j, normals, &done);
        }
    }
}

/// Normals for a bare cloud: checked ([`check_cloud`]), estimated over each point's
/// `neighbors` nearest ([`estimate_normals`]), oriented ([`orient_normals`] with
/// `off_plane_penalty`), the whole pointing outward from the cloud's highest point up, and then
/// flipped where views from around the cloud see them from their other side
/// ([`flip_by_visibility`]; `visibility.views == 0` skips it).
pub fn oriented_normals(
    points: &[Point3],
    neighbors: usize,
    off_plane_penalty: Real,
    visibility: &VisibilityConfig,
) -> Result<Vec<Vector3>> {
    visibility.validate()?;
    check_cloud(points, neighbors + 1)?;
    let graph = knn_graph(points, neighbors)?;
    let mut normals = estimate_normals(points, &graph);
    orient_normals(points, &mut normals, &graph, off_plane_penalty);
    flip_by_visibility(points, &mut normals, median_spacing(&graph), visibility)?;
    Ok(normals)
}

/// A weight with a total order, for the spanning tree's heap.
#[derive(Clone, Copy, Debug, PartialEq)]
struct OrderedWeight(Real);

impl Eq for OrderedWeight {}

impl PartialOrd for OrderedWeight {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for OrderedWeight {
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        self.0.total_cmp(&other.0)
    }
}

/// Check that a cloud can carry a surface: enough points, all finite, not all on one line or
/// plane (the smallest spread relative to the largest above `1e-6` in variance).
pub fn check_cloud(points: &[Point3], min_points: usize) -> Result<()> {
    if points.len() < min_points {
        return Err(Error::InvalidGeometry(format!(
            "{} points: a surface needs at least {min_points}",
            points.len()
        )));
    }
    if let Some(i) = points.iter().position(|p| !p.iter().all(|v| v.is_finite())) {
        return Err(Error::InvalidGeometry(format!(
            "point {i} is not finite ({}, {}, {})",
            points[i].x, points[i].y, points[i].z
        )));
    }
    let (_, ev) = principal_normal(points.iter());
    if points.iter().all(|p| *p == points[0]) || ev[2] <= 0.0 {
        return Err(Error::InvalidGeometry(
            "all points are the same point: no surface to reconstruct".into(),
        ));
    }
    if ev[1] <= 1e-6 * ev[2] {
        return Err(Error::InvalidGeometry(
            "all points lie on one line: no surface to reconstruct".into(),
        ));
    }
    if ev[0] <= 1e-6 * ev[2] {
        return Err(Error::InvalidGeometry(
            "all points lie in one plane: a closed surface cannot be reconstructed from them"
                .into(),
        ));
    }
    Ok(())
}
