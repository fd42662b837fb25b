//! Fourier point embedding, with its exact derivative in the point.

use burn::module::Module;
use burn::nn::{Linear, LinearConfig};
use burn::tensor::{Device, Tensor, TensorData};

use crate::device::on_cpu;
use crate::vector_math::sin_cos;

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

    /// The number of frequencies per axis.
    pub(crate) fn frequencies(&self) -> usize {
        self.frequencies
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
        let f = angular_frequencies(self.frequencies);
        Tensor::<4>::from_data(TensorData::new(f, [1, 1, 1, self.frequencies]), device)
    }

    /// The Fourier features `[sin, cos, x]` `[B, N, 6F + 3]` of `x` `[B, N, 3]`, the sines
    /// and cosines axis-major (`a F + k`). Points that are data on the CPU (not differentiated,
    /// which ggl's points never are) go through [`fourier_features`], one pass with a
    /// vectorised `sin_cos`; anything else through tensor operations.
    fn features(&self, x: Tensor<3>) -> Tensor<3> {
        let [b, n, _] = x.dims();
        let device = x.device();
        if on_cpu(&x) && !x.is_require_grad() {
            let xyz = x
                .into_data()
                .convert::<f32>()
                .try_to_vec::<f32>()
                .expect("f32 points");
            let width = 6 * self.frequencies + 3;
            let mut out = vec![0.0f32; b * n * width];
            fourier_features(&xyz, self.frequencies, &mut out);
            return Tensor::<3>::from_data(TensorData::new(out, [b, n, width]), &device);
        }
        let arg = x.clone().unsqueeze_dim::<4>(3) * self.freqs(&device); // [B, N, 3, F]
        let sin = arg.clone().sin().reshape([b, n, 3 * self.frequencies]);
        let cos = arg.cos().reshape([b, n, 3 * self.frequencies]);
        Tensor::cat(vec![sin, cos, x], 2)
    }

    /// The sines and cosines of the features, each `[B, N, 3, F]`.
    fn sin_cos_of(&self, features: &Tensor<3>) -> (Tensor<4>, Tensor<4>) {
        let [b, n, _] = features.dims();
        let f = self.frequencies;
        let sin = features.clone().slice([0..b, 0..n, 0..3 * f]);
        let cos = features.clone().slice([0..b, 0..n, 3 * f..6 * f]);
        (sin.reshape([b, n, 3, f]), cos.reshape([b, n, 3, f]))
    }

    /// # Shapes
    /// - `x`: `[B, N, 3]`
    /// - output: `[B, N, width]`
    pub fn forward(&self, x: Tensor<3>) -> Tensor<3> {
        self.linear.forward(self.features(x))
    }

    /// [`Self::forward`], also returning the Fourier features `[B, N, 6F + 3]` that
    /// [`Self::input_gradient`] reads.
    pub fn forward_keeping_features(&self, x: Tensor<3>) -> (Tensor<3>, Tensor<3>) {
        let features = self.features(x);
        (self.linear.forward(features.clone()), features)
    }

    /// The gradient in `x` `[B, N, 3]` of a scalar whose gradient in the embedding of `x` is
    /// `g` `[B, N, width]`, given the `features` of `x` from
    /// [`Self::forward_keeping_features`]: the embedding's transposed Jacobian applied to
    /// `g`, all three axes in one pass (reverse mode; [`Self::forward_with_tangents`] is the
    /// forward-mode counterpart). It stays differentiable in `g` and the weights.
    pub fn input_gradient(&self, features: &Tensor<3>, g: Tensor<3>) -> Tensor<3> {
        let [b, n, w] = g.dims();
        let f = self.frequencies;
        let freqs = self.freqs(&features.device());
        let (sin, cos) = self.sin_cos_of(features);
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
        let through = (gsin * cos - gcos * sin) * freqs;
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
        let features = self.features(x);
        let (sin, cos) = self.sin_cos_of(&features);
        let primal = self.linear.forward(features);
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

/// `2^k π` for `k < frequencies`.
fn angular_frequencies(frequencies: usize) -> Vec<f32> {
    (0..frequencies)
        .map(|k| (1u32 << k) as f32 * std::f32::consts::PI)
        .collect()
}

/// The Fourier features of points `xyz` (flat, three values a point) into `out`, one row of
/// `6 F + 3` a point: `sin(2^k π x_a)` at `a F + k`, the cosines after them, then the point.
/// The argument is rounded to f32 as the tensor path rounds it, and [`sin_cos`] is within
/// two units in the last place of the C library's values.
pub(crate) fn fourier_features(xyz: &[f32], frequencies: usize, out: &mut [f32]) {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma") {
        // SAFETY: the CPU has the features the function is compiled for.
        unsafe { fourier_features_avx2(xyz, frequencies, out) };
        return;
    }
    fourier_features_portable(xyz, frequencies, out);
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn fourier_features_avx2(xyz: &[f32], frequencies: usize, out: &mut [f32]) {
    fourier_features_portable(xyz, frequencies, out)
}

#[inline(always)]
fn fourier_features_portable(xyz: &[f32], f: usize, out: &mut [f32]) {
    let freqs = angular_frequencies(f);
    // The arguments of a point, axis-major, then their sines and cosines in one loop that
    // the compiler vectorises.
    let mut args = vec![0.0f32; 3 * f];
    for (row, p) in out.chunks_exact_mut(6 * f + 3).zip(xyz.chunks_exact(3)) {
        for (a, chunk) in args.chunks_exact_mut(f).enumerate() {
            for (arg, fr) in chunk.iter_mut().zip(&freqs) {
                *arg = p[a] * fr;
            }
        }
        let (sines, rest) = row.split_at_mut(3 * f);
        let (cosines, point) = rest.split_at_mut(3 * f);
        for ((s, c), &arg) in sines.iter_mut().zip(cosines.iter_mut()).zip(&args) {
            (*s, *c) = sin_cos(arg);
        }
        point.copy_from_slice(p);
    }
}

#[cfg(test)]
mod tests {
    use burn::tensor::{Device, Distribution, Tensor};

    use super::*;
    use crate::kernel_testing::{assert_close, values};

    /// The features of points that are data (the one-pass kernel) against the tensor path
    /// (taken for points that are differentiated), for arguments up to 2^5 π · 1.2.
    #[test]
    fn feature_kernel_matches_the_tensor_path() {
        let device = Device::flex().autodiff();
        let embed = PointEmbed::new(6, 8, &device);
        let x = Tensor::<3>::random([2, 37, 3], Distribution::Uniform(-1.2, 1.2), &device);
        let fast = values(embed.features(x.clone()));
        let tracked = values(embed.features(x.require_grad()));
        assert_eq!(fast.len(), 2 * 37 * 39);
        assert_close(&fast, &tracked, 3e-7, "features");
    }
}
