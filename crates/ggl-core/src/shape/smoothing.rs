//! Taubin's lambda|mu smoothing of a triangle mesh: a low-pass filter on vertex positions that,
//! unlike plain Laplacian smoothing, keeps the mesh from shrinking.

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::math::{Point3, Real, Vector3};
use crate::shape::TriMesh;

/// Taubin smoothing: each iteration moves every vertex by `lambda` times the umbrella
/// Laplacian (the mean of its neighbours minus itself), then by `mu` times the new one.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct TaubinConfig {
    /// Iterations, each one shrinking and one inflating pass (0: the mesh as is).
    pub iterations: usize,
    /// The shrinking factor, in (0, 1). Default 0.5.
    pub lambda: Real,
    /// The inflating factor, negative with `|mu| > lambda`. Default -0.53 (pass-band 0.1).
    pub mu: Real,
}

impl Default for TaubinConfig {
    fn default() -> Self {
        TaubinConfig {
            iterations: 10,
            lambda: 0.5,
            mu: -0.53,
        }
    }
}

/// The neighbours of every vertex, compressed: vertex `v`'s are `adj[start[v]..start[v + 1]]`.
struct Neighbours {
    start: Vec<usize>,
    adj: Vec<u32>,
    /// Vertices on an open border (an edge used by one triangle) or on none: kept in place.
    pinned: Vec<bool>,
}

fn neighbours(mesh: &TriMesh) -> Neighbours {
    let n = mesh.vertices.len();
    // Every undirected edge once per triangle side; sorted, an edge that occurs once is on an
    // open border.
    let mut edges: Vec<(u32, u32)> = Vec::with_capacity(mesh.triangles.len() * 3);
    for t in &mesh.triangles {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            edges.push((a.min(b), a.max(b)));
        }
    }
    edges.sort_unstable();
    let mut unique: Vec<(u32, u32)> = Vec::with_capacity(edges.len() / 2);
    let mut border = vec![false; n];
    for group in edges.chunk_by(|x, y| x == y) {
        let (a, b) = group[0];
        if a == b {
            continue;
        }
        unique.push((a, b));
        if group.len() == 1 {
            border[a as usize] = true;
            border[b as usize] = true;
        }
    }
    let mut start = vec![0usize; n + 1];
    for &(a, b) in &unique {
        start[a as usize + 1] += 1;
        start[b as usize + 1] += 1;
    }
    for v in 0..n {
        start[v + 1] += start[v];
    }
    // A vertex moves only when it has neighbours and no open-border edge.
    let pinned = (0..n)
        .map(|v| border[v] || start[v + 1] == start[v])
        .collect();
    let mut fill = start.clone();
    let mut adj = vec![0u32; start[n]];
    for &(a, b) in &unique {
        adj[fill[a as usize]] = b;
        fill[a as usize] += 1;
        adj[fill[b as usize]] = a;
        fill[b as usize] += 1;
    }
    Neighbours { start, adj, pinned }
}

fn umbrella_pass(nb: &Neighbours, from: &[Point3], factor: Real) -> Vec<Point3> {
    (0..from.len())
        .into_par_iter()
        .map(|v| {
            if nb.pinned[v] {
                return from[v];
            }
            let ring = &nb.adj[nb.start[v]..nb.start[v + 1]];
            let sum = ring
                .iter()
                .fold(Vector3::zeros(), |s, &u| s + from[u as usize].coords);
            let mean = sum / ring.len() as Real;
            from[v] + (mean - from[v].coords) * factor
        })
        .collect()
}

impl TriMesh {
    /// The mesh after Taubin smoothing; the triangles are unchanged. Vertices on open borders
    /// and isolated vertices stay in place. Each vertex depends only on the previous pass, so
    /// the result is the same on any number of threads.
    pub fn taubin_smoothed(&self, config: &TaubinConfig) -> TriMesh {
        if config.iterations == 0 || self.triangles.is_empty() {
            return self.clone();
        }
        let nb = neighbours(self);
        let mut v = self.vertices.clone();
        for _ in 0..config.iterations {
            v = umbrella_pass(&nb, &v, config.lambda);
            v = umbrella_pass(&nb, &v, config.mu);
        }
        TriMesh {
            vertices: v,
            triangles: self.triangles.clone(),
        }
    }
}
