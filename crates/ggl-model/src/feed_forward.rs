//! The GEGLU feed-forward layer of the transformer blocks.

use burn::module::Module;
use burn::nn::{Dropout, DropoutConfig, Linear, LinearConfig};
use burn::tensor::{Device, Tensor};

use crate::geglu::geglu;

/// `Linear(W -> 2hW)`, `a * gelu(b)`, dropout, `Linear(hW -> W)`.
#[derive(Module, Debug)]
pub struct GegluFeedForward {
    up: Linear,
    down: Linear,
    dropout: Dropout,
}

impl GegluFeedForward {
    /// Hidden width `mult * width`.
    pub fn new(width: usize, mult: usize, dropout: f64, device: &Device) -> Self {
        GegluFeedForward {
            up: LinearConfig::new(width, 2 * mult * width).init(device),
            down: LinearConfig::new(mult * width, width).init(device),
            dropout: DropoutConfig::new(dropout).init(),
        }
    }

    /// # Shapes
    /// - `x`: `[B, N, W]`, output: `[B, N, W]`
    pub fn forward(&self, x: Tensor<3>) -> Tensor<3> {
        let gated = geglu(self.up.forward(x));
        self.down.forward(self.dropout.forward(gated))
    }
}
