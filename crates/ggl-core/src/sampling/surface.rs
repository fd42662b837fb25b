use rand::{Rng, RngExt};

use crate::error::{Error, Result};
use crate::math::{Point3, Real, Vector3};
use crate::shape::{PointCloud, TriMesh};

/// Area-weighted sampling of points on a mesh, each with the unit normal of its face.
///
/// Built once per mesh (a cumulative area table), then sampled as often as needed.
#[derive(Clone, Debug)]
pub struct SurfaceSampler<'a> {
    mesh: &'a TriMesh,
    cumulative: Vec<f64>,
}

impl<'a> SurfaceSampler<'a> {
    /// Prepare to sample `mesh`; fails when it has no area to sample.
    pub fn new(mesh: &'a TriMesh) -> Result<Self> {
        mesh.require_area()?;
        let mut acc = 0.0f64;
        let cumulative = (0..mesh.triangles.len())
            .map(|t| {
                acc += mesh.triangle_area(t) as f64;
                acc
            })
            .collect();
        Ok(SurfaceSampler { mesh, cumulative })
    }

    /// One point, its face normal, and the index of its face.
    pub fn sample_one<R: Rng + ?Sized>(&self, rng: &mut R) -> (Point3, Vector3, usize) {
        let total = *self.cumulative.last().expect("non-empty by construction");
        let u: f64 = rng.random::<f64>() * total;
        let t = self
            .cumulative
            .partition_point(|&c| c <= u)
            .min(self.cumulative.len() - 1);
        let [a, b, c] = self.mesh.triangle(t);
        // Uniform barycentric coordinates by the square-root warp.
        let r1: Real = rng.random::<Real>().sqrt();
        let r2: Real = rng.random::<Real>();
        let p = a.coords * (1.0 - r1) + b.coords * (r1 * (1.0 - r2)) + c.coords * (r1 * r2);
        (Point3::from(p), self.mesh.triangle_normal(t), t)
    }

    /// `n` points with their face normals.
    pub fn sample<R: Rng + ?Sized>(&self, n: usize, rng: &mut R) -> PointCloud {
        let mut points = Vec::with_capacity(n);
        let mut normals = Vec::with_capacity(n);
        for _ in 0..n {
            let (p, nrm, _) = self.sample_one(rng);
            points.push(p);
            normals.push(nrm);
        }
        PointCloud {
            points,
            normals: Some(normals),
        }
    }
}

/// `n` area-weighted surface points of `mesh`, with face normals.
pub fn sample_surface<R: Rng + ?Sized>(
    mesh: &TriMesh,
    n: usize,
    rng: &mut R,
) -> Result<PointCloud> {
    if n == 0 {
        return Err(Error::InvalidArgument("asked for 0 surface samples".into()));
    }
    Ok(SurfaceSampler::new(mesh)?.sample(n, rng))
}
