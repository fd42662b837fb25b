//! The network of a per-shape fit: an MLP signed distance function with softplus activations,
//! a skip connection and the geometric initialisation of IGR (Gropp et al. 2020, section 4,
//! after Atzmon and Lipman's SAL), so that it starts as the signed distance of a sphere.

use burn::module::{Module, Param};
use burn::nn::Linear;
use burn::tensor::activation::{sigmoid, softplus};
use burn::tensor::{Device, Tensor, TensorData};
use ggl_core::math::{Point3, Real};
use ggl_core::rng::seeded;
use rand_distr::{Distribution, Normal};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::{ModelError, Result};

/// The shape of the network. IGR's is 8 layers of 512 with the skip after the fourth; the
/// defaults are a smaller network that fits a scan in about a minute on a 2-core CPU.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SdfNetConfig {
    /// Hidden layers (IGR: 8). Default 4.
    pub layers: usize,
    /// Their width (IGR: 512). Default 128.
    pub width: usize,
    /// The hidden layer whose input is the previous layer's output concatenated with the
    /// point again, both divided by sqrt(2) (IGR: 4, the middle); 0: no skip. Default 2.
    pub skip: usize,
    /// Sharpness of the softplus activations (IGR: 100).
    pub beta: f32,
    /// Radius of the sphere the initialisation starts from. Default 0.5.
    pub radius: f32,
    /// Seed of the initial weights.
    pub seed: u64,
}

impl Default for SdfNetConfig {
    fn default() -> Self {
        SdfNetConfig {
            layers: 4,
            width: 128,
            skip: 2,
            beta: 100.0,
            radius: 0.5,
            seed: 0,
        }
    }
}

impl SdfNetConfig {
    /// Refuse sizes that make no network.
    pub fn validate(&self) -> Result<()> {
        let bad = |m: String| Err(ModelError::InvalidSetting(format!("SDF network: {m}")));
        if self.layers == 0 || self.width < 8 {
            return bad(format!(
                "needs at least one layer of width 8 (got {} of {})",
                self.layers, self.width
            ));
        }
        if self.skip >= self.layers {
            return bad(format!(
                "the skip layer {} must come before the last hidden layer ({})",
                self.skip, self.layers
            ));
        }
        if !(self.beta.is_finite() && self.beta > 0.0) {
            return bad(format!("beta must be positive, got {}", self.beta));
        }
        if !(self.radius.is_finite() && self.radius > 0.0) {
            return bad(format!("radius must be positive, got {}", self.radius));
        }
        Ok(())
    }
}

/// The network: `f(x)` for points `x` in the unit-sphere frame.
#[derive(Module, Debug)]
pub struct SdfNet {
    hidden: Vec<Linear>,
    out: Linear,
    skip: usize,
    beta: f32,
}

fn linear(weight: Vec<f32>, bias: Vec<f32>, shape: [usize; 2], device: &Device) -> Linear {
    Linear {
        weight: Param::from_tensor(Tensor::from_data(TensorData::new(weight, shape), device)),
        bias: Some(Param::from_tensor(Tensor::from_data(
            TensorData::new(bias, [shape[1]]),
            device,
        ))),
    }
}

impl SdfNet {
    /// A network with IGR's geometric initialisation: hidden weights `N(0, 2 / out)`, zero
    /// biases, the last layer's weights `N(sqrt(pi / in), 1e-4^2)` and its bias `-radius`,
    /// so that `f(x)` starts close to `|x| - radius`.
    pub fn new(config: &SdfNetConfig, device: &Device) -> Result<Self> {
        config.validate()?;
        let mut rng = seeded(config.seed);
        let w = config.width;
        let mut hidden = Vec::with_capacity(config.layers);
        for i in 0..config.layers {
            let input = match i {
                0 => 3,
                _ => w,
            };
            // The layer before the skip makes room for the point's 3 channels.
            let output = if config.skip > 0 && i + 1 == config.skip {
                w - 3
            } else {
                w
            };
            let normal = Normal::new(0.0, (2.0 / output as f64).sqrt()).expect("finite");
            let weight = (0..input * output)
                .map(|_| normal.sample(&mut rng) as f32)
                .collect();
            hidden.push(linear(weight, vec![0.0; output], [input, output], device));
        }
        let mean = (std::f64::consts::PI / w as f64).sqrt();
        let normal = Normal::new(mean, 1e-4).expect("finite");
        let weight = (0..w).map(|_| normal.sample(&mut rng) as f32).collect();
        let out = linear(weight, vec![-config.radius], [w, 1], device);
        Ok(SdfNet {
            hidden,
            out,
            skip: config.skip,
            beta: config.beta,
        })
    }

