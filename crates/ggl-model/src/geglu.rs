//! GEGLU's gate, `a ⊙ gelu(g)` for `[a, g]` the two halves of the last axis, as one
//! recorded operation.
//!
//! burn records it as two slices, the GELU and a product, and its GELU forward and backward
//! call the C library's scalar `erf` for each element: a sixth of a VecSet GG-Langevin step.
//! On the CPU backend [`geglu`] runs one row kernel each way instead, with the exact GELU
//! `x Φ(x)` (Φ from a vectorised `erfc`, [`crate::vector_math`]) and its derivative
//! `Φ(x) + x φ(x)`; with autodiff it records one operation that keeps its input. On any other
//! device it is burn's operations. Values and first derivatives agree with burn's to float
//! rounding (the tests compare them); the backward is not itself recorded (first-order
//! gradients only, which is all ggl takes).

use burn::backend::Flex;
use burn::backend::autodiff::checkpoint::base::Checkpointer;
use burn::backend::autodiff::grads::Gradients;
use burn::backend::autodiff::ops::{Backward, Ops, unary};
use burn::backend::flex::FlexTensor;
use burn::tensor::activation::gelu;
use burn::tensor::{DType, Shape, Tensor, TensorData};
use rayon::prelude::*;

use crate::recorded::record_unary;
use crate::vector_math::{erfc_non_negative, exp};

/// Rows of the last axis handed to one rayon task.
const ROWS_PER_TASK: usize = 32;

/// The recorded operation; its state is the input `[…, 2k]`.
#[derive(Debug)]
struct GegluBackward;

impl Backward<Flex, 1> for GegluBackward {
    type State = FlexTensor;

    fn backward(self, ops: Ops<Self::State, 1>, grads: &mut Gradients, _: &mut Checkpointer) {
        let h = ops.state;
        unary::<Flex, _>(ops.parents, ops.node, grads, |g| backward_kernel(&h, g));
    }
}

/// `a ⊙ gelu(g)` where `[a, g]` are the halves of the last axis of `h` (`[…, 2k]` →
/// `[…, k]`).
pub fn geglu<const D: usize>(h: Tensor<D>) -> Tensor<D> {
    if !h.dims()[D - 1].is_multiple_of(2) || h.dtype() != DType::F32 {
        return reference(h);
    }
    if let Ok(plain) = h.clone().try_into_primitive::<Flex>() {
        return Tensor::from_primitive::<Flex>(forward_kernel(&contiguous(plain)));
    }
    record_unary(GegluBackward, &h, |primitive, tracked| {
        let primitive = contiguous(primitive);
        let out = forward_kernel(&primitive);
        (out, tracked.then_some(primitive))
    })
    .unwrap_or_else(|| reference(h))
}

/// burn's operations for the same function: the definition the kernels are tested against.
pub(crate) fn reference<const D: usize>(h: Tensor<D>) -> Tensor<D> {
    let [a, g]: [Tensor<D>; 2] = h.chunk(2, D - 1).try_into().expect("two halves");
    a * gelu(g)
}

fn contiguous(x: FlexTensor) -> FlexTensor {
    let n = x.layout().shape().num_elements();
    if x.layout().contiguous_offsets() == Some((0, n)) {
        x
    } else {
        x.to_contiguous()
    }
}

/// `(Φ(x), φ(x))`: the standard normal distribution and density at `x`.
#[inline(always)]
fn normal_cdf_pdf(x: f32) -> (f32, f32) {
    const FRAC_1_SQRT_2PI: f32 = 0.398_942_3;
    let tail = 0.5 * erfc_non_negative(x.abs() * std::f32::consts::FRAC_1_SQRT_2);
    let cdf = if x >= 0.0 { 1.0 - tail } else { tail };
    (cdf, FRAC_1_SQRT_2PI * exp(-0.5 * x * x))
}

fn halves(h: &FlexTensor) -> (&[f32], Shape, usize) {
    let shape = h.layout().shape().clone();
    let k = shape[shape.num_dims() - 1] / 2;
    (h.as_slice::<f32>().expect("contiguous f32"), shape, k)
}

fn with_last(mut shape: Shape, len: usize) -> Shape {
    let last = shape.num_dims() - 1;
    shape[last] = len;
    shape
}

fn forward_kernel(h: &FlexTensor) -> FlexTensor {
    let (values, shape, k) = halves(h);
    let mut out = vec![0f32; values.len() / 2];
    out.par_chunks_mut(ROWS_PER_TASK * k)
        .zip(values.par_chunks(ROWS_PER_TASK * 2 * k))
        .for_each(|(o, h)| forward_rows_any(h, o, k));
    FlexTensor::from_data(TensorData::new(out, with_last(shape, k)))
}

