//! Fourier point embedding, with its exact derivative in the point.

use burn::module::Module;
use burn::nn::{Linear, LinearConfig};
use burn::tensor::{Device, Tensor, TensorData};

/// `x -> Linear([sin(2^k pi x), cos(2^k pi x), x])` for `k < frequencies`, per axis.
#[derive(Module, Debug)]
pub struct PointEmbed {
    linear: Linear,
    frequencies: usize,
}

impl PointEmbed {
    /// A fresh embedding into `width` channels.
    pub fn new(frequencies: usize, width: usize, device: &Device) -> Self {
        PointEmbed {
            linear: LinearConfig::new(6 * frequencies + 3, width).init(device),
            frequencies,
        }
    }

    /// An embedding whose projection starts at zero (it adds nothing until trained).
    pub fn zeros(frequencies: usize, width: usize, device: &Device) -> Self {
        PointEmbed {
            linear: LinearConfig::new(6 * frequencies + 3, width)
                .with_initializer(burn::nn::Initializer::Zeros)
                .init(device),
            frequencies,
        }
    }

    /// The projection of the Fourier features (weight `[6 F + 3, width]`).
    pub(crate) fn linear(&self) -> &Linear {
        &self.linear
    }

    /// The same embedding with another projection of the same input size.
    pub(crate) fn with_linear(self, linear: Linear) -> Self {
        PointEmbed { linear, ..self }
    }

    fn freqs(&self, device: &Device) -> Tensor<4> {
        let f: Vec<f32> = (0..self.frequencies)
            .map(|k| (1u32 << k) as f32 * std::f32::consts::PI)
            .collect();
        Tensor::<4>::from_data(TensorData::new(f, [1, 1, 1, self.frequencies]), device)
    }

    /// # Shapes
    /// - `x`: `[B, N, 3]`
    /// - output: `[B, N, width]`
    pub fn forward(&self, x: Tensor<3>) -> Tensor<3> {
        let [b, n, _] = x.dims();
        let arg = x.clone().unsqueeze_dim::<4>(3) * self.freqs(&x.device()); // [B, N, 3, F]
        let sin = arg.clone().sin().reshape([b, n, 3 * self.frequencies]);
        let cos = arg.cos().reshape([b, n, 3 * self.frequencies]);
        self.linear.forward(Tensor::cat(vec![sin, cos, x], 2))
    }

    /// The gradient in `x` `[B, N, 3]` of a scalar whose gradient in the embedding of `x` is
    /// `g` `[B, N, width]`: the embedding's transposed Jacobian applied to `g`, all three axes
    /// in one pass (reverse mode; [`Self::forward_with_tangents`] is the forward-mode
    /// counterpart). It stays differentiable in `g` and the weights.
    pub fn input_gradient(&self, x: Tensor<3>, g: Tensor<3>) -> Tensor<3> {
        let [b, n, w] = g.dims();
        let f = self.frequencies;
        let freqs = self.freqs(&x.device());
        let arg = x.unsqueeze_dim::<4>(3) * freqs.clone(); // [B, N, 3, F]
        // Through the projection: g W^T, then split into the sin, cos and x features.
        let gf = g
            .reshape([b * n, w])
            .matmul(self.linear.weight.val().transpose()); // [BN, 6F + 3]
        let gsin = gf.clone().slice([0..b * n, 0..3 * f]).reshape([b, n, 3, f]);
        let gcos = gf
            .clone()
            .slice([0..b * n, 3 * f..6 * f])
            .reshape([b, n, 3, f]);
        let gx = gf.slice([0..b * n, 6 * f..6 * f + 3]).reshape([b, n, 3]);
        // d sin(w x_a)/dx_a = w cos(w x_a), d cos(w x_a)/dx_a = -w sin(w x_a).
        let through = (gsin * arg.clone().cos() - gcos * arg.sin()) * freqs;
        through.sum_dim(3).reshape([b, n, 3]) + gx
    }

    /// The embedding and its derivatives along x, y and z.
    ///
    /// # Shapes
    /// - `x`: `[B, N, 3]`
    /// - output: `([B, N, width], [B, 3N, width])`, the tangents axis-major (`a * N + n`).
    pub fn forward_with_tangents(&self, x: Tensor<3>) -> (Tensor<3>, Tensor<3>) {
        let [b, n, _] = x.dims();
        let f = self.frequencies;
        let device = x.device();
        let freqs = self.freqs(&device);
        let arg = x.clone().unsqueeze_dim::<4>(3) * freqs.clone(); // [B, N, 3, F]
        let sin = arg.clone().sin();
        let cos = arg.cos();
        let primal = self.linear.forward(Tensor::cat(
            vec![
                sin.clone().reshape([b, n, 3 * f]),
                cos.clone().reshape([b, n, 3 * f]),
                x,
            ],
            2,
        ));
        // d sin(w x_a)/dx_a = w cos(w x_a), d cos(w x_a)/dx_a = -w sin(w x_a), d x_a/dx_a = 1:
        // one-hot in the axis for each of the three tangent directions.
        let dsin = cos * freqs.clone();
        let dcos = sin.neg() * freqs;
        let mut tangents = Vec::with_capacity(3);
        for a in 0..3 {
            let mut m = vec![0.0f32; 3];
            m[a] = 1.0;
            let mask4 = Tensor::<4>::from_data(TensorData::new(m.clone(), [1, 1, 3, 1]), &device);
            let mask3 = Tensor::<3>::from_data(TensorData::new(m, [1, 1, 3]), &device)
                .repeat_dim(1, n)
                .repeat_dim(0, b);
            let ts = (dsin.clone() * mask4.clone()).reshape([b, n, 3 * f]);
            let tc = (dcos.clone() * mask4).reshape([b, n, 3 * f]);
            tangents.push(Tensor::cat(vec![ts, tc, mask3], 2));
        }
        let t = Tensor::cat(tangents, 1); // [B, 3N, 6F + 3]
        // The bias does not depend on x: only the weight acts on tangents.
        let dt = t.matmul(
            self.linear
                .weight
                .val()
                .unsqueeze_dim::<3>(0)
                .repeat_dim(0, b),
        );
        (primal, dt)
    }
}
