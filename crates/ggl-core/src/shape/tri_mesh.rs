use std::collections::HashMap;

use crate::error::{Error, Result};
use crate::math::{Point3, Real, Vector3};
use crate::shape::Normalization;

/// An indexed triangle mesh. Triangles are counter-clockwise seen from outside.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TriMesh {
    /// The vertex positions.
    pub vertices: Vec<Point3>,
    /// Three vertex indices per triangle.
    pub triangles: Vec<[u32; 3]>,
}

/// How the edges of a mesh are shared between its triangles.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct EdgeReport {
    /// Distinct undirected edges.
    pub edges: usize,
    /// Edges used by exactly one triangle (holes, open borders).
    pub boundary: usize,
    /// Edges used by more than two triangles.
    pub non_manifold: usize,
}

impl EdgeReport {
    /// Every edge shared by exactly two triangles.
    pub fn is_closed(&self) -> bool {
        self.edges > 0 && self.boundary == 0 && self.non_manifold == 0
    }
}

impl TriMesh {
    /// A mesh from vertices and triangles, checked: every coordinate finite and every index
    /// in range. Zero-area triangles are allowed (they carry no area and no sign).
    pub fn new(vertices: Vec<Point3>, triangles: Vec<[u32; 3]>) -> Result<Self> {
        if let Some(i) = vertices
            .iter()
            .position(|p| !p.coords.iter().all(|c| c.is_finite()))
        {
            return Err(Error::InvalidGeometry(format!(
                "vertex {i} has a non-finite coordinate ({}, {}, {})",
                vertices[i].x, vertices[i].y, vertices[i].z
            )));
        }
        let n = vertices.len();
        if let Some((t, tri)) = triangles
            .iter()
            .enumerate()
            .find(|(_, t)| t.iter().any(|&v| v as usize >= n))
        {
            return Err(Error::InvalidGeometry(format!(
                "face {t} refers to vertex {} but the mesh has {n} vertices",
                tri.iter().copied().max().unwrap_or(0)
            )));
        }
        Ok(TriMesh {
            vertices,
            triangles,
        })
    }

    /// The three corners of triangle `t`.
    pub fn triangle(&self, t: usize) -> [Point3; 3] {
        let [a, b, c] = self.triangles[t];
        [
            self.vertices[a as usize],
            self.vertices[b as usize],
            self.vertices[c as usize],
        ]
    }

    /// The area-weighted normal of triangle `t` (length = twice its area).
    pub fn triangle_cross(&self, t: usize) -> Vector3 {
        let [a, b, c] = self.triangle(t);
        (b - a).cross(&(c - a))
    }

    /// Area of triangle `t`.
    pub fn triangle_area(&self, t: usize) -> Real {
        0.5 * self.triangle_cross(t).norm()
    }

    /// Total surface area.
    pub fn area(&self) -> Real {
        (0..self.triangles.len())
            .map(|t| self.triangle_area(t) as f64)
            .sum::<f64>() as Real
    }

    /// Unit normal of triangle `t` (zero for a degenerate triangle).
    pub fn triangle_normal(&self, t: usize) -> Vector3 {
        self.triangle_cross(t)
            .try_normalize(0.0)
            .unwrap_or_else(Vector3::zeros)
    }

    /// Area-weighted vertex normals, normalised.
    pub fn vertex_normals(&self) -> Vec<Vector3> {
        let mut n = vec![Vector3::zeros(); self.vertices.len()];
        for (t, tri) in self.triangles.iter().enumerate() {
            let c = self.triangle_cross(t);
            for &v in tri {
                n[v as usize] += c;
            }
        }
        n.into_iter()
            .map(|v| v.try_normalize(0.0).unwrap_or_else(Vector3::zeros))
            .collect()
    }

    /// How edges are shared: the mesh is closed when every edge has exactly two triangles.
    pub fn edge_report(&self) -> EdgeReport {
        let mut count: HashMap<(u32, u32), u32> = HashMap::with_capacity(self.triangles.len() * 2);
        for tri in &self.triangles {
            for k in 0..3 {
                let (a, b) = (tri[k], tri[(k + 1) % 3]);
                *count.entry((a.min(b), a.max(b))).or_default() += 1;
            }
        }
        EdgeReport {
            edges: count.len(),
            boundary: count.values().filter(|&&c| c == 1).count(),
            non_manifold: count.values().filter(|&&c| c > 2).count(),
        }
    }

