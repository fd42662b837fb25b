//! The one place that picks the device.

use burn::tensor::Device;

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
