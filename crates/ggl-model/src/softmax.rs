//! Softmax over the last axis, as one recorded operation with a vectorised `exp`.
//!
//! burn's autodiff writes softmax as five recorded operations (max, subtract, `exp`, sum,
//! divide) and its backward runs `exp` again; burn-flex's fused softmax, used without
//! autodiff, calls the scalar `exp` of the C library for each element. Attention calls
//! softmax on every `[B, H, N, M]` score tensor, where that was a tenth of a GG-Langevin
//! step's time. On the CPU backend [`softmax_last`] runs its own row kernel instead (an
//! `exp` written so that the compiler vectorises it, within a few units in the last place of
//! the exact value), in place where the scores are not shared; with autodiff it records a
//! single operation whose backward is the analytic one, `g_s = a ⊙ (g_a − Σ_j a_j g_a,j)`,
//! from the kept output `a`. On any other device it is burn's softmax. Values and first
//! derivatives agree with burn's to float rounding (the tests compare them); the backward
//! itself is not recorded, so it serves first-order gradients only, which is all ggl takes
//! (the eikonal term's spatial gradient is written out, not differentiated twice).

use burn::backend::Flex;
use burn::backend::autodiff::checkpoint::base::Checkpointer;
use burn::backend::autodiff::grads::Gradients;
use burn::backend::autodiff::ops::{Backward, Ops, unary};
use burn::backend::flex::FlexTensor;
use burn::backend::ops::{ActivationOps, FloatTensorOps};
use burn::tensor::activation::softmax;
use burn::tensor::{DType, Tensor, TensorData};
use rayon::prelude::*;

use crate::recorded::record_unary;
use crate::vector_math::exp;

/// The recorded operation: its state is the output and the axis.
#[derive(Debug)]
struct SoftmaxBackward;

impl Backward<Flex, 1> for SoftmaxBackward {
    type State = (FlexTensor, usize);

    fn backward(self, ops: Ops<Self::State, 1>, grads: &mut Gradients, _: &mut Checkpointer) {
        let (a, dim) = ops.state;
        unary::<Flex, _>(ops.parents, ops.node, grads, |g| {
            let ag = Flex::float_mul(a.clone(), g);
            let row = Flex::float_sum_dim(ag.clone(), dim);
            Flex::float_sub(ag, Flex::float_mul(a, row))
        });
    }
}

/// Softmax over the last axis of `x` (see the module's docs).
pub fn softmax_last<const D: usize>(x: Tensor<D>) -> Tensor<D> {
    if let Ok(plain) = x.clone().try_into_primitive::<Flex>() {
        return Tensor::from_primitive::<Flex>(flex_softmax_last(plain));
    }
    record_unary(SoftmaxBackward, &x, |primitive, tracked| {
        let a = flex_softmax_last(primitive);
        let state = tracked.then(|| (a.clone(), D - 1));
        (a, state)
    })
    .unwrap_or_else(|| softmax(x, D - 1))
}

/// Softmax over the last axis of a burn-flex tensor: in place when it owns its f32 buffer
/// whole, else into a new one; other element types go to burn-flex's softmax.
fn flex_softmax_last(mut x: FlexTensor) -> FlexTensor {
    let shape = x.layout().shape().clone();
    let rank = shape.num_dims();
    let (n, row) = (shape.num_elements(), shape[rank - 1]);
    if x.dtype() != DType::F32 || row == 0 {
        return Flex::softmax(x, rank - 1);
    }
    if x.layout().contiguous_offsets() == Some((0, n))
        && let Some(values) = x.try_storage_mut::<f32>().filter(|v| v.len() == n)
    {
        softmax_rows(values, row);
        return x;
    }
    let x = x.to_contiguous();
    let mut values = x.as_slice::<f32>().expect("contiguous f32").to_vec();
    softmax_rows(&mut values, row);
    FlexTensor::from_data(TensorData::new(values, shape))
}

/// Softmax of each row of `row` values of `values`, in place; rows in parallel.
fn softmax_rows(values: &mut [f32], row: usize) {
    const ROWS_PER_TASK: usize = 64;
    values
        .par_chunks_mut(ROWS_PER_TASK * row)
        .for_each(|rows| rows_kernel(rows, row));
}

/// Softmax of each row of `row` values of `values`, in place, on the calling thread.
pub(crate) fn softmax_rows_serial(values: &mut [f32], row: usize) {
    rows_kernel(values, row)
}

fn rows_kernel(rows: &mut [f32], row: usize) {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma") {
        // SAFETY: the CPU has the features the function is compiled for.
        unsafe { rows_avx2(rows, row) };
        return;
    }
    rows_portable(rows, row);
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn rows_avx2(rows: &mut [f32], row: usize) {
    rows_portable(rows, row)
}

