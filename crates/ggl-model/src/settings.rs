//! The paper's settings for each sampler on its two benchmark inputs, with a user's
//! overrides: one place that `ggl reconstruct`, `ggl demo` and `ggl bench` share.

use std::fmt;
use std::str::FromStr;

use ggl_core::sampler::{
    DapsConfig, DpsConfig, GgLangevinConfig, IgrConfig, MapConfig, SigmaSchedule,
};
use serde::{Deserialize, Serialize};

/// The kind of input, which picks the paper's settings: sparse scans get the constant
/// schedule, incomplete ones the cosine schedule.
pub use ggl_core::scan::ScanMode;

use crate::reconstruct::{InputFrame, ReconstructConfig, Sampler};
use crate::{ModelError, Result};

/// Which sampler, without its settings.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum SamplerKind {
    /// GG-Langevin.
    GgLangevin,
    /// MAP optimisation.
    Map,
    /// Diffusion posterior sampling.
    Dps,
    /// Decoupled annealed posterior sampling.
    Daps,
    /// The encoder alone.
    Encoder,
}

impl SamplerKind {
    /// Every sampler, in the paper's table order.
    pub const ALL: [SamplerKind; 5] = [
        SamplerKind::Encoder,
        SamplerKind::Map,
        SamplerKind::Dps,
        SamplerKind::Daps,
        SamplerKind::GgLangevin,
    ];

    /// The command-line name.
    pub fn name(self) -> &'static str {
        match self {
            SamplerKind::GgLangevin => "gg-langevin",
            SamplerKind::Map => "map",
            SamplerKind::Dps => "dps",
            SamplerKind::Daps => "daps",
            SamplerKind::Encoder => "encoder",
        }
    }
}

impl fmt::Display for SamplerKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for SamplerKind {
    type Err = ModelError;
    fn from_str(s: &str) -> Result<Self> {
        SamplerKind::ALL
            .into_iter()
            .find(|k| k.name() == s)
            .ok_or_else(|| {
                ModelError::Invalid(format!(
                    "unknown sampler `{s}` (expected gg-langevin, map, dps, daps or encoder)"
                ))
            })
    }
}

/// The weight xi of MAP's latent penalty `xi |u|^2`, which the paper does not give. The prior's
/// latents `u` have unit variance, so `|u|^2` is about the latent length (512 for the built-in
/// model) and this makes the penalty about 0.005, the size of the surface term of a good fit. At
/// 1e-3 the penalty outweighed the loss a hundredfold and pulled every latent towards zero (its
/// surface shrank or vanished on all test shapes tried).
pub const MAP_XI: f32 = 1e-5;

/// What a user may override; `None` keeps the paper's value.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Overrides {
    /// Sampler steps (for DAPS: levels x inner steps in all).
    pub steps: Option<usize>,
    /// Sigma of the constant schedule, or the start of the cosine one.
    pub sigma: Option<f32>,
    /// The end of the cosine schedule.
    pub sigma_end: Option<f32>,
    /// Guidance learning rate.
    pub lr: Option<f32>,
    /// Eikonal weight.
    pub lambda: Option<f32>,
    /// Siren surface-area weight.
    pub mu: Option<f32>,
    /// Denoise GG-Langevin's last latent once with the prior (not in the paper; see
    /// [`GgLangevinConfig::final_denoise`]).
    #[serde(default)]
    pub final_denoise: bool,
    /// Taubin smoothing iterations of the output mesh (the paper: none).
    #[serde(default)]
    pub smooth: usize,
}

fn check(name: &str, v: Option<f32>, positive: bool) -> Result<()> {
    match v {
        Some(x) if !x.is_finite() || x < 0.0 || (positive && x == 0.0) => {
            Err(ModelError::Invalid(format!(
                "{name} must be a {} number, got {x}",
                if positive { "positive" } else { "non-negative" }
            )))
        }
        _ => Ok(()),
    }
}

/// The paper's settings of `kind` for `mode`, with `o` applied. Seed, samples, resolution and
/// frame take their defaults (0, 1, 256, auto); an incomplete scan is
/// [`ReconstructConfig::partial`].
pub fn paper_config(mode: ScanMode, kind: SamplerKind, o: &Overrides) -> Result<ReconstructConfig> {
    if o.steps == Some(0) {
        return Err(ModelError::Invalid("steps must be at least 1".into()));
    }
    check("sigma", o.sigma, true)?;
    check("sigma end", o.sigma_end, true)?;
    check("lr", o.lr, false)?;
    check("lambda", o.lambda, false)?;
    check("mu", o.mu, false)?;
    let incomplete = mode == ScanMode::Incomplete;
    let base = if incomplete {
        GgLangevinConfig::incomplete()
    } else {
        GgLangevinConfig::sparse()
    };
    let steps = o.steps.unwrap_or(base.steps);
    let lr = o.lr.unwrap_or(base.lr);
    let schedule = if incomplete {
        // The paper's proportion: decay over 4/5 of the steps, then hold at the end.
        SigmaSchedule::Cosine {
            start: o.sigma.unwrap_or(0.2),
            end: o.sigma_end.unwrap_or(0.02),
            length: steps * 4 / 5,
        }
    } else {
        SigmaSchedule::Constant {
            sigma: o.sigma.unwrap_or(0.05),
        }
    };
    let sampler = match kind {
        SamplerKind::GgLangevin => Sampler::GgLangevin(GgLangevinConfig {
            steps,
            schedule,
            lr,
            final_denoise: o.final_denoise,
            ..base
        }),
        SamplerKind::Map => Sampler::Map(MapConfig {
            steps,
            lr,
            xi: MAP_XI,
        }),
        SamplerKind::Dps => Sampler::Dps(DpsConfig {
            steps: o.steps.unwrap_or(500),
            lr: o.lr.unwrap_or(0.05),
            ..Default::default()
        }),
        SamplerKind::Daps => {
            let levels = if incomplete { 20 } else { 8 };
            let inner = o.steps.map_or(250, |s| (s / levels).max(1));
            Sampler::Daps(DapsConfig {
                levels,
                inner_steps: inner,
                lr,
                ..Default::default()
            })
        }
        SamplerKind::Encoder => Sampler::Encoder,
    };
    Ok(ReconstructConfig {
        sampler,
        igr: IgrConfig {
            lambda: o.lambda.unwrap_or(if incomplete { 0.01 } else { 0.1 }),
            mu: o.mu.unwrap_or(0.0),
            ..Default::default()
        },
        seed: 0,
        samples: 1,
        resolution: 256,
        encoder_points: None,
        frame: InputFrame::Auto,
        partial: incomplete,
        smooth_iterations: o.smooth,
    })
}
