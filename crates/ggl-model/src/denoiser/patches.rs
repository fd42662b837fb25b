//! Patches of a grid latent: blocks of `p^3` neighbouring cells as one transformer token
//! ([`crate::DenoiserConfig::patch`]).

use burn::tensor::Tensor;

/// `[B, n^3, C]` cell tokens (token `(i * n + j) * n + k` at cell `(i, j, k)`) to
/// `[B, (n/p)^3, p^3 C]` patch tokens, patch `(I * q + J) * q + K` (with `q = n / p`) holding
/// the cells `(I p + a, J p + b, K p + c)` in the order `((a * p + b) * p + c) * C + channel`.
/// The identity for `p = 1`.
///
/// # Panics
/// If the tensor does not have `n^3` tokens or `p` does not divide `n`.
pub fn to_patches(x: Tensor<3>, n: usize, p: usize) -> Tensor<3> {
    if p == 1 {
        return x;
    }
    let [b, m, c] = x.dims();
    assert!(
        m == n * n * n && n.is_multiple_of(p),
        "{m} tokens in patches of {p}^3"
    );
    let q = n / p;
    x.reshape([b * q, p, q, p, q, p * c])
        .permute([0, 2, 4, 1, 3, 5])
        .reshape([b, q * q * q, p * p * p * c])
}

/// The inverse of [`to_patches`]: `[B, (n/p)^3, p^3 C]` back to `[B, n^3, C]`.
///
/// # Panics
/// If the shapes do not fit `n` and `p`.
pub fn from_patches(x: Tensor<3>, n: usize, p: usize) -> Tensor<3> {
    if p == 1 {
        return x;
    }
    let [b, m, pc] = x.dims();
    let q = n / p;
    assert!(
        m == q * q * q && n.is_multiple_of(p) && pc.is_multiple_of(p * p * p),
        "{m} patch tokens of {pc} values for a grid of {n} in patches of {p}"
    );
    let c = pc / (p * p * p);
    x.reshape([b * q, q, q, p, p, p * c])
        .permute([0, 3, 1, 4, 2, 5])
        .reshape([b, n * n * n, c])
}
