//! What a mesh's triangles say about it before any query: repeated triangles, and whether it
//! is one consistently oriented closed surface.

use std::collections::HashSet;

use crate::shape::{TriMesh, position_key};

/// Indices of the triangles of `mesh` that do not repeat an earlier one: same three corner
/// positions in the same cyclic order.
pub(super) fn distinct_triangles(mesh: &TriMesh) -> Vec<u32> {
    let bits = |v: u32| position_key(&mesh.vertices[v as usize]);
    let mut seen = HashSet::with_capacity(mesh.triangles.len());
    (0..mesh.triangles.len() as u32)
        .filter(|&t| {
            let c = mesh.triangles[t as usize].map(bits);
            // Rotate so the smallest corner comes first: the key keeps the orientation.
            let first = (0..3).min_by_key(|&k| c[k]).unwrap_or(0);
            seen.insert([c[first], c[(first + 1) % 3], c[(first + 2) % 3]])
        })
        .collect()
}

/// Whether a closed mesh is consistently oriented, connected and encloses positive volume.
pub(super) fn is_one_oriented_surface(mesh: &TriMesh) -> bool {
    // Each directed edge appears once: the two triangles of an edge run along it in opposite
    // directions.
    let mut directed: HashSet<(u32, u32)> = HashSet::with_capacity(mesh.triangles.len() * 3);
    for t in &mesh.triangles {
        for k in 0..3 {
            if !directed.insert((t[k], t[(k + 1) % 3])) {
                return false;
            }
        }
    }
    let volume: f64 = (0..mesh.triangles.len())
        .map(|t| {
            let [a, b, c] = mesh.triangle(t).map(|v| v.coords.cast::<f64>());
            a.dot(&b.cross(&c))
        })
        .sum();
    volume > 0.0 && mesh.connected_components() == 1
}
