use rand::{Rng, RngExt};
use rand_distr::{Distribution, Normal};

use crate::bounding_volume::Aabb;
use crate::error::{Error, Result};
use crate::math::{Point3, Real, Vector3};
use crate::sampling::SurfaceSampler;

/// `n` points uniformly distributed in `aabb`.
pub fn sample_uniform_box<R: Rng + ?Sized>(aabb: &Aabb, n: usize, rng: &mut R) -> Vec<Point3> {
    let e = aabb.extents();
    (0..n)
        .map(|_| {
            let u = Vector3::new(
                rng.random::<Real>(),
                rng.random::<Real>(),
                rng.random::<Real>(),
            );
            aabb.mins + e.component_mul(&u)
        })
        .collect()
}

/// `n` near-surface points: area-weighted surface points moved by isotropic Gaussian offsets
/// of standard deviation `std` per axis.
pub fn sample_near_surface<R: Rng + ?Sized>(
    sampler: &SurfaceSampler<'_>,
    n: usize,
    std: Real,
    rng: &mut R,
) -> Result<Vec<Point3>> {
    if !(std > 0.0 && std.is_finite()) {
        return Err(Error::InvalidArgument(format!(
            "near-surface std must be positive and finite, got {std}"
        )));
    }
    let normal = Normal::new(0.0, std).map_err(|_| {
        Error::InvalidArgument(format!(
            "near-surface std must be positive and finite, got {std}"
        ))
    })?;
    Ok((0..n)
        .map(|_| {
            let (p, _, _) = sampler.sample_one(rng);
            let d = Vector3::new(normal.sample(rng), normal.sample(rng), normal.sample(rng));
            p + d
        })
        .collect())
}
