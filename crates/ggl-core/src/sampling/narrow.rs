use rand::Rng;
use rand_distr::{Distribution, Normal};

use crate::error::{Error, Result};
use crate::math::{Point3, Real, Vector3};
use crate::query::MeshSdf;
use crate::sampling::SurfaceSampler;

/// Which side of the surface [`sample_narrow_near_surface`] looks at.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum NarrowSide {
    /// Outside: the narrow gaps between parts (between a chair's slats, its legs and
    /// stretchers, a car's wheels and its body), and concave corners.
    Outside,
    /// Inside: the thin parts themselves (slats, legs, rods, thin plates and wings).
    Inside,
}

/// How [`sample_narrow_near_surface`] finds a mesh's narrow gaps or thin parts.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NarrowSampling {
    /// The side of the surface the points are on.
    pub side: NarrowSide,
    /// Standard deviation (per axis) of the Gaussian offsets from the surface.
    pub std: Real,
    /// Radius of the ball that must fit on that side of the surface for a point *not* to be
    /// narrow: a gap or a part thinner than about twice this is narrow.
    pub radius: Real,
    /// At most this many candidates are drawn per point asked for, so that a mesh with few or
    /// no narrow places ends the search with fewer points than asked.
    pub tries_per_point: usize,
}

/// Whether the ball of radius `radius` that touches the surface at `p` from the side
/// `towards` (a unit vector along the surface normal: outward for a gap, inward for a thin
/// part) holds other surface: then the gap or the part at `p` is narrower than about
/// `2 * radius`. A plane or a side that curves away from the ball leaves it empty: the
/// nearest surface to the ball's centre is `p` itself, at distance `radius`.
pub fn is_narrow_at(sdf: &MeshSdf, p: &Point3, towards: &Vector3, radius: Real) -> bool {
    holds_other_surface(sdf.distance(&ball_centre(p, towards, radius)), radius)
}

/// The centre of the ball of [`is_narrow_at`].
fn ball_centre(p: &Point3, towards: &Vector3, radius: Real) -> Point3 {
    p + towards * radius
}

/// Whether the surface nearest to that ball's centre, `distance` away, lies inside the ball.
fn holds_other_surface(distance: Real, radius: Real) -> bool {
    distance < NARROW_TOLERANCE * radius
}

/// The fraction of the ball's radius that the nearest surface to its centre must fall below
/// for a narrow place; the slack absorbs the facets of a tessellated curved surface.
const NARROW_TOLERANCE: Real = 0.9;

/// Candidates drawn (then tested in parallel) at a time.
const CANDIDATE_CHUNK: usize = 4096;

/// Up to `n` near-surface points on one side of a mesh's narrow places: area-weighted surface
/// points moved by Gaussian offsets of `config.std` per axis (an offset to the other side is
/// mirrored across the tangent plane), kept when [`is_narrow_at`] holds at the surface point
/// on `config.side`. Outside, these are the gaps that ordinary near-surface points rarely
/// reach and a smooth decoder fills in; inside, the thin parts that a decoder taught only the
/// gaps erodes. Training draws them as extra near-surface queries. Returns fewer than `n`
/// points (possibly none) when the candidates run out. The mesh's faces must be wound
/// outward (as [`MeshSdf`]'s signs assume). The same `rng` state gives the same points.
pub fn sample_narrow_near_surface<R: Rng + ?Sized>(
    sampler: &SurfaceSampler<'_>,
    sdf: &MeshSdf,
    n: usize,
    config: &NarrowSampling,
    rng: &mut R,
) -> Result<Vec<Point3>> {
    let bad = |what: &str, v: Real| {
        Error::InvalidArgument(format!(
            "narrow-place sampling: {what} must be positive and finite, got {v}"
        ))
    };
    if !(config.std > 0.0 && config.std.is_finite()) {
        return Err(bad("std", config.std));
    }
    if !(config.radius > 0.0 && config.radius.is_finite()) {
        return Err(bad("radius", config.radius));
    }
    let normal = Normal::new(0.0, config.std).map_err(|_| bad("std", config.std))?;
    let sign = match config.side {
        NarrowSide::Outside => 1.0,
        NarrowSide::Inside => -1.0,
    };
    let mut budget = n.saturating_mul(config.tries_per_point.max(1));
    let mut out = Vec::with_capacity(n);
    while out.len() < n && budget > 0 {
        let m = budget.min(CANDIDATE_CHUNK);
        budget -= m;
        let candidates: Vec<(Point3, Point3)> = (0..m)
            .map(|_| {
                let (p, outward, _) = sampler.sample_one(rng);
                let towards = outward * sign;
                let mut d =
                    Vector3::new(normal.sample(rng), normal.sample(rng), normal.sample(rng));
                let along = d.dot(&towards);
                if along < 0.0 {
                    d -= towards * (2.0 * along);
                }
                (ball_centre(&p, &towards, config.radius), p + d)
            })
            .collect();
        let centres: Vec<Point3> = candidates.iter().map(|(c, _)| *c).collect();
        let distances = sdf.distances(&centres);
        for ((_, x), dist) in candidates.iter().zip(distances) {
            if out.len() < n && holds_other_surface(dist, config.radius) {
                out.push(*x);
            }
        }
    }
    Ok(out)
}
