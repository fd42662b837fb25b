use std::collections::HashMap;

use rayon::prelude::*;

use crate::bounding_volume::Aabb;
use crate::error::Result;
use crate::math::{Point3, Real, Vector3};
use crate::partitioning::{Bvh, TRAVERSAL_STACK};
use crate::query::point_triangle::{TriangleFeature, closest_point_on_triangle};
use crate::query::ray_triangle::ray_triangle;
use crate::shape::TriMesh;

mod topology;
mod winding;

use topology::{distinct_triangles, is_one_oriented_surface};
use winding::{Dipole, build_dipoles};

/// How [`MeshSdf`] decides inside from outside.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum SignMode {
    /// Winding numbers, unless the mesh is verified to be one clean closed surface (see
    /// [`MeshSdf::is_clean_closed`]), where pseudo-normals give the same sign faster.
    #[default]
    Auto,
    /// Angle-weighted pseudo-normals (Bærentzen and Aanæs, 2005): exact on one closed,
    /// consistently oriented, non-self-intersecting surface, and wrong where closed parts
    /// overlap or a part is inverted.
    PseudoNormal,
    /// The generalised winding number `w` (Jacobson et al., 2013) with the hierarchical dipole
    /// approximation of Barill et al. (2018); inside means `|w| >= 1/2`, so overlapping parts
    /// (`w = 2`), inverted parts (`w = -1`), open parts and duplicated faces are all right.
    WindingNumber,
}

/// The result of a closest-point query.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ClosestPoint {
    /// The closest point on the mesh.
    pub point: Point3,
    /// Its distance to the query point.
    pub distance: Real,
    /// The triangle it lies on (an index into the mesh's triangles).
    pub triangle: u32,
    /// Where on that triangle it lies.
    pub feature: TriangleFeature,
}

/// The result of a ray cast.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RayHit {
    /// Distance along the ray (in units of the direction's length).
    pub t: Real,
    /// The point hit.
    pub point: Point3,
    /// The triangle hit (an index into the mesh's triangles).
    pub triangle: u32,
    /// The unit normal of that triangle (counter-clockwise side).
    pub normal: Vector3,
}

/// Signed distance, closest points, winding numbers and ray casts against a triangle mesh,
/// accelerated by a BVH. Negative inside, positive outside.
#[derive(Clone, Debug)]
pub struct MeshSdf {
    bvh: Bvh,
    /// Triangles in BVH leaf order.
    tris: Vec<[Point3; 3]>,
    /// Original triangle index of each entry of `tris`.
    ids: Vec<u32>,
    /// Vertex indices of each entry of `tris`.
    corners: Vec<[u32; 3]>,
    face_normals: Vec<Vector3>,
    edge_normals: Vec<[Vector3; 3]>,
    vertex_normals: Vec<Vector3>,
    dipoles: Vec<Dipole>,
    closed: bool,
    clean: bool,
    sign_mode: SignMode,
}