fn backward_kernel(h: &FlexTensor, g: FlexTensor) -> FlexTensor {
    let (values, shape, k) = halves(h);
    let g = contiguous(g);
    let go = g.as_slice::<f32>().expect("contiguous f32");
    let mut out = vec![0f32; values.len()];
    out.par_chunks_mut(ROWS_PER_TASK * 2 * k)
        .zip(values.par_chunks(ROWS_PER_TASK * 2 * k))
        .zip(go.par_chunks(ROWS_PER_TASK * k))
        .for_each(|((o, h), go)| backward_rows_any(h, go, o, k));
    FlexTensor::from_data(TensorData::new(out, shape))
}

/// Runs the row kernel compiled for AVX2 and FMA where the CPU has them (so that its loops
/// vectorise eight wide), else as built.
macro_rules! dispatched {
    ($name:ident, $wide:ident, $kernel:ident, ($($arg:ident: $ty:ty),*)) => {
        fn $name($($arg: $ty),*) {
            #[cfg(target_arch = "x86_64")]
            if std::arch::is_x86_feature_detected!("avx2")
                && std::arch::is_x86_feature_detected!("fma")
            {
                #[target_feature(enable = "avx2,fma")]
                unsafe fn $wide($($arg: $ty),*) {
                    $kernel($($arg),*)
                }
                // SAFETY: the CPU has the features the function is compiled for.
                unsafe { $wide($($arg),*) };
                return;
            }
            $kernel($($arg),*)
        }
    };
}

dispatched!(forward_rows_any, forward_rows_wide, forward_rows, (h: &[f32], out: &mut [f32], k: usize));
dispatched!(backward_rows_any, backward_rows_wide, backward_rows, (h: &[f32], go: &[f32], out: &mut [f32], k: usize));

#[inline(always)]
fn forward_rows(h: &[f32], out: &mut [f32], k: usize) {
    for (row, o) in h.chunks_exact(2 * k).zip(out.chunks_exact_mut(k)) {
        let (a, g) = row.split_at(k);
        for ((o, &a), &g) in o.iter_mut().zip(a).zip(g) {
            *o = a * g * normal_cdf_pdf(g).0;
        }
    }
}

#[inline(always)]
fn backward_rows(h: &[f32], go: &[f32], out: &mut [f32], k: usize) {
    for ((row, go), o) in h
        .chunks_exact(2 * k)
        .zip(go.chunks_exact(k))
        .zip(out.chunks_exact_mut(2 * k))
    {
        let (a, g) = row.split_at(k);
        let (ga, gg) = o.split_at_mut(k);
        for i in 0..k {
            let (cdf, pdf) = normal_cdf_pdf(g[i]);
            ga[i] = go[i] * g[i] * cdf;
            gg[i] = go[i] * a[i] * (cdf + g[i] * pdf);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kernel_testing::{assert_close, value_and_gradient, values};
    use burn::tensor::{Device, Distribution};

    /// Value and gradient of a weighted sum of the output against burn's operations, with
    /// pre-activations wide enough to reach both tails, and a row count that leaves a short
    /// last task.
    #[test]
    fn matches_burn_in_value_and_gradient() {
        let device = Device::flex().autodiff();
        let shape = [2, 37, 2 * 24];
        let data = Tensor::<3>::random(shape, Distribution::Normal(0.0, 3.0), &device).into_data();
        let w = Tensor::<3>::random([2, 37, 24], Distribution::Normal(0.0, 1.0), &device);
        let (out, g) = value_and_gradient(geglu, &data, &w, &device);
        let (out_ref, g_ref) = value_and_gradient(reference, &data, &w, &device);
        assert_close(&out, &out_ref, 2e-6, "value");
        assert_close(&g, &g_ref, 2e-6, "gradient");
        assert!(g.iter().any(|v| v.abs() > 1e-2));
    }

    /// Without autodiff, and on a view that is not contiguous, the same values.
    #[test]
    fn plain_device_and_views() {
        let device = Device::flex();
        let h = Tensor::<3>::random([3, 8, 5], Distribution::Normal(0.0, 2.0), &device);
        let view = h.swap_dims(1, 2); // [3, 5, 8]
        assert_close(
            &values(geglu(view.clone())),
            &values(reference(view)),
            2e-6,
            "view",
        );
    }

    /// ggl's autodiff device takes the kernel path.
    #[test]
    #[cfg(not(any(feature = "cuda", feature = "wgpu")))]
    fn autodiff_device_takes_the_recorded_path() {
        let device = crate::device::autodiff_device();
        let h = Tensor::<3>::zeros([1, 1, 4], &device);
        assert!(
            h.try_into_primitive::<crate::recorded::FlexAutodiff>()
                .is_ok()
        );
    }
}
