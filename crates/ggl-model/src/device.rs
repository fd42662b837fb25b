//! The one place that picks the device.

use burn::backend::Flex;
use burn::tensor::{Device, Tensor};

use crate::recorded::FlexAutodiff;

/// The device ggl computes on: CUDA with the `cuda` feature, WebGPU with `wgpu`, else the CPU
/// (burn-flex, threads from rayon).
pub fn default_device() -> Device {
    #[cfg(feature = "cuda")]
    {
        return Device::cuda(0);
    }
    #[cfg(all(feature = "wgpu", not(feature = "cuda")))]
    {
        return Device::wgpu(Default::default());
    }
    #[allow(unreachable_code)]
    Device::flex()
}

/// The same device, recording operations for backpropagation.
pub fn autodiff_device() -> Device {
    default_device().autodiff()
}

/// Whether `t` lives on the CPU backend (burn-flex, with or without autodiff), where ggl's
/// own CPU kernels can read and write its values directly.
pub(crate) fn on_cpu<const D: usize>(t: &Tensor<D>) -> bool {
    t.clone().try_into_primitive::<Flex>().is_ok()
        || t.clone().try_into_primitive::<FlexAutodiff>().is_ok()
}
