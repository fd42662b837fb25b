//! The settings of a per-shape fit ([`crate::fit::fit_igr`]): IGR's and DiffCD's.

use ggl_core::surface::visibility::VisibilityConfig;
use serde::{Deserialize, Serialize};

use crate::fit::net::SdfNetConfig;
use crate::{ModelError, Result};

/// Where the normal term's normals come from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
pub enum FitNormals {
    /// The cloud's own normals when it has them; otherwise normals estimated over each
    /// point's nearest neighbours, oriented by a spanning tree as for screened Poisson and
    /// flipped where views from around the cloud see them from their other side
    /// ([`ggl_core::surface::normals::oriented_normals`]). Without
    /// normals IGR's loss holds the zero set to the points but nothing keeps it away from
    /// where there are none, and on thin or open shapes it leaves sheets there.
    Estimate,
    /// The cloud's own normals when it has them, no normal term otherwise.
    Input,
    /// No normal term, even when the cloud has normals.
    Off,
}

/// Settings of an IGR fit. IGR's own: 100 000 steps of 16 384 points, Adam at 0.005 halved
/// every 2000 steps; the defaults are a budget of under a minute on a 2-core CPU (500 steps
/// halving every 250), DiffCD's ([`IgrFitConfig::diffcd`]) 1000 steps halving every 2000.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct IgrFitConfig {
    /// The network.
    pub net: SdfNetConfig,
    /// Adam steps. Default 500.
    pub steps: usize,
    /// Adam's learning rate at the start (IGR: 0.005).
    pub lr: f64,
    /// Steps over which the learning rate halves (IGR: 2000). Default 250.
    pub lr_half_life: usize,
    /// Cloud points per step (IGR: 16 384). Default 1024.
    pub points: usize,
    /// Weight lambda of the eikonal term (IGR: 0.1).
    pub lambda: f32,
    /// Weight tau of the normal term (IGR: 1), used when the cloud has normals.
    pub tau: f32,
    /// The normals of the normal term. IGR's default: [`FitNormals::Estimate`]; DiffCD's
    /// (which fits bare points): [`FitNormals::Input`].
    pub normals: FitNormals,
    /// Neighbours per point for estimated normals and their orientation (as screened
    /// Poisson's). Default 30.
    pub normal_neighbors: usize,
    /// The orientation's penalty on a neighbour off a point's tangent plane (as screened
    /// Poisson's). Default 1.
    pub off_plane_penalty: f32,
    /// The orientation's views from around the cloud, which flip estimated normals seen
    /// from their other side (the far face of a thin part; `views` 0 turns it off). Default
    /// 64 views.
    pub visibility: VisibilityConfig,
    /// Threads each step's points are split over. Default 2.
    pub shards: usize,
    /// The neighbour whose distance is a point's jitter for the eikonal samples (IGR: 50).
    pub jitter_neighbor: usize,
    /// Uniform eikonal points per step, as a fraction of `points` (IGR: 1/8).
    pub uniform_fraction: f32,
    /// Weight of an off-surface term `mean exp(-alpha |f|)` on the uniform points, which
    /// pushes the zero set away from where there are no points (SIREN's; not IGR's, 0).
    pub mu: f32,
    /// Its sharpness alpha (SIREN: 100).
    pub alpha: f32,
    /// Weight of DiffCD's surface-to-scan term, the mean distance from the zero set to the
    /// cloud ([`crate::fit::diffcd`]): 0 for IGR, 1 for DiffCD (the symmetric Chamfer
    /// distance, both halves weighted alike).
    pub surface_to_scan: f32,
    /// Newton steps that move the eikonal points onto the zero set for that term. Default 2.
    pub newton_steps: usize,
    /// Zero-set points whose last Newton residual `|f| / |grad f|` is above this are not
    /// on the surface yet and are left out of the term. Default 0.02.
    pub newton_tolerance: f32,
    /// Seed of the points drawn at each step.
    pub seed: u64,
}

impl Default for IgrFitConfig {
    fn default() -> Self {
        IgrFitConfig {
            net: SdfNetConfig::default(),
            steps: 500,
            lr: 0.005,
            lr_half_life: 250,
            points: 1024,
            lambda: 0.1,
            tau: 1.0,
            normals: FitNormals::Estimate,
            normal_neighbors: 30,
            off_plane_penalty: 1.0,
            visibility: VisibilityConfig::default(),
            shards: 2,
            jitter_neighbor: 50,
            uniform_fraction: 0.125,
            mu: 0.0,
            alpha: 100.0,
            surface_to_scan: 0.0,
            newton_steps: 2,
            newton_tolerance: 0.02,
            seed: 0,
        }
    }
}

impl IgrFitConfig {
    /// DiffCD's fit: IGR's with the surface-to-scan term at weight 1, on the cloud's own
    /// normals only, 1000 steps halving every 2000.
    pub fn diffcd() -> Self {
        IgrFitConfig {
            surface_to_scan: 1.0,
            normals: FitNormals::Input,
            steps: 1000,
            lr_half_life: 2000,
            ..Default::default()
        }
    }
}

impl IgrFitConfig {
    /// Refuse settings that cannot fit.
    pub fn validate(&self) -> Result<()> {
        self.net.validate()?;
        let bad = |m: &str| Err(ModelError::InvalidSetting(format!("IGR fit: {m}")));
        if self.steps == 0 || self.points == 0 {
            return bad("steps and points must be at least 1");
        }
        if !(self.lr.is_finite() && self.lr > 0.0) || self.lr_half_life == 0 {
            return bad("the learning rate and its half-life must be positive");
        }
        if !(self.lambda >= 0.0
            && self.tau >= 0.0
            && self.lambda.is_finite()
            && self.tau.is_finite())
        {
            return bad("lambda and tau must be finite and non-negative");
        }
        if self.shards == 0 || self.normal_neighbors < 3 {
            return bad("shards must be at least 1 and normal_neighbors at least 3");
        }
        if !(self.off_plane_penalty.is_finite() && self.off_plane_penalty >= 0.0) {
            return bad("the off-plane penalty must be finite and non-negative");
        }
        if let Err(e) = self.visibility.validate() {
            return bad(&e.to_string());
        }
        if !(0.0..=4.0).contains(&self.uniform_fraction) || self.jitter_neighbor == 0 {
            return bad("uniform_fraction must be in 0..=4 and jitter_neighbor at least 1");
        }
        if !(self.surface_to_scan >= 0.0 && self.surface_to_scan.is_finite()) {
            return bad("the surface-to-scan weight must be finite and non-negative");
        }
        if self.surface_to_scan > 0.0
            && (self.newton_steps == 0
                || !(self.newton_tolerance.is_finite() && self.newton_tolerance > 0.0))
        {
            return bad(
                "the surface-to-scan term needs at least 1 Newton step and a positive tolerance",
            );
        }
        Ok(())
    }
}
