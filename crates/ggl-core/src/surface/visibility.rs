//! Orientation of estimated normals by what virtual cameras around the cloud see.
//!
//! A normal oriented along a spanning tree ([`super::normals::orient_normals`]) takes the side
//! of its neighbours. Where the two faces of a thin part (a table top, a wing, a seat) lie
//! closer than the scan's noise, they form one sheet of points, and the tree gives the whole
//! sheet one side: the far face's normals point inward and a fit to them (IGR's normal term)
//! makes the space behind the sheet inside. Seen from outside, though, the points of a surface
//! that a camera sees face that camera. Orthographic views from many directions, each a depth
//! buffer over the projected points, find the points each view sees; a point that the views
//! which see it agree to see from the other side of its normal has that normal flipped. On a
//! sheet the points nearest each side are seen from that side, so the sheet gets normals out
//! of both faces, a thin part again; on a closed surface each point is seen from outside only
//! and nothing changes.

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::math::{Point3, Real, Vector3};

/// Settings of [`flip_by_visibility`].
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct VisibilityConfig {
    /// Virtual orthographic cameras, their directions spread evenly over the sphere (a
    /// Fibonacci lattice). 0 turns the orientation by visibility off.
    pub views: usize,
    /// Pixel size of each view's depth buffer, in the cloud's median spacing (the median
    /// distance from a point to its nearest neighbour).
    pub pixel: Real,
    /// Radius of the disc each point covers in the depth buffer, in the median spacing: large
    /// enough that the discs of a surface leave no pixel it spans open, so that points behind
    /// it stay hidden.
    pub splat: Real,
    /// How far behind the nearest surface at its pixel a point may lie and still be seen, in
    /// the median spacing.
    pub tolerance: Real,
    /// Least `|n . v|` (the cosine between a point's normal and the view direction) at which a
    /// view that sees the point votes on its side: surfaces seen edge-on do not vote.
    pub min_facing: Real,
    /// Least agreement for a flip: the views that see a point vote with weight `|n . v|`, and
    /// its normal flips when the weight against its side exceeds the weight for it by this
    /// fraction of their sum.
    pub margin: Real,
    /// Least share of the views behind a point (by the same weight) that must see it for a
    /// flip. The underside of a sheet is open to most of the views below it; the points at
    /// the inner edge of a closed surface's noise, which no view from outside sees, are seen
    /// from inside only through the few gaps the scan left.
    pub min_seen: Real,
}

impl Default for VisibilityConfig {
    fn default() -> Self {
        Self {
            views: 64,
            pixel: 0.5,
            splat: 1.5,
            tolerance: 0.5,
            min_facing: 0.3,
            margin: 0.5,
            min_seen: 0.4,
        }
    }
}

impl VisibilityConfig {
    /// Check that every setting is in range.
    pub fn validate(&self) -> Result<()> {
        let positive = |v: Real| v.is_finite() && v > 0.0;
        if !(positive(self.pixel)
            && positive(self.splat)
            && self.tolerance.is_finite()
            && self.tolerance >= 0.0)
        {
            return Err(Error::InvalidArgument(format!(
                "visibility pixel and splat must be positive and tolerance non-negative, got {}, {} and {}",
                self.pixel, self.splat, self.tolerance
            )));
        }
        if !(0.0..1.0).contains(&self.min_facing)
            || !(0.0..1.0).contains(&self.margin)
            || !(0.0..=1.0).contains(&self.min_seen)
        {
            return Err(Error::InvalidArgument(format!(
                "visibility min_facing and margin must lie in [0, 1) and min_seen in [0, 1], got {}, {} and {}",
                self.min_facing, self.margin, self.min_seen
            )));
        }
        Ok(())
    }
}

/// `n` unit directions spread evenly over the sphere (a Fibonacci lattice).
pub fn sphere_directions(n: usize) -> Vec<Vector3> {
    let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    (0..n)
        .map(|i| {
            let z = 1.0 - 2.0 * (i as f64 + 0.5) / n as f64;
            let r = (1.0 - z * z).max(0.0).sqrt();
            let phi = golden * i as f64;
            Vector3::new((r * phi.cos()) as Real, (r * phi.sin()) as Real, z as Real)
        })
        .collect()
}

/// Two unit vectors that complete `v` to an orthonormal frame.
fn image_axes(v: &Vector3) -> (Vector3, Vector3) {
    let helper = if v.x.abs() < 0.9 {
        Vector3::x()
    } else {
        Vector3::y()
    };
    let a = v.cross(&helper).normalize();
    let b = v.cross(&a);
    (a, b)
}

