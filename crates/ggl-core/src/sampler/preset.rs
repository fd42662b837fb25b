//! The settings every sampler starts from on the two kinds of scan: one table for the whole of
//! ggl (`ggl reconstruct`, `ggl demo`, `ggl bench` and the library's configs read it).
//!
//! Two presets: the paper's settings (Section 4, "Hyperparameters", and its appendix "Noise
//! schedule"; DPS and DAPS as the paper's comparison runs them) and the settings measured best
//! for ggl's built-in model (BENCHMARKS.md, "Choosing the defaults"), which are the default.

use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Serialize};

use super::SigmaSchedule;
use crate::math::Real;
use crate::scan::ScanMode;

/// Which row of the table a reconstruction starts from.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
#[serde(rename_all = "kebab-case")]
pub enum Preset {
    /// Measured best for the built-in model on the held-out shapes (BENCHMARKS.md, "Choosing
    /// the defaults").
    #[default]
    Tuned,
    /// The paper's settings.
    Paper,
}

impl Preset {
    /// Both presets, the default first.
    pub const ALL: [Preset; 2] = [Preset::Tuned, Preset::Paper];

    /// The command-line name.
    pub fn name(self) -> &'static str {
        match self {
            Preset::Tuned => "tuned",
            Preset::Paper => "paper",
        }
    }

    /// The row for `mode` (clean input takes the sparse row).
    pub fn defaults(self, mode: ScanMode) -> SamplerDefaults {
        match (self, mode) {
            (Preset::Paper, ScanMode::Incomplete) => PAPER_INCOMPLETE,
            (Preset::Paper, _) => PAPER_SPARSE,
            (Preset::Tuned, ScanMode::Incomplete) => TUNED_INCOMPLETE,
            (Preset::Tuned, _) => TUNED_SPARSE,
        }
    }
}

impl fmt::Display for Preset {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Preset {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        Preset::ALL
            .into_iter()
            .find(|p| p.name() == s)
            .ok_or_else(|| format!("unknown preset `{s}` (expected tuned or paper)"))
    }
}

/// One row of the table.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct SamplerDefaults {
    /// Steps N of GG-Langevin and MAP, and of DAPS in all (levels x inner steps).
    pub steps: usize,
    /// GG-Langevin's noise level: the constant sigma, or sigma_max of the cosine schedule.
    pub sigma: Real,
    /// sigma_min of the cosine schedule, which decays over 4/5 of the steps and then holds;
    /// `None`: sigma stays constant.
    pub sigma_end: Option<Real>,
    /// The guidance step size beta (Adam's learning rate) of GG-Langevin, MAP and DAPS.
    pub lr: Real,
    /// The eikonal weight lambda of the geometric loss (the paper's Eq. 5), for every sampler.
    pub lambda: Real,
    /// DPS's noise levels (its schedule, not a budget).
    pub dps_steps: usize,
    /// DPS's Adam step.
    pub dps_lr: Real,
    /// DAPS's annealing levels.
    pub daps_levels: usize,
}

impl SamplerDefaults {
    /// GG-Langevin's schedule over [`SamplerDefaults::steps`].
    pub fn schedule(&self) -> SigmaSchedule {
        match self.sigma_end {
            None => SigmaSchedule::Constant { sigma: self.sigma },
            Some(end) => SigmaSchedule::Cosine {
                start: self.sigma,
                end,
                length: self.steps * 4 / 5,
            },
        }
    }
}

/// The paper's sparse-scan settings: N = 2000, constant sigma = 0.05, beta = 0.03,
/// lambda = 0.1 (Section 4, "Hyperparameters").
pub const PAPER_SPARSE: SamplerDefaults = SamplerDefaults {
    steps: 2000,
    sigma: 0.05,
    sigma_end: None,
    lr: 0.03,
    lambda: 0.1,
    dps_steps: 500,
    dps_lr: 0.05,
    daps_levels: 8,
};

/// The paper's incomplete-scan settings: N = 5000, sigma annealed from 0.2 to 0.02 by a cosine
/// over 4000 steps then held, beta = 0.05, lambda = 0.01 (Section 4 and the appendix "Noise
/// schedule").
pub const PAPER_INCOMPLETE: SamplerDefaults = SamplerDefaults {
    steps: 5000,
    sigma: 0.2,
    sigma_end: Some(0.02),
    lr: 0.05,
    lambda: 0.01,
    dps_steps: 500,
    dps_lr: 0.05,
    daps_levels: 20,
};

/// The built-in model's sparse-scan settings (BENCHMARKS.md, "Choosing the defaults"): the
/// paper's with a third of its guidance step. On 8 held-out shapes the paper's lr 0.03 gave
/// CD x100 1.01 / CA 14.6 (rougher than the encoder's 1.20 / 12.4), lr 0.01 0.91 / 12.0; the
/// paper's lambda stayed best (0.01: 1.88, 0.3: 1.38).
pub const TUNED_SPARSE: SamplerDefaults = SamplerDefaults {
    lr: 0.01,
    ..PAPER_SPARSE
};

/// The built-in model's incomplete-scan settings (BENCHMARKS.md, "Choosing the defaults"): the
/// paper's schedule over 1000 steps instead of 5000, with lr 0.02 and lambda 0.1. On 4
/// held-out shapes and the trilinear pair built in before, the paper's settings gave CD x100
/// 4.84 / CA 34.7, 1000 steps 2.52 / 28.0, and 1000 steps at lr 0.02 and lambda 0.03 1.95 /
/// 21.1 (the encoder: 6.01 / 24.7): along the longer chain the guidance keeps reshaping the
/// field to the scan's noise at sigma = 0.02, where the prior removes little of it. On the
/// B-spline decoder built in now and all 20 held-out shapes, lambda 0.1 gave 1.87 / 16.9
/// against 1.91 / 17.6 at 0.03, and every other sampler gained with it too.
pub const TUNED_INCOMPLETE: SamplerDefaults = SamplerDefaults {
    steps: 1000,
    lr: 0.02,
    lambda: 0.1,
    ..PAPER_INCOMPLETE
};