impl MeshSdf {
    /// Build the acceleration structures for `mesh` (which must have a face of positive area).
    pub fn new(mesh: &TriMesh) -> Result<Self> {
        mesh.require_area()?;
        // A triangle repeated with the same corners in the same orientation (a duplicated
        // face) would count twice in the winding number; keep its first copy.
        let kept = distinct_triangles(mesh);
        let boxes: Vec<Aabb> = kept
            .iter()
            .map(|&t| Aabb::from_points(&mesh.triangle(t as usize)))
            .collect();
        let bvh = Bvh::build(&boxes);
        let ids: Vec<u32> = bvh.primitives.iter().map(|&i| kept[i as usize]).collect();
        let tris: Vec<[Point3; 3]> = ids.iter().map(|&t| mesh.triangle(t as usize)).collect();
        let corners: Vec<[u32; 3]> = ids.iter().map(|&t| mesh.triangles[t as usize]).collect();
        let face_normals: Vec<Vector3> = tris
            .iter()
            .map(|[a, b, c]| {
                (b - a)
                    .cross(&(c - a))
                    .try_normalize(0.0)
                    .unwrap_or_else(Vector3::zeros)
            })
            .collect();

        // Edge pseudo-normals: the sum of the normals of the faces sharing the edge.
        let mut edge_sum: HashMap<(u32, u32), Vector3> = HashMap::with_capacity(tris.len() * 2);
        for (t, c) in corners.iter().enumerate() {
            for k in 0..3 {
                let (a, b) = (c[k], c[(k + 1) % 3]);
                *edge_sum
                    .entry((a.min(b), a.max(b)))
                    .or_insert_with(Vector3::zeros) += face_normals[t];
            }
        }
        let edge_normals = corners
            .iter()
            .map(|c| {
                std::array::from_fn(|k| {
                    let (a, b) = (c[k], c[(k + 1) % 3]);
                    edge_sum[&(a.min(b), a.max(b))]
                })
            })
            .collect();

        // Vertex pseudo-normals: face normals weighted by the incident angle.
        let mut vertex_normals = vec![Vector3::zeros(); mesh.vertices.len()];
        for (t, (tri, c)) in tris.iter().zip(&corners).enumerate() {
            for k in 0..3 {
                let e1 = tri[(k + 1) % 3] - tri[k];
                let e2 = tri[(k + 2) % 3] - tri[k];
                let angle = e1.angle(&e2);
                if angle.is_finite() {
                    vertex_normals[c[k] as usize] += face_normals[t] * angle;
                }
            }
        }

        let dipoles = build_dipoles(&bvh, &tris);
        let closed = mesh.edge_report().is_closed();
        let clean = closed && is_one_oriented_surface(mesh);
        Ok(MeshSdf {
            bvh,
            tris,
            ids,
            corners,
            face_normals,
            edge_normals,
            vertex_normals,
            dipoles,
            closed,
            clean,
            sign_mode: SignMode::Auto,
        })
    }

    /// Choose how the sign is decided.
    pub fn with_sign_mode(mut self, mode: SignMode) -> Self {
        self.sign_mode = mode;
        self
    }

    /// Whether every edge of the mesh is shared by exactly two triangles.
    pub fn is_closed(&self) -> bool {
        self.closed
    }

    /// Whether the mesh is one clean closed surface: every edge shared by exactly two
    /// triangles that run along it in opposite directions, one connected piece, and a positive
    /// enclosed volume. Marching-cubes output of a connected solid is; furniture models made of
    /// several overlapping closed parts are not. (Self-intersection within one piece is not
    /// checked: meshes of one piece that pass through themselves are rare, and need
    /// [`SignMode::WindingNumber`].)
    pub fn is_clean_closed(&self) -> bool {
        self.clean
    }

    /// The sign rule in effect (what [`SignMode::Auto`] resolved to).
    pub fn effective_sign_mode(&self) -> SignMode {
        match self.sign_mode {
            SignMode::Auto if self.clean => SignMode::PseudoNormal,
            SignMode::Auto => SignMode::WindingNumber,
            m => m,
        }
    }

    /// The box around the mesh.
    pub fn aabb(&self) -> Aabb {
        self.bvh.aabb()
    }

    /// The closest point of the mesh to `p`, as an index into `tris`.
    #[inline]
    fn closest_local(&self, p: &Point3) -> (Real, usize, Point3, TriangleFeature) {
        let nodes = &self.bvh.nodes;
        let mut best = (Real::MAX, 0usize, *p, TriangleFeature::Face);
        let mut stack: [(u32, Real); TRAVERSAL_STACK] = [(0, 0.0); TRAVERSAL_STACK];
        let mut top = 1;
        stack[0] = (0, nodes[0].aabb.squared_distance(p));
        while top > 0 {
            top -= 1;
            let (n, d) = stack[top];
            if d >= best.0 {
                continue;
            }
            let node = &nodes[n as usize];
            if node.is_leaf() {
                let s = node.start as usize;
                for t in s..s + node.count as usize {
                    let (q, f) = closest_point_on_triangle(p, &self.tris[t]);
                    let d2 = (q - p).norm_squared();
                    if d2 < best.0 {
                        best = (d2, t, q, f);
                    }
                }
            } else {
                let l = node.start;
                let dl = nodes[l as usize].aabb.squared_distance(p);
                let dr = nodes[l as usize + 1].aabb.squared_distance(p);
                // Push the farther child first so the nearer one is visited next.
                let (near, far) = if dl <= dr {
                    ((l, dl), (l + 1, dr))
                } else {
                    ((l + 1, dr), (l, dl))
                };
                if far.1 < best.0 {
                    stack[top] = far;
                    top += 1;
                }
                if near.1 < best.0 {
                    stack[top] = near;
                    top += 1;
                }
            }
        }
        best
    }

