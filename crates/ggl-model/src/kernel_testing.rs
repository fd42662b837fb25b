//! What the tests of ggl's own kernels (`softmax.rs`, `geglu.rs`) share: comparing values
//! and the gradient of a loss through a function against burn's operations.

use burn::tensor::{Device, Tensor, TensorData};

/// A tensor's values.
pub fn values<const D: usize>(t: Tensor<D>) -> Vec<f32> {
    t.into_data().try_to_vec::<f32>().unwrap()
}

/// Every element of `a` within `tol` times the largest magnitude of `b`.
pub fn assert_close(a: &[f32], b: &[f32], tol: f32, what: &str) {
    assert_eq!(a.len(), b.len(), "{what}: lengths");
    let scale = b.iter().fold(0f32, |m, v| m.max(v.abs())).max(1e-6);
    for (i, (x, y)) in a.iter().zip(b).enumerate() {
        assert!(
            (x - y).abs() <= tol * scale,
            "{what} [{i}]: {x} against {y} (scale {scale})"
        );
    }
}

/// The output of `f` at `input` and the gradient in `input` of `Σ w ⊙ out + Σ out²`, on an
/// autodiff `device`.
pub fn value_and_gradient<const D: usize>(
    f: impl Fn(Tensor<D>) -> Tensor<D>,
    input: &TensorData,
    w: &Tensor<D>,
    device: &Device,
) -> (Vec<f32>, Vec<f32>) {
    let x = Tensor::<D>::from_data(input.clone(), device).require_grad();
    let out = f(x.clone());
    let loss = (out.clone() * w.clone()).sum() + out.clone().powi_scalar(2).sum();
    let grads = loss.backward();
    (values(out), values(x.grad(&grads).unwrap()))
}