    /// The mesh with the vertices that share a position merged into one (the first of them
    /// kept), as mesh tools such as trimesh, MeshLab and Open3D do on load; vertices used by
    /// no triangle are kept. A mesh whose distinct vertices never coincide comes back equal.
    pub fn welded(&self) -> TriMesh {
        let key = position_key;
        let mut first: HashMap<_, u32> = HashMap::with_capacity(self.vertices.len());
        let mut vertices = Vec::with_capacity(self.vertices.len());
        let remap: Vec<u32> = self
            .vertices
            .iter()
            .map(|p| {
                *first.entry(key(p)).or_insert_with(|| {
                    vertices.push(*p);
                    vertices.len() as u32 - 1
                })
            })
            .collect();
        TriMesh {
            vertices,
            triangles: self
                .triangles
                .iter()
                .map(|t| t.map(|v| remap[v as usize]))
                .collect(),
        }
    }

    /// Number of connected pieces (triangles joined through shared vertices).
    pub fn connected_components(&self) -> usize {
        let mut parent: Vec<u32> = (0..self.vertices.len() as u32).collect();
        fn find(parent: &mut [u32], mut v: u32) -> u32 {
            while parent[v as usize] != v {
                parent[v as usize] = parent[parent[v as usize] as usize];
                v = parent[v as usize];
            }
            v
        }
        for t in &self.triangles {
            for k in 1..3 {
                let (a, b) = (find(&mut parent, t[0]), find(&mut parent, t[k]));
                if a != b {
                    parent[a.max(b) as usize] = a.min(b);
                }
            }
        }
        let mut used = vec![false; self.vertices.len()];
        for t in &self.triangles {
            for &v in t {
                used[v as usize] = true;
            }
        }
        (0..self.vertices.len() as u32)
            .filter(|&v| used[v as usize] && find(&mut parent, v) == v)
            .count()
    }

    /// Fail unless the mesh has triangles with positive total area.
    pub fn require_area(&self) -> Result<()> {
        if self.triangles.is_empty() {
            return Err(Error::InvalidGeometry("mesh has no faces".into()));
        }
        let area = self.area();
        if !(area > 0.0 && area.is_finite()) {
            return Err(Error::InvalidGeometry(format!(
                "mesh has zero surface area (all {} faces are degenerate)",
                self.triangles.len()
            )));
        }
        Ok(())
    }

    /// The mesh mapped into the frame of `t`.
    pub fn transformed(&self, t: &Normalization) -> TriMesh {
        TriMesh {
            vertices: self.vertices.iter().map(|p| t.normalize_point(p)).collect(),
            triangles: self.triangles.clone(),
        }
    }

    /// The mesh mapped from the frame of `t` back to the original frame.
    pub fn denormalized(&self, t: &Normalization) -> TriMesh {
        TriMesh {
            vertices: self
                .vertices
                .iter()
                .map(|p| t.denormalize_point(p))
                .collect(),
            triangles: self.triangles.clone(),
        }
    }

    /// The mesh normalised into the unit sphere (over the vertices its faces use), and the
    /// transform that did it.
    pub fn normalized(&self) -> Result<(TriMesh, Normalization)> {
        let mut used = vec![false; self.vertices.len()];
        for tri in &self.triangles {
            for &v in tri {
                used[v as usize] = true;
            }
        }
        let pts: Vec<Point3> = self
            .vertices
            .iter()
            .zip(&used)
            .filter(|(_, u)| **u)
            .map(|(p, _)| *p)
            .collect();
        let t = Normalization::unit_sphere(&pts).ok_or_else(|| {
            Error::InvalidGeometry("mesh has no faces or all its vertices coincide".into())
        })?;
        Ok((self.transformed(&t), t))
    }
}

/// A hashable key that is equal for two points exactly when they are at one position
/// (+0.0 and -0.0 count as one).
pub(crate) fn position_key(p: &Point3) -> [u32; 3] {
    [p.x, p.y, p.z].map(|c| if c == 0.0 { 0 } else { c.to_bits() })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tetrahedron() -> TriMesh {
        let v = vec![
            Point3::new(0.0, 0.0, 0.0),
            Point3::new(1.0, 0.0, 0.0),
            Point3::new(0.0, 1.0, 0.0),
            Point3::new(0.0, 0.0, 1.0),
        ];
        TriMesh::new(v, vec![[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]]).unwrap()
    }

    #[test]
    fn closed_tetrahedron() {
        let m = tetrahedron();
        assert!(m.edge_report().is_closed());
        assert!((m.area() - (1.5 + 0.75f32.sqrt())).abs() < 1e-5);
        let mut open = m.clone();
        open.triangles.pop();
        let r = open.edge_report();
        assert_eq!((r.edges, r.boundary), (6, 3));
    }

    #[test]
    fn rejects_bad_indices_and_nan() {
        let e = TriMesh::new(vec![Point3::origin()], vec![[0, 0, 1]]).unwrap_err();
        assert!(e.to_string().contains("face 0 refers to vertex 1"));
        let e = TriMesh::new(vec![Point3::new(f32::NAN, 0.0, 0.0)], vec![]).unwrap_err();
        assert!(e.to_string().contains("non-finite"));
    }
}
