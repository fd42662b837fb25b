//! Weighted sums of gathered rows, `out[r] = Σ_c w[r, c] · rows[idx[r, c]]`, as one recorded
//! operation: the grid decoder's interpolation (8 corners a point, 27 with the B-spline) and its
//! tangents along x, y and z.
//!
//! Through burn's operations the interpolation is a `select` of every point's 8 corner rows
//! (a new `[8N, F]` tensor), a broadcast product with the weights, a sum over the corners,
//! and for the tangents a `[N, 3, 8, F]` product, a sum, and a transposing copy; the
//! backward scatters an `[8N, F]` gradient into the rows. On the CPU backend
//! [`weighted_gather`] reads the corner rows where they are and writes only the output, and
//! its backward (the operation is linear in `rows`, so its backward is its transpose,
//! `g_rows[idx[r, c]] += w[r, c] · g[r]`) scatters straight from the output's gradient. On
//! any other device it is burn's operations ([`reference`]). The sums over the corners run in
//! the same order as burn's, so the values are the same; the gradients agree to float
//! rounding (the tests compare them).

use std::sync::Arc;

use burn::backend::Flex;
use burn::backend::autodiff::checkpoint::base::Checkpointer;
use burn::backend::autodiff::grads::Gradients;
use burn::backend::autodiff::ops::{Backward, Ops, unary};
use burn::backend::flex::FlexTensor;
use burn::tensor::{DType, Int, Tensor, TensorData};
use rayon::prelude::*;

use crate::recorded::record_unary;

/// Output rows handed to one rayon task.
const ROWS_PER_TASK: usize = 256;

/// Which rows each output row sums, and with which weights: `per_row` of each, row-major.
#[derive(Debug)]
pub struct GatherPlan {
    /// `[R · per_row]` row indices into the gathered tensor.
    pub index: Vec<usize>,
    /// `[R · per_row]` weights.
    pub weights: Vec<f32>,
    /// Terms per output row.
    pub per_row: usize,
}

impl GatherPlan {
    /// The number of output rows.
    pub fn rows(&self) -> usize {
        self.index.len() / self.per_row.max(1)
    }
}

/// The recorded operation; its state is the plan and the number of input rows.
#[derive(Debug)]
struct WeightedGatherBackward;

impl Backward<Flex, 1> for WeightedGatherBackward {
    type State = (Arc<GatherPlan>, usize);

    fn backward(self, ops: Ops<Self::State, 1>, grads: &mut Gradients, _: &mut Checkpointer) {
        let (plan, input_rows) = ops.state;
        unary::<Flex, _>(ops.parents, ops.node, grads, |g| {
            scatter_kernel(&plan, input_rows, g)
        });
    }
}

/// `out[r] = Σ_c w[r, c] · rows[idx[r, c]]` for `rows` `[K, F]`: `[R, F]` (see the module's
/// docs). Every index must be below `K`.
pub fn weighted_gather(rows: Tensor<2>, plan: &Arc<GatherPlan>) -> Tensor<2> {
    assert_eq!(plan.index.len(), plan.weights.len(), "one weight an index");
    let k = rows.dims()[0];
    assert!(
        plan.index.iter().all(|&i| i < k),
        "a gathered row past the {k} rows"
    );
    if rows.dtype() != DType::F32 {
        return reference(rows, plan);
    }
    if let Ok(plain) = rows.clone().try_into_primitive::<Flex>() {
        return Tensor::from_primitive::<Flex>(gather_kernel(plan, &plain));
    }
    record_unary(WeightedGatherBackward, &rows, |primitive, tracked| {
        let out = gather_kernel(plan, &primitive);
        (out, tracked.then(|| (plan.clone(), k)))
    })
    .unwrap_or_else(|| reference(rows, plan))
}

/// burn's operations for the same function: the definition the kernel is tested against.
pub(crate) fn reference(rows: Tensor<2>, plan: &GatherPlan) -> Tensor<2> {
    let (r, c, f) = (plan.rows(), plan.per_row, rows.dims()[1]);
    let device = rows.device();
    let index: Vec<i64> = plan.index.iter().map(|&i| i as i64).collect();
    let idx = Tensor::<1, Int>::from_data(TensorData::new(index, [r * c]), &device);
    let w = Tensor::<3>::from_data(TensorData::new(plan.weights.clone(), [r, c, 1]), &device);
    (rows.select(0, idx).reshape([r, c, f]) * w)
        .sum_dim(1)
        .reshape([r, f])
}

