//! The configuration of each sampler on the two kinds of scan: a row of the preset table
//! ([`ggl_core::sampler::preset`], the paper's settings or the ones measured best for the
//! built-in model) with a user's overrides; one place that `ggl reconstruct`, `ggl demo` and
//! `ggl bench` share.

use std::fmt;
use std::str::FromStr;

pub use ggl_core::sampler::Preset;
use ggl_core::sampler::{
    DapsConfig, DpsConfig, GgLangevinConfig, IgrConfig, MapConfig, SamplerDefaults,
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

/// What a user may override; `None` keeps the preset's value.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Overrides {
    /// The row of the preset table the other fields override (benchmark folders made before
    /// there were presets ran the paper's).
    #[serde(default = "paper_preset")]
    pub preset: Preset,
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

fn paper_preset() -> Preset {
    Preset::Paper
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

/// The settings of `kind` for `mode`: the row of `o.preset` with `o` applied. Seed, samples,
/// resolution and frame take their defaults (0, 1, 256, auto); an incomplete scan is
/// [`ReconstructConfig::partial`].
pub fn reconstruct_config(
    mode: ScanMode,
    kind: SamplerKind,
    o: &Overrides,
) -> Result<ReconstructConfig> {
    if o.steps == Some(0) {
        return Err(ModelError::Invalid("steps must be at least 1".into()));
    }
    check("sigma", o.sigma, true)?;
    check("sigma end", o.sigma_end, true)?;
    check("lr", o.lr, false)?;
    check("lambda", o.lambda, false)?;
    check("mu", o.mu, false)?;
    let incomplete = mode == ScanMode::Incomplete;
    let row = o.preset.defaults(mode);
    if o.sigma_end.is_some() && row.sigma_end.is_none() {
        return Err(ModelError::Invalid(format!(
            "the end of sigma's schedule applies to the cosine schedule only: the {} preset \
             holds sigma constant on {} scans",
            o.preset,
            if incomplete { "incomplete" } else { "sparse" }
        )));
    }
    let d = SamplerDefaults {
        steps: o.steps.unwrap_or(row.steps),
        sigma: o.sigma.unwrap_or(row.sigma),
        sigma_end: row.sigma_end.map(|end| o.sigma_end.unwrap_or(end)),
        lr: o.lr.unwrap_or(row.lr),
        lambda: o.lambda.unwrap_or(row.lambda),
        ..row
    };
    let sampler = match kind {
        SamplerKind::GgLangevin => Sampler::GgLangevin(GgLangevinConfig {
            final_denoise: o.final_denoise,
            ..GgLangevinConfig::from_defaults(&d)
        }),
        SamplerKind::Map => Sampler::Map(MapConfig {
            steps: d.steps,
            lr: d.lr,
            xi: MAP_XI,
        }),
        SamplerKind::Dps => Sampler::Dps(DpsConfig {
            steps: o.steps.unwrap_or(row.dps_steps),
            lr: o.lr.unwrap_or(row.dps_lr),
            ..Default::default()
        }),
        SamplerKind::Daps => Sampler::Daps(DapsConfig {
            levels: row.daps_levels,
            inner_steps: (d.steps / row.daps_levels).max(1),
            lr: d.lr,
            ..Default::default()
        }),
        SamplerKind::Encoder => Sampler::Encoder,
    };
    Ok(ReconstructConfig {
        sampler,
        igr: IgrConfig {
            lambda: d.lambda,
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