    /// `f(x)`, `x` `[N, 3]` → `[N]`.
    pub fn forward(&self, x: Tensor<2>) -> Tensor<1> {
        let mut h = x.clone();
        for (i, l) in self.hidden.iter().enumerate() {
            if self.skip > 0 && i == self.skip {
                h = Tensor::cat(vec![h, x.clone()], 1).mul_scalar(std::f32::consts::FRAC_1_SQRT_2);
            }
            h = softplus(l.forward(h), self.beta as f64);
        }
        self.out.forward(h).squeeze_dim(1)
    }

    /// `f(x)` and its exact gradient in `x` by forward-mode tangents (for `h = softplus(W x +
    /// b)` the tangent is `sigmoid(beta (W x + b)) * (W dx)`), both differentiable in the
    /// weights: `x` `[N, 3]` → `([N], [N, 3])`.
    pub fn forward_with_gradient(&self, x: Tensor<2>) -> (Tensor<1>, Tensor<2>) {
        let [n, _] = x.dims();
        let device = x.device();
        // Tangents axis-major: row `a * N + i` is d/dx_a at point i.
        let eye: Vec<f32> = (0..3)
            .flat_map(|a| (0..n).flat_map(move |_| (0..3).map(move |c| (a == c) as u8 as f32)))
            .collect();
        let eye = Tensor::<2>::from_data(TensorData::new(eye, [3 * n, 3]), &device);
        let (mut h, mut dh) = (x.clone(), eye.clone());
        for (i, l) in self.hidden.iter().enumerate() {
            if self.skip > 0 && i == self.skip {
                let s = std::f32::consts::FRAC_1_SQRT_2;
                h = Tensor::cat(vec![h, x.clone()], 1).mul_scalar(s);
                dh = Tensor::cat(vec![dh, eye.clone()], 1).mul_scalar(s);
            }
            let pre = l.forward(h);
            let width = pre.dims()[1];
            let slope = sigmoid(pre.clone().mul_scalar(self.beta)).unsqueeze_dim::<3>(0);
            let dpre = dh.matmul(l.weight.val()).reshape([3, n, width]);
            dh = (dpre * slope).reshape([3 * n, width]);
            h = softplus(pre, self.beta as f64);
        }
        let f = self.out.forward(h).squeeze_dim(1);
        let df = dh
            .matmul(self.out.weight.val())
            .reshape([3, n])
            .swap_dims(0, 1);
        (f, df)
    }

    /// Layers: the hidden ones, then the output layer.
    pub fn layer_count(&self) -> usize {
        self.hidden.len() + 1
    }

    fn layer(&self, i: usize) -> &Linear {
        self.hidden.get(i).unwrap_or(&self.out)
    }

    /// The weight `[in, out]` of layer `i` (hidden layers first, then the output layer), as
    /// the tensor the loss is differentiated through.
    pub fn weight(&self, i: usize) -> Tensor<2> {
        self.layer(i).weight.val()
    }

    /// The same network with entry `k` (row-major) of layer `i`'s weight moved by `delta`:
    /// for checks of the gradient against finite differences.
    pub fn nudged(&self, i: usize, k: usize, delta: f32) -> Self {
        let mut net = self.clone();
        let w = net.weight(i);
        let (device, shape) = (w.device(), w.dims());
        let mut v = w.into_data().try_to_vec::<f32>().expect("f32 weights");
        v[k] += delta;
        let layer = if i < net.hidden.len() {
            &mut net.hidden[i]
        } else {
            &mut net.out
        };
        layer.weight = Param::from_tensor(Tensor::from_data(TensorData::new(v, shape), &device));
        net
    }

    /// `f` at `points`, in batches spread over the threads (no gradient).
    pub fn evaluate(&self, points: &[Point3], device: &Device) -> Vec<Real> {
        points
            .par_chunks(16_384)
            .map(|chunk| {
                let flat: Vec<f32> = chunk.iter().flat_map(|p| [p.x, p.y, p.z]).collect();
                let x = Tensor::<2>::from_data(TensorData::new(flat, [chunk.len(), 3]), device);
                self.forward(x)
                    .into_data()
                    .try_to_vec::<f32>()
                    .unwrap_or_else(|_| vec![Real::NAN; chunk.len()])
            })
            .collect::<Vec<_>>()
            .concat()
    }
}
