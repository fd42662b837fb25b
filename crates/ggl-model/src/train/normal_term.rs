//! The normal term of VAE training: the field's gradient matched to the surface normal.

use burn::tensor::Tensor;

/// IGR's normal term, `mean ‖∇f(x) − n(x)‖` over surface points `x`: `gradient` and `normals`
/// are `[B, N, 3]` (the field's spatial gradient and the outward unit normal at each point).
/// It is 0 where the field rises along the normal at unit rate, 1 where it is flat, 2 where it
/// falls. Not squared, as in IGR, so that a few badly turned points (a thin part's faces, a
/// sharp edge) weigh as much as many slightly turned ones.
pub fn normal_term(gradient: Tensor<3>, normals: Tensor<3>) -> Tensor<1> {
    (gradient - normals)
        .powi_scalar(2)
        .sum_dim(2)
        .add_scalar(1e-12)
        .sqrt()
        .mean()
}
