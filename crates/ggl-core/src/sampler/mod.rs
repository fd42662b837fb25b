//! Sampling in the latent space: GG-Langevin (half-denoising Langevin with geometric
//! guidance through Adam) and the paper's comparison samplers, written against traits so that
//! other tools can embed them and tests can drive them with analytic stand-ins.

mod adam;
mod baselines;
mod choice;
mod gg_langevin;
mod igr;
mod model;
pub mod preset;
mod schedule;
pub mod toy;
mod unconditional;

pub use adam::Adam;
pub use baselines::{DapsConfig, DpsConfig, MapConfig, daps, dps, map};
pub use choice::{MAP_XI, Method, Overrides, Sampler, SamplerKind, sampler_config};
pub use gg_langevin::{GgLangevinConfig, GuidanceStep, gg_langevin};
pub use igr::{
    IgrConfig, IgrGuidance, IgrPoints, draw_igr_points, igr_loss_at, igr_loss_value, igr_step,
};
pub use model::{Guidance, LatentSdf, LossAndGradient, LossWeights, NoisePredictor};
pub use preset::{Preset, SamplerDefaults};
pub use schedule::{SigmaSchedule, karras};
pub use unconditional::{PriorSamplingConfig, sample_prior};

use serde::Serialize;

use crate::math::Real;

/// What a sampler returns: the final latent and the loss trace.
pub type Sampled = (Vec<Real>, Vec<TracePoint>);

/// The callback a sampler reports each step to.
pub type OnStep<'a> = &'a mut dyn FnMut(&StepInfo);

/// What a sampler reports after each step.
#[derive(Clone, Copy, Debug)]
pub struct StepInfo {
    /// Steps done.
    pub step: usize,
    /// Steps in all.
    pub steps: usize,
    /// The noise level of the step.
    pub sigma: Real,
    /// The guidance loss at the step.
    pub loss: Real,
}

/// One point of the loss trace (every 10 steps).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct TracePoint {
    /// The step.
    pub step: usize,
    /// Its sigma.
    pub sigma: Real,
    /// The guidance loss.
    pub loss: Real,
    /// Its surface term.
    pub surface: Real,
    /// Its eikonal term.
    pub eikonal: Real,
}

impl TracePoint {
    fn new(step: usize, sigma: Real, l: &LossAndGradient) -> Self {
        TracePoint {
            step,
            sigma,
            loss: l.loss,
            surface: l.surface,
            eikonal: l.eikonal,
        }
    }
}

/// What every sampler records of its steps: the loss trace (every 10 steps and the last) and
/// the report to its caller after each step.
struct Progress<'a> {
    steps: usize,
    trace: Vec<TracePoint>,
    on_step: OnStep<'a>,
}

impl<'a> Progress<'a> {
    fn new(steps: usize, on_step: OnStep<'a>) -> Self {
        Progress {
            steps,
            trace: Vec::new(),
            on_step,
        }
    }

    /// Step `k` (from 0) at noise level `sigma` with guidance loss `l` is done.
    fn record(&mut self, k: usize, sigma: Real, l: &LossAndGradient) {
        if k.is_multiple_of(10) || k + 1 == self.steps {
            self.trace.push(TracePoint::new(k, sigma, l));
        }
        (self.on_step)(&StepInfo {
            step: k + 1,
            steps: self.steps,
            sigma,
            loss: l.loss,
        });
    }
}