/// One view's votes: for each point the view sees, `|n . v|` with the sign of the side it is
/// seen from (positive: the normal points toward the camera, as an outward normal does), 0
/// for the others.
///
/// Each point is a small disc in its tangent plane: it writes into the depth buffer, at every
/// pixel within `splat` of it, the depth of its plane at that pixel's centre (a point seen
/// edge-on writes its own depth). A point is seen when its plane at its own pixel's centre lies
/// within `tolerance` of the buffer there, so that a tilted surface does not hide its own points.
fn view_votes(
    points: &[Point3],
    normals: &[Vector3],
    view: &Vector3,
    spacing: Real,
    config: &VisibilityConfig,
) -> Vec<Real> {
    let (a, b) = image_axes(view);
    let h = config.pixel * spacing;
    let reach = (config.splat / config.pixel).ceil() as isize;
    let splat2 = (config.splat * spacing).powi(2);
    let coords: Vec<(Real, Real, Real)> = points
        .iter()
        .map(|p| (p.coords.dot(&a), p.coords.dot(&b), p.coords.dot(view)))
        .collect();
    let (mut lo_a, mut lo_b, mut hi_a, mut hi_b) = (Real::MAX, Real::MAX, Real::MIN, Real::MIN);
    for &(u, w, _) in &coords {
        lo_a = lo_a.min(u);
        lo_b = lo_b.min(w);
        hi_a = hi_a.max(u);
        hi_b = hi_b.max(w);
    }
    let nx = (((hi_a - lo_a) / h) as usize) + 1;
    let ny = (((hi_b - lo_b) / h) as usize) + 1;
    let cell = |u: Real, w: Real| -> (isize, isize) {
        (
            (((u - lo_a) / h) as usize).min(nx - 1) as isize,
            (((w - lo_b) / h) as usize).min(ny - 1) as isize,
        )
    };
    let centre = |i: isize, j: isize| -> (Real, Real) {
        (lo_a + (i as Real + 0.5) * h, lo_b + (j as Real + 0.5) * h)
    };
    // Each normal in the view's frame, once: (n . a, n . b, n . view).
    let frame_normals: Vec<(Real, Real, Real)> = normals
        .iter()
        .map(|n| (n.dot(&a), n.dot(&b), n.dot(view)))
        .collect();
    // The depth of point k's tangent plane at image position (u, w); its own depth when the
    // plane is seen edge-on.
    let plane_depth = |k: usize, u: Real, w: Real| -> Real {
        let (pu, pw, pd) = coords[k];
        let (na, nb, nv) = frame_normals[k];
        if nv.abs() < config.min_facing {
            return pd;
        }
        pd - (na * (u - pu) + nb * (w - pw)) / nv
    };
    // The camera looks along `view`: the nearest surface of a pixel has the least depth.
    let mut nearest = vec![Real::MAX; nx * ny];
    for (k, &(u, w, _)) in coords.iter().enumerate() {
        let (ci, cj) = cell(u, w);
        for j in (cj - reach).max(0)..=(cj + reach).min(ny as isize - 1) {
            for i in (ci - reach).max(0)..=(ci + reach).min(nx as isize - 1) {
                let (cu, cw) = centre(i, j);
                if (cu - u).powi(2) + (cw - w).powi(2) > splat2 {
                    continue;
                }
                let slot = &mut nearest[j as usize * nx + i as usize];
                *slot = slot.min(plane_depth(k, cu, cw));
            }
        }
    }
    let tolerance = config.tolerance * spacing;
    (0..points.len())
        .map(|k| {
            let c = frame_normals[k].2;
            let facing = c.abs();
            if facing < config.min_facing {
                return 0.0;
            }
            let (u, w, _) = coords[k];
            let (i, j) = cell(u, w);
            let (cu, cw) = centre(i, j);
            if plane_depth(k, cu, cw) > nearest[j as usize * nx + i as usize] + tolerance {
                return 0.0;
            }
            // Seen: an outward normal points back toward the camera, against `view`.
            -c.signum() * facing
        })
        .collect()
}

/// Flip the normals that the views of [`VisibilityConfig`] see from their other side, and
/// return how many were flipped. `spacing` is the cloud's median nearest-neighbour distance.
/// Normals the views do not see, or on which they disagree, keep their side.
pub fn flip_by_visibility(
    points: &[Point3],
    normals: &mut [Vector3],
    spacing: Real,
    config: &VisibilityConfig,
) -> Result<usize> {
    config.validate()?;
    if points.len() != normals.len() {
        return Err(Error::InvalidArgument(format!(
            "{} points but {} normals",
            points.len(),
            normals.len()
        )));
    }
    if config.views == 0 || points.is_empty() {
        return Ok(0);
    }
    if !(spacing.is_finite() && spacing > 0.0) {
        return Err(Error::InvalidGeometry(format!(
            "the points' spacing must be positive, got {spacing}"
        )));
    }
    let views = sphere_directions(config.views);
    let normals_ref: &[Vector3] = normals;
    // Sum in view order, so that the result does not depend on the threads.
    let per_view: Vec<Vec<Real>> = views
        .par_iter()
        .map(|v| view_votes(points, normals_ref, v, spacing, config))
        .collect();
    let mut flipped = 0;
    for (i, n) in normals.iter_mut().enumerate() {
        let (mut pro, mut contra) = (0.0, 0.0);
        for votes in &per_view {
            let s = votes[i];
            if s > 0.0 {
                pro += s;
            } else {
                contra -= s;
            }
        }
        let total = pro + contra;
        // The weight of every view behind the point that could vote.
        let behind: Real = views
            .iter()
            .map(|v| n.dot(v))
            .filter(|&c| c >= config.min_facing)
            .sum();
        if total > 0.0 && contra - pro > config.margin * total && contra >= config.min_seen * behind
        {
            *n = -*n;
            flipped += 1;
        }
    }
    Ok(flipped)
}

