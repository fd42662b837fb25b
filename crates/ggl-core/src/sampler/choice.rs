//! The choice of sampler and its settings on the two kinds of scan: a row of the preset table
//! ([`crate::sampler::preset`], the paper's settings or the ones measured best for the built-in
//! model) with a user's overrides. `ggl reconstruct`, `ggl demo` and `ggl bench` all configure
//! their samplers here.

use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::math::Real;
use crate::sampler::{
    DapsConfig, DpsConfig, GgLangevinConfig, IgrConfig, MapConfig, Preset, SamplerDefaults,
};
use crate::scan::ScanMode;

/// Which sampler, without its settings.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
#[serde(rename_all = "kebab-case")]
pub enum SamplerKind {
    /// GG-Langevin (the paper's Algorithm 1).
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
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        SamplerKind::ALL
            .into_iter()
            .find(|k| k.name() == s)
            .ok_or_else(|| {
                Error::InvalidArgument(format!(
                    "unknown sampler `{s}` (expected gg-langevin, map, dps, daps or encoder)"
                ))
            })
    }
}

/// A way to reconstruct a surface: one of the samplers in the learned model's latent space, or
/// a method with no learned model. The rows of `ggl bench` and the choices of `ggl reconstruct
/// --sampler`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Method {
    /// One of the samplers.
    Sampler(SamplerKind),
    /// Screened Poisson reconstruction with normals estimated from the points
    /// ([`crate::surface::poisson_reconstruct`]).
    Poisson,
    /// A network fitted to the input alone with IGR's loss (`ggl_model::fit`).
    Igr,
    /// The same fit with DiffCD's loss.
    DiffCd,
    /// The sphere around the input's centre whose radius is the points' mean distance from
    /// it: the benchmark's trivial reference.
    Sphere,
}

impl Method {
    /// Every method: the samplers in the paper's table order, then the others.
    pub const ALL: [Method; 9] = [
        Method::Sampler(SamplerKind::Encoder),
        Method::Sampler(SamplerKind::Map),
        Method::Sampler(SamplerKind::Dps),
        Method::Sampler(SamplerKind::Daps),
        Method::Sampler(SamplerKind::GgLangevin),
        Method::Poisson,
        Method::Igr,
        Method::DiffCd,
        Method::Sphere,
    ];

    /// Its name on the command line and in files.
    pub fn name(self) -> &'static str {
        match self {
            Method::Sampler(k) => k.name(),
            Method::Poisson => "poisson",
            Method::Igr => "igr",
            Method::DiffCd => "diffcd",
            Method::Sphere => "sphere",
        }
    }

    /// The names of `methods`.
    pub fn names(methods: &[Method]) -> Vec<&'static str> {
        methods.iter().map(|m| m.name()).collect()
    }
}

impl fmt::Display for Method {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Method {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        Method::ALL
            .into_iter()
            .find(|m| m.name() == s)
            .ok_or_else(|| {
                Error::InvalidArgument(format!(
                    "unknown method `{s}` (expected one of {})",
                    Method::names(&Method::ALL).join(", ")
                ))
            })
    }
}

/// The sampler that turns the encoding into the final latent, with its settings.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "name", rename_all = "kebab-case")]
pub enum Sampler {
    /// GG-Langevin (the paper's method).
    GgLangevin(GgLangevinConfig),
    /// Adam on the loss plus a latent norm penalty.
    Map(MapConfig),
    /// Diffusion posterior sampling.
    Dps(DpsConfig),
    /// Decoupled annealed posterior sampling.
    Daps(DapsConfig),
    /// The encoder's latent, decoded as is.
    Encoder,
}

/// The weight xi of MAP's latent penalty `xi |u|^2`, which the paper does not give. The prior's
/// latents `u` have unit variance, so `|u|^2` is about the latent length (512 for the built-in
/// model) and this makes the penalty about 0.005, the size of the surface term of a good fit. At
/// 1e-3 the penalty outweighed the loss a hundredfold and pulled every latent towards zero (its
/// surface shrank or vanished on all test shapes tried).
pub const MAP_XI: Real = 1e-5;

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
    pub sigma: Option<Real>,
    /// The end of the cosine schedule.
    pub sigma_end: Option<Real>,
    /// Guidance learning rate.
    pub lr: Option<Real>,
    /// Eikonal weight.
    pub lambda: Option<Real>,
    /// Siren surface-area weight.
    pub mu: Option<Real>,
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

fn check(name: &str, v: Option<Real>, positive: bool) -> Result<()> {
    match v {
        Some(x) if !x.is_finite() || x < 0.0 || (positive && x == 0.0) => {
            Err(Error::InvalidArgument(format!(
                "{name} must be a {} number, got {x}",
                if positive { "positive" } else { "non-negative" }
            )))
        }
        _ => Ok(()),
    }
}

/// The settings of `kind` for `mode`, the row of `o.preset` with `o` applied: the sampler and
/// the geometric loss it is guided by.
pub fn sampler_config(
    mode: ScanMode,
    kind: SamplerKind,
    o: &Overrides,
) -> Result<(Sampler, IgrConfig)> {
    if o.steps == Some(0) {
        return Err(Error::InvalidArgument("steps must be at least 1".into()));
    }
    check("sigma", o.sigma, true)?;
    check("sigma end", o.sigma_end, true)?;
    check("lr", o.lr, false)?;
    check("lambda", o.lambda, false)?;
    check("mu", o.mu, false)?;
    let row = o.preset.defaults(mode);
    if o.sigma_end.is_some() && row.sigma_end.is_none() {
        return Err(Error::InvalidArgument(format!(
            "the end of sigma's schedule applies to the cosine schedule only: the {} preset \
             holds sigma constant on {} scans",
            o.preset,
            if mode == ScanMode::Incomplete {
                "incomplete"
            } else {
                "sparse"
            }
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
    let igr = IgrConfig {
        lambda: d.lambda,
        mu: o.mu.unwrap_or(0.0),
        ..Default::default()
    };
    Ok((sampler, igr))
}
