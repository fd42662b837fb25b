use serde::{Deserialize, Serialize};

use crate::math::Real;

/// The noise level of GG-Langevin at each step.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "lowercase")]
pub enum SigmaSchedule {
    /// The same sigma at every step (sparse scans: 0.05).
    Constant {
        /// The noise level.
        sigma: Real,
    },
    /// `end + (start - end) (1 + cos(pi k / length)) / 2` for `k <= length`, then `end`
    /// (incomplete scans: 0.2 -> 0.02 over 4000 steps).
    Cosine {
        /// Sigma at step 0.
        start: Real,
        /// Sigma from step `length` on.
        end: Real,
        /// Steps of the decay.
        length: usize,
    },
}

impl SigmaSchedule {
    /// The paper's schedule for incomplete scans: cosine from 0.2 to 0.02 over 4000 steps.
    pub fn incomplete() -> Self {
        super::preset::PAPER_INCOMPLETE.schedule()
    }

    /// Sigma at step `k`.
    pub fn sigma(&self, k: usize) -> Real {
        match *self {
            SigmaSchedule::Constant { sigma } => sigma,
            SigmaSchedule::Cosine { start, end, length } => {
                if k >= length || length == 0 {
                    end
                } else {
                    let c = (std::f64::consts::PI * k as f64 / length as f64).cos() as Real;
                    end + (start - end) * (1.0 + c) / 2.0
                }
            }
        }
    }
}

/// Karras et al.'s schedule: `n` levels from `max` to `min` with exponent `rho`.
pub fn karras(max: Real, min: Real, n: usize, rho: Real) -> Vec<Real> {
    if n <= 1 {
        return vec![max];
    }
    let (a, b) = (max.powf(1.0 / rho), min.powf(1.0 / rho));
    (0..n)
        .map(|i| (a + (b - a) * i as Real / (n - 1) as Real).powf(rho))
        .collect()
}
