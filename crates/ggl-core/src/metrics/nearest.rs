use kiddo::{ImmutableKdTree, SquaredEuclidean};
use rayon::prelude::*;

use crate::math::{Point3, Real};

/// Nearest-neighbour queries against a fixed set of points (a k-d tree from kiddo).
pub struct NearestNeighbors {
    tree: ImmutableKdTree<Real, 3>,
}

impl NearestNeighbors {
    /// Index `points` (must not be empty).
    pub fn new(points: &[Point3]) -> Self {
        let entries: Vec<[Real; 3]> = points.iter().map(|p| [p.x, p.y, p.z]).collect();
        NearestNeighbors {
            tree: ImmutableKdTree::new_from_slice(&entries).expect("points to index"),
        }
    }

    /// For each query, the index of the nearest indexed point and the distance to it.
    pub fn nearest(&self, queries: &[Point3]) -> Vec<(usize, Real)> {
        queries
            .par_iter()
            .with_min_len(1024)
            .map(|q| {
                let r = self
                    .tree
                    .query(&[q.x, q.y, q.z])
                    .nearest_one::<SquaredEuclidean<Real>>()
                    .execute();
                (r.item as usize, r.distance.sqrt())
            })
            .collect()
    }
}