/// The median distance from a point to its nearest neighbour that is not at the same place,
/// from a neighbour graph whose lists run nearest first ([`super::normals::knn_graph`]); 0 when
/// no point has such a neighbour.
pub fn median_spacing(graph: &[Vec<(usize, Real)>]) -> Real {
    let mut d: Vec<Real> = graph
        .iter()
        .filter_map(|nbrs| nbrs.iter().map(|&(_, d)| d).find(|d| *d > 0.0))
        .collect();
    if d.is_empty() {
        return 0.0;
    }
    let mid = d.len() / 2;
    *d.select_nth_unstable_by(mid, |a, b| a.total_cmp(b)).1
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Points on two parallel squares `gap` apart, with the normals of both pointing up (as a
    /// spanning tree orients a sheet whose faces it cannot tell apart).
    fn sheet(gap: Real) -> (Vec<Point3>, Vec<Vector3>) {
        let mut points = Vec::new();
        for (layer, z) in [gap / 2.0, -gap / 2.0].into_iter().enumerate() {
            for i in 0..40 {
                for j in 0..40 {
                    // Offset the layers so they do not stack exactly.
                    let o = 0.5 * layer as Real;
                    points.push(Point3::new(
                        (i as Real + o) / 40.0 - 0.5,
                        (j as Real + o) / 40.0 - 0.5,
                        z,
                    ));
                }
            }
        }
        let normals = vec![Vector3::z(); points.len()];
        (points, normals)
    }

    #[test]
    fn the_lower_face_of_a_sheet_turns_down() {
        let (points, mut normals) = sheet(0.03);
        let n = points.len() / 2;
        let flipped =
            flip_by_visibility(&points, &mut normals, 0.025, &VisibilityConfig::default()).unwrap();
        let upper_down = normals[..n].iter().filter(|v| v.z < 0.0).count();
        let lower_down = normals[n..].iter().filter(|v| v.z < 0.0).count();
        assert_eq!(upper_down, 0, "upper face flipped");
        assert!(
            lower_down > n * 9 / 10,
            "{lower_down} of {n} lower normals down"
        );
        assert_eq!(flipped, lower_down);
    }

    #[test]
    fn an_outward_sphere_is_left_alone() {
        let dirs = sphere_directions(3000);
        let points: Vec<Point3> = dirs.iter().map(|d| Point3::from(*d)).collect();
        let mut normals = dirs.clone();
        let spacing = (4.0 * std::f64::consts::PI / 3000.0).sqrt() as Real;
        let flipped =
            flip_by_visibility(&points, &mut normals, spacing, &VisibilityConfig::default())
                .unwrap();
        assert_eq!(flipped, 0);
        // Inward normals on a sphere are seen from outside: they all turn.
        let mut inward: Vec<Vector3> = dirs.iter().map(|d| -*d).collect();
        let flipped =
            flip_by_visibility(&points, &mut inward, spacing, &VisibilityConfig::default())
                .unwrap();
        assert!(flipped > 2900, "{flipped} of 3000 inward normals turned");
    }

    #[test]
    fn the_spacing_skips_duplicates() {
        // Every point twice: the nearest neighbour is the copy, the spacing the next one.
        let graph = vec![
            vec![(1, 0.0), (2, 0.1)],
            vec![(0, 0.0), (3, 0.1)],
            vec![(3, 0.0)],
        ];
        assert_eq!(median_spacing(&graph), 0.1);
        assert_eq!(median_spacing(&[vec![(1, 0.0)]]), 0.0);
    }

    #[test]
    fn bad_settings_are_refused() {
        let (points, mut normals) = sheet(0.03);
        let config = VisibilityConfig {
            margin: 1.5,
            ..Default::default()
        };
        assert!(flip_by_visibility(&points, &mut normals, 0.025, &config).is_err());
        assert!(
            flip_by_visibility(&points, &mut normals, 0.0, &VisibilityConfig::default()).is_err()
        );
    }
}
