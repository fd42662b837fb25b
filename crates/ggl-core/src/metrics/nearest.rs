use std::sync::Arc;

use kiddo::{ImmutableKdTree, SquaredEuclidean};
use rayon::prelude::*;

use crate::error::{Error, Result};
use crate::math::{Point3, Real};

/// Nearest-neighbour queries against a fixed set of points (a k-d tree from kiddo).
#[derive(Clone)]
pub struct NearestNeighbors {
    tree: Arc<ImmutableKdTree<Real, 3>>,
    len: usize,
}

impl std::fmt::Debug for NearestNeighbors {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("NearestNeighbors")
            .field("points", &self.len)
            .finish()
    }
}

impl NearestNeighbors {
    /// Index `points`; an empty set, which has no nearest point to give, is an error.
    pub fn new(points: &[Point3]) -> Result<Self> {
        if points.is_empty() {
            return Err(Error::InvalidGeometry(
                "cannot index an empty point set for nearest-neighbour queries".into(),
            ));
        }
        let entries: Vec<[Real; 3]> = points.iter().map(|p| [p.x, p.y, p.z]).collect();
        let tree = ImmutableKdTree::new_from_slice(&entries).map_err(|e| {
            Error::InvalidGeometry(format!("cannot index {} points: {e}", points.len()))
        })?;
        Ok(NearestNeighbors {
            tree: Arc::new(tree),
            len: points.len(),
        })
    }

    /// The index of the indexed point nearest to `q`, and its distance.
    #[inline]
    pub fn nearest_one(&self, q: &Point3) -> (usize, Real) {
        let r = self
            .tree
            .query(&[q.x, q.y, q.z])
            .nearest_one::<SquaredEuclidean<Real>>()
            .execute();
        (r.item as usize, r.distance.sqrt())
    }

    /// The `k` indexed points nearest to `q` (fewer if fewer are indexed), nearest first, with
    /// their distances.
    pub fn nearest_k(&self, q: &Point3, k: usize) -> Vec<(usize, Real)> {
        let Some(k) = std::num::NonZeroUsize::new(k.min(self.len)) else {
            return Vec::new();
        };
        let mut found: Vec<(usize, Real)> = self
            .tree
            .query(&[q.x, q.y, q.z])
            .nearest_n::<SquaredEuclidean<Real>>(k)
            .execute()
            .into_iter()
            .map(|r| (r.item as usize, r.distance.sqrt()))
            .collect();
        found.sort_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)));
        found
    }

    /// How many points are indexed.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Always false: an empty set cannot be indexed.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// For each query, the index of the nearest indexed point and the distance to it.
    pub fn nearest(&self, queries: &[Point3]) -> Vec<(usize, Real)> {
        queries
            .par_iter()
            .with_min_len(1024)
            .map(|q| self.nearest_one(q))
            .collect()
    }
}