#[inline(always)]
fn rows_portable(rows: &mut [f32], row: usize) {
    for r in rows.chunks_exact_mut(row) {
        let max = r.iter().fold(f32::NEG_INFINITY, |m, &v| m.max(v));
        for v in r.iter_mut() {
            *v = exp(*v - max);
        }
        let sum = lane_sum(r);
        let inv = 1.0 / sum;
        for v in r.iter_mut() {
            *v *= inv;
        }
    }
}

/// Sum in eight interleaved partial sums, which the compiler keeps in one vector register.
#[inline(always)]
fn lane_sum(r: &[f32]) -> f32 {
    let mut acc = [0f32; 8];
    let mut chunks = r.chunks_exact(8);
    for c in &mut chunks {
        for (a, v) in acc.iter_mut().zip(c) {
            *a += v;
        }
    }
    acc.iter().sum::<f32>() + chunks.remainder().iter().sum::<f32>()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kernel_testing::{assert_close, value_and_gradient, values};
    use burn::tensor::{Device, Distribution, TensorData};

    /// The value and the gradient of a weighted sum of the output match burn's softmax.
    #[test]
    fn matches_burn_softmax_in_value_and_gradient() {
        let device = Device::flex().autodiff();
        let shape = [2, 3, 5, 7];
        let data = Tensor::<4>::random(shape, Distribution::Normal(0.0, 3.0), &device).into_data();
        let w = Tensor::<4>::random(shape, Distribution::Normal(0.0, 1.0), &device);
        let (a, g) = value_and_gradient(softmax_last, &data, &w, &device);
        let (a_ref, g_ref) = value_and_gradient(|x| softmax(x, 3), &data, &w, &device);
        assert_close(&a, &a_ref, 1e-6, "value");
        assert_close(&g, &g_ref, 1e-5, "gradient");
        // the rows sum to one, and the gradient is not trivially zero
        let row: f32 = a[..7].iter().sum();
        assert!((row - 1.0).abs() < 1e-5);
        assert!(g.iter().any(|v| v.abs() > 1e-3));
    }

    /// ggl's autodiff device takes the one-operation path, and an untracked input on it
    /// gives burn's values.
    #[test]
    #[cfg(not(any(feature = "cuda", feature = "wgpu")))]
    fn autodiff_device_takes_the_recorded_path() {
        let device = crate::device::autodiff_device();
        let x = Tensor::<4>::random([1, 2, 3, 4], Distribution::Normal(0.0, 2.0), &device);
        assert!(
            x.clone()
                .try_into_primitive::<crate::recorded::FlexAutodiff>()
                .is_ok()
        );
        assert_close(
            &values(softmax_last(x.clone())),
            &values(softmax(x, 3)),
            1e-6,
            "value",
        );
    }

    /// Without autodiff: burn's values, whether the input is owned, shared (then it is left
    /// as it was), or a transposed view; rows of any length, in any number.
    #[test]
    fn plain_device_gives_burn_softmax() {
        let device = Device::flex();
        for shape in [[1, 2, 3, 4], [2, 3, 67, 13], [1, 1, 1, 1]] {
            let x = Tensor::<4>::random(shape, Distribution::Normal(0.0, 4.0), &device);
            let expected = values(softmax(x.clone(), 3));
            let before = values(x.clone());
            assert_close(&values(softmax_last(x.clone())), &expected, 1e-6, "shared");
            assert_eq!(values(x.clone()), before, "a shared input was changed");
            let owned = Tensor::<4>::from_data(x.to_data(), &device);
            assert_close(&values(softmax_last(owned)), &expected, 1e-6, "owned");
        }
        let view = Tensor::<4>::random([2, 3, 5, 9], Distribution::Normal(0.0, 4.0), &device)
            .swap_dims(2, 3);
        let expected = values(softmax(view.clone(), 3));
        assert_close(
            &values(softmax_last(view)),
            &expected,
            1e-6,
            "transposed view",
        );
    }

    /// A `NaN` score makes its row `NaN`, as burn's softmax does, instead of vanishing.
    #[test]
    fn nan_propagates_through_its_row() {
        let device = Device::flex();
        let x = Tensor::<4>::from_data(
            TensorData::new(vec![0.0f32, f32::NAN, 1.0, 0.0, 1.0, 2.0], [1, 1, 2, 3]),
            &device,
        );
        let a = values(softmax_last(x));
        assert!(a[..3].iter().all(|v| v.is_nan()));
        assert!(a[3..].iter().all(|v| v.is_finite()));
    }
}