fn contiguous_values(x: &FlexTensor) -> Vec<f32> {
    x.clone()
        .to_contiguous()
        .as_slice::<f32>()
        .expect("contiguous f32")
        .to_vec()
}

fn gather_kernel(plan: &GatherPlan, rows: &FlexTensor) -> FlexTensor {
    let f = rows.layout().shape()[1];
    let rows = contiguous_values(rows);
    let c = plan.per_row;
    let mut out = vec![0.0f32; plan.rows() * f];
    out.par_chunks_mut(ROWS_PER_TASK * f)
        .enumerate()
        .for_each(|(task, chunk)| {
            let first = task * ROWS_PER_TASK;
            for (i, o) in chunk.chunks_exact_mut(f).enumerate() {
                let r = first + i;
                for t in r * c..(r + 1) * c {
                    let (w, src) = (plan.weights[t], &rows[plan.index[t] * f..][..f]);
                    for (o, s) in o.iter_mut().zip(src) {
                        *o += s * w;
                    }
                }
            }
        });
    FlexTensor::from_data(TensorData::new(out, [plan.rows(), f]))
}

/// The transpose: `g_rows[idx[r, c]] += w[r, c] · g[r]`, in output-row order.
fn scatter_kernel(plan: &GatherPlan, input_rows: usize, g: FlexTensor) -> FlexTensor {
    let f = g.layout().shape()[1];
    let g = contiguous_values(&g);
    let c = plan.per_row;
    let mut out = vec![0.0f32; input_rows * f];
    for (r, gr) in g.chunks_exact(f).enumerate() {
        for t in r * c..(r + 1) * c {
            let w = plan.weights[t];
            let dst = &mut out[plan.index[t] * f..][..f];
            for (d, s) in dst.iter_mut().zip(gr) {
                *d += s * w;
            }
        }
    }
    FlexTensor::from_data(TensorData::new(out, [input_rows, f]))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kernel_testing::{assert_close, values};
    use burn::tensor::{Device, Distribution};

    fn plan(r: usize, c: usize, k: usize) -> Arc<GatherPlan> {
        Arc::new(GatherPlan {
            index: (0..r * c).map(|t| (t * 7 + t / 3) % k).collect(),
            weights: (0..r * c).map(|t| ((t as f32) * 0.37).sin()).collect(),
            per_row: c,
        })
    }

    /// Value and gradient of a weighted sum of the output against burn's operations, with
    /// rows gathered several times and some not at all, across more rows than one task.
    #[test]
    fn matches_burn_in_value_and_gradient() {
        let device = Device::flex().autodiff();
        let (k, f) = (40, 5);
        let plan = plan(2 * ROWS_PER_TASK + 9, 8, k - 3);
        let data = Tensor::<2>::random([k, f], Distribution::Normal(0.0, 1.0), &device).into_data();
        let w = Tensor::<2>::random([plan.rows(), f], Distribution::Normal(0.0, 1.0), &device);
        let run = |ours: bool| {
            let x = Tensor::<2>::from_data(data.clone(), &device).require_grad();
            let out = if ours {
                weighted_gather(x.clone(), &plan)
            } else {
                reference(x.clone(), &plan)
            };
            let loss = (out.clone() * w.clone()).sum() + out.clone().powi_scalar(2).sum();
            let grads = loss.backward();
            (values(out), values(x.grad(&grads).unwrap()))
        };
        let ((a, g), (a_ref, g_ref)) = (run(true), run(false));
        assert_eq!(a, a_ref, "the values, summed in burn's order");
        assert_close(&g, &g_ref, 1e-5, "gradient");
        // rows past the last index get no gradient; gathered ones do
        assert!(g[(k - 1) * f..].iter().all(|&v| v == 0.0));
        assert!(g[..f].iter().any(|v| v.abs() > 1e-3));
        // without autodiff too
        let plain = Device::flex();
        let x = Tensor::<2>::from_data(data.clone(), &plain);
        assert_eq!(
            values(weighted_gather(x.clone(), &plan)),
            values(reference(x, &plan))
        );
    }
}
