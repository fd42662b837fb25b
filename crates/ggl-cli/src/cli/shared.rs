//! Argument groups that several commands share: the model, the meshing resolution, the
//! sampler's preset and overrides, and the frame of an input cloud.

use std::path::{Path, PathBuf};

use clap::builder::TypedValueParser;
use clap::{Args, ValueEnum};
use ggl_core::sampler::{Overrides, Preset};
use ggl_core::scan::ScanMode;

/// The meshing resolution of every command that meshes.
pub const RESOLUTION: usize = 256;

/// `--model`.
#[derive(Debug, Args)]
pub struct ModelArgs {
    /// Model folder with vae/ and prior/ run folders (default: the model built into ggl).
    #[arg(long)]
    pub model: Option<PathBuf>,
}

impl ModelArgs {
    /// The folder, if one was given.
    pub fn dir(&self) -> Option<&Path> {
        self.model.as_deref()
    }

    /// How reports name the model.
    pub fn describe(&self) -> String {
        self.model
            .as_ref()
            .map_or("embedded default".into(), |d| d.display().to_string())
    }
}

/// `--resolution`.
#[derive(Debug, Args)]
pub struct MeshArgs {
    /// Marching-cubes resolution: cells per axis over the model's box [-1, 1]^3 (16 to 1024;
    /// the paper evaluates on a 257^3 grid of points).
    #[arg(long, default_value_t = RESOLUTION, value_parser = clap::value_parser!(u16).range(16..=1024).map(usize::from))]
    pub resolution: usize,
}

/// The sampler settings that `reconstruct`, `demo` and `bench` share: a preset and the numbers
/// that override it.
#[derive(Debug, Args)]
pub struct SamplerArgs {
    #[arg(long, value_enum, default_value_t = Preset::Tuned, help = preset_help())]
    pub preset: Preset,
    /// Sampler steps (for DAPS: levels x inner steps in all; default: the preset's).
    #[arg(long)]
    pub steps: Option<usize>,
    /// Sigma of the constant schedule, or the start of the cosine one (default: the preset's).
    #[arg(long)]
    pub sigma: Option<f32>,
    /// The end of the cosine schedule, which decays over 4/5 of the steps (default: the
    /// preset's).
    #[arg(long)]
    pub sigma_end: Option<f32>,
    /// Learning rate (beta) of the guidance step (default: the preset's).
    #[arg(long)]
    pub lr: Option<f32>,
    /// Weight of the eikonal term (default: the preset's).
    #[arg(long)]
    pub lambda: Option<f32>,
}

impl SamplerArgs {
    /// The preset and its overrides; the other fields of [`Overrides`] take their defaults.
    pub fn overrides(&self) -> Overrides {
        Overrides {
            preset: self.preset,
            steps: self.steps,
            sigma: self.sigma,
            sigma_end: self.sigma_end,
            lr: self.lr,
            lambda: self.lambda,
            ..Default::default()
        }
    }
}

/// The help of `--preset`, written from the preset table so that it cannot go stale.
fn preset_help() -> String {
    let row = |p: Preset, m: ScanMode| {
        let d = p.defaults(m);
        let sigma = match d.sigma_end {
            None => format!("sigma {}", d.sigma),
            Some(end) => format!("sigma {} -> {end} (cosine)", d.sigma),
        };
        format!(
            "{} steps, {sigma}, lr {}, lambda {}",
            d.steps, d.lr, d.lambda
        )
    };
    let mut text = String::from(
        "Which settings the sampler starts from; the options below override them one by one.",
    );
    for (p, what) in [
        (Preset::Tuned, "measured best for the built-in model"),
        (Preset::Paper, "the paper's"),
    ] {
        text.push_str(&format!(
            " {p}: {what}; sparse scans: {}; incomplete scans: {}.",
            row(p, ScanMode::Sparse),
            row(p, ScanMode::Incomplete)
        ));
    }
    text
}

/// What a reconstruction may add to the paper's method (both off by default).
#[derive(Debug, Args)]
pub struct ExtrasArgs {
    /// Denoise GG-Langevin's last latent once with the prior (z - sigma eps_hat), which the
    /// paper does not do.
    #[arg(long)]
    pub final_denoise: bool,
    /// Taubin smoothing iterations of the output mesh (lambda 0.5, mu -0.53); 0, the default,
    /// keeps the marching-cubes mesh as the paper does.
    #[arg(long, default_value_t = 0)]
    pub smooth: usize,
}

/// The choices of `--frame` ([`ggl_model::reconstruct::InputFrame`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum FrameArg {
    /// Object when the cloud looks centred on its origin, world otherwise.
    Auto,
    /// Scale by the largest point norm about the cloud's own origin (the paper's).
    #[value(alias = "max-norm")]
    Object,
    /// Centre on the bounding box (a cloud in an arbitrary world frame).
    #[value(alias = "unit-sphere")]
    World,
}

impl From<FrameArg> for ggl_model::reconstruct::InputFrame {
    fn from(f: FrameArg) -> Self {
        match f {
            FrameArg::Auto => Self::Auto,
            FrameArg::Object => Self::Object,
            FrameArg::World => Self::World,
        }
    }
}
