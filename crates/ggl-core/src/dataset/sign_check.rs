//! How often a mesh's signed distance gets inside and outside right, measured against the exact
//! generalised winding number: the check behind `ggl data signs`.

use rayon::prelude::*;
use serde::Serialize;

use crate::bounding_volume::Aabb;
use crate::error::Result;
use crate::math::{Point3, Real};
use crate::query::{MeshSdf, SignMode};
use crate::rng::seeded;
use crate::sampling::{SurfaceSampler, sample_near_surface, sample_uniform_box};
use crate::shape::TriMesh;

/// Which points a sign check draws, in the unit-sphere frame that `ggl data prepare` uses.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct SignCheckConfig {
    /// Uniform points in `[-1, 1]^3`. Default 4096.
    pub volume: usize,
    /// Near-surface points (surface samples moved by a normal offset per axis). Default 4096.
    pub near: usize,
    /// Standard deviation of the near-surface offsets. Default 0.01, as `ggl data prepare`.
    pub near_std: Real,
    /// Seed of the points.
    pub seed: u64,
}

impl Default for SignCheckConfig {
    fn default() -> Self {
        SignCheckConfig {
            volume: 4096,
            near: 4096,
            near_std: 0.01,
            seed: 0,
        }
    }
}

/// Agreement of one sign rule with the exact winding number, on the two kinds of points.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Agreement {
    /// Fraction of uniform points whose sign matches.
    pub volume: f64,
    /// Fraction of near-surface points whose sign matches.
    pub near: f64,
}

/// The outcome of [`check_signs`] on one mesh.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SignCheck {
    /// Triangles of the mesh.
    pub triangles: usize,
    /// Connected pieces of the mesh.
    pub components: usize,
    /// Every edge shared by exactly two triangles.
    pub closed: bool,
    /// The rule that [`SignMode::Auto`] chose (`"pseudo-normal"` or `"winding-number"`).
    pub default_rule: &'static str,
    /// The default rule (what training data and evaluation use).
    pub default: Agreement,
    /// Pseudo-normals, whatever the mesh.
    pub pseudo_normal: Agreement,
    /// The hierarchical (fast) winding number.
    pub winding_number: Agreement,
}

/// Normalise `mesh` to the unit sphere as `ggl data prepare` does, draw its uniform and
/// near-surface points, and compare the sign of every rule with the exact winding number
/// (inside where `|w| >= 1/2`). Costs `points x triangles` solid angles.
pub fn check_signs(mesh: &TriMesh, config: &SignCheckConfig) -> Result<SignCheck> {
    let (unit, _) = mesh.normalized()?;
    let sdf = MeshSdf::new(&unit)?;
    let sampler = SurfaceSampler::new(&unit)?;
    let mut rng = seeded(config.seed);
    let box_ = Aabb::new(Point3::new(-1.0, -1.0, -1.0), Point3::new(1.0, 1.0, 1.0));
    let volume = sample_uniform_box(&box_, config.volume, &mut rng);
    let near = sample_near_surface(&sampler, config.near, config.near_std, &mut rng)?;
    let truth = |pts: &[Point3]| -> Vec<bool> {
        pts.par_iter()
            .map(|p| sdf.exact_winding_number(p).abs() >= 0.5)
            .collect()
    };
    let (truth_volume, truth_near) = (truth(&volume), truth(&near));
    let agreement = |rule: &MeshSdf| {
        let rate = |pts: &[Point3], truth: &[bool]| {
            let inside = rule.signed_distances(pts);
            let same = inside
                .iter()
                .zip(truth)
                .filter(|(d, t)| (**d < 0.0) == **t)
                .count();
            same as f64 / pts.len().max(1) as f64
        };
        Agreement {
            volume: rate(&volume, &truth_volume),
            near: rate(&near, &truth_near),
        }
    };
    let default_rule = match sdf.effective_sign_mode() {
        SignMode::PseudoNormal => "pseudo-normal",
        _ => "winding-number",
    };
    Ok(SignCheck {
        triangles: unit.triangles.len(),
        components: unit.connected_components(),
        closed: sdf.is_closed(),
        default_rule,
        default: agreement(&sdf),
        pseudo_normal: agreement(&sdf.clone().with_sign_mode(SignMode::PseudoNormal)),
        winding_number: agreement(&sdf.clone().with_sign_mode(SignMode::WindingNumber)),
    })
}
