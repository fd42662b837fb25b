//! One of ggl's own CPU kernels as a single recorded operation of burn's autodiff: what the
//! softmax, the GEGLU gate and the grid's weighted gather share.

use burn::backend::autodiff::checkpoint::strategy::NoCheckpointing;
use burn::backend::autodiff::ops::{Backward, OpsKind};
use burn::backend::flex::FlexTensor;
use burn::backend::{Autodiff, Flex};
use burn::tensor::Tensor;

/// burn's autodiff over the CPU backend, as ggl's autodiff device has it.
pub(crate) type FlexAutodiff = Autodiff<Flex, NoCheckpointing>;

/// Run `run` on the values of `x`, an autodiff tensor of the CPU backend, and record it as
/// `op` when a gradient is wanted through it: `run` gets the values and whether the
/// operation is recorded, and returns the output and, when it is, the state `op`'s backward
/// reads. `None` when `x` is on another device.
pub(crate) fn record_unary<const D: usize, Op: Backward<Flex, 1>>(
    op: Op,
    x: &Tensor<D>,
    run: impl FnOnce(FlexTensor, bool) -> (FlexTensor, Option<Op::State>),
) -> Option<Tensor<D>> {
    let tracked = x.clone().try_into_primitive::<FlexAutodiff>().ok()?;
    let (primitive, node) = tracked.into_parts();
    let out = match op
        .prepare::<NoCheckpointing>([node])
        .compute_bound()
        .stateful()
    {
        OpsKind::Tracked(prep) => {
            let (out, state) = run(primitive, true);
            prep.finish(state.expect("a recorded operation's state"), out)
        }
        OpsKind::UnTracked(prep) => prep.finish(run(primitive, false).0),
    };
    Some(Tensor::from_primitive::<FlexAutodiff>(out))
}