    /// The closest point of the mesh to `p`.
    pub fn closest_point(&self, p: &Point3) -> ClosestPoint {
        let (d2, t, q, f) = self.closest_local(p);
        ClosestPoint {
            point: q,
            distance: d2.sqrt(),
            triangle: self.ids[t],
            feature: f,
        }
    }

    /// Unsigned distance from `p` to the mesh.
    pub fn distance(&self, p: &Point3) -> Real {
        self.closest_local(p).0.sqrt()
    }

    /// Whether `p` is inside the mesh, by the sign rule in effect.
    pub fn contains(&self, p: &Point3) -> bool {
        self.signed_distance(p) < 0.0
    }

    /// Signed distance from `p`: negative inside, positive outside.
    pub fn signed_distance(&self, p: &Point3) -> Real {
        let (d2, t, q, f) = self.closest_local(p);
        let d = d2.sqrt();
        let inside = match self.effective_sign_mode() {
            SignMode::WindingNumber => self.winding_number(p).abs() >= 0.5,
            _ => {
                let n = match f {
                    TriangleFeature::Face => self.face_normals[t],
                    TriangleFeature::Edge(k) => self.edge_normals[t][k as usize],
                    TriangleFeature::Vertex(k) => {
                        self.vertex_normals[self.corners[t][k as usize] as usize]
                    }
                };
                (p - q).dot(&n) < 0.0
            }
        };
        if inside { -d } else { d }
    }

    /// Signed distances of many points, in parallel.
    pub fn signed_distances(&self, points: &[Point3]) -> Vec<Real> {
        let mut out = vec![0.0; points.len()];
        out.par_chunks_mut(512)
            .zip(points.par_chunks(512))
            .for_each(|(o, p)| {
                for (o, p) in o.iter_mut().zip(p) {
                    *o = self.signed_distance(p);
                }
            });
        out
    }

    /// Unsigned distances of many points, in parallel.
    pub fn distances(&self, points: &[Point3]) -> Vec<Real> {
        points
            .par_iter()
            .with_min_len(512)
            .map(|p| self.distance(p))
            .collect()
    }

    /// The first triangle hit by the ray `origin + t * dir`, `0 < t <= t_max`.
    pub fn ray_cast(&self, origin: &Point3, dir: &Vector3, t_max: Real) -> Option<RayHit> {
        let nodes = &self.bvh.nodes;
        let inv = Vector3::new(1.0 / dir.x, 1.0 / dir.y, 1.0 / dir.z);
        let mut best: Option<(Real, usize)> = None;
        let mut limit = t_max;
        let mut stack = [0u32; TRAVERSAL_STACK];
        let mut top = 1;
        while top > 0 {
            top -= 1;
            let node = &nodes[stack[top] as usize];
            if node.aabb.ray_entry(origin, &inv, limit).is_none() {
                continue;
            }
            if node.is_leaf() {
                let s = node.start as usize;
                for t in s..s + node.count as usize {
                    if let Some((h, _, _)) = ray_triangle(origin, dir, &self.tris[t], limit) {
                        limit = h;
                        best = Some((h, t));
                    }
                }
            } else {
                let l = node.start;
                let el = nodes[l as usize].aabb.ray_entry(origin, &inv, limit);
                let er = nodes[l as usize + 1].aabb.ray_entry(origin, &inv, limit);
                match (el, er) {
                    (Some(a), Some(b)) => {
                        let (near, far) = if a <= b { (l, l + 1) } else { (l + 1, l) };
                        stack[top] = far;
                        stack[top + 1] = near;
                        top += 2;
                    }
                    (Some(_), None) => {
                        stack[top] = l;
                        top += 1;
                    }
                    (None, Some(_)) => {
                        stack[top] = l + 1;
                        top += 1;
                    }
                    (None, None) => {}
                }
            }
        }
        best.map(|(t, i)| RayHit {
            t,
            point: origin + dir * t,
            triangle: self.ids[i],
            normal: self.face_normals[i],
        })
    }
}
