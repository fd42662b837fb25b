//! Learning-rate schedules: a linear warm-up, then a constant rate or a cosine decay.

use serde::{Deserialize, Serialize};

/// What the learning rate does after the warm-up.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum LrDecay {
    /// Stay at the peak.
    #[default]
    Constant,
    /// Half a cosine from the peak down to `final_fraction` of it at the last step.
    Cosine,
}

/// A learning rate per step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LrSchedule {
    /// The rate after the warm-up.
    pub peak: f64,
    /// Steps of the linear ramp from `peak / warmup` up to `peak`.
    pub warmup: usize,
    /// What follows the warm-up.
    pub decay: LrDecay,
    /// Where the cosine ends, as a fraction of the peak.
    pub final_fraction: f64,
    /// The step count the cosine spans (the run's total).
    pub steps: usize,
}

impl LrSchedule {
    /// A constant rate.
    pub fn constant(lr: f64) -> Self {
        LrSchedule {
            peak: lr,
            warmup: 0,
            decay: LrDecay::Constant,
            final_fraction: 1.0,
            steps: 1,
        }
    }

    /// The rate of step `k` (0-based). A function of `k` alone, so a resumed run takes the
    /// same rates as an uninterrupted one (extending `steps` on resume stretches the cosine).
    pub fn at(&self, k: usize) -> f64 {
        if k < self.warmup {
            return self.peak * (k + 1) as f64 / self.warmup as f64;
        }
        match self.decay {
            LrDecay::Constant => self.peak,
            LrDecay::Cosine => {
                let span = self.steps.saturating_sub(self.warmup).max(1) as f64;
                let t = ((k - self.warmup) as f64 / span).min(1.0);
                let f = self.final_fraction
                    + (1.0 - self.final_fraction) * 0.5 * (1.0 + (std::f64::consts::PI * t).cos());
                self.peak * f
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn warm_up_then_cosine_to_the_final_fraction() {
        let s = LrSchedule {
            peak: 1e-3,
            warmup: 10,
            decay: LrDecay::Cosine,
            final_fraction: 0.1,
            steps: 110,
        };
        assert!((s.at(0) - 1e-4).abs() < 1e-12);
        assert!((s.at(9) - 1e-3).abs() < 1e-12);
        assert!((s.at(10) - 1e-3).abs() < 1e-12);
        assert!((s.at(60) - 0.55e-3).abs() < 1e-12);
        assert!((s.at(110) - 1e-4).abs() < 1e-12);
        assert!(s.at(30) > s.at(31));
        assert_eq!(LrSchedule::constant(2e-4).at(5000), 2e-4);
    }
}
