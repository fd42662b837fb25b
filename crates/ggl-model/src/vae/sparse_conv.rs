//! 3x3x3 convolutions of a grid that is zero, or one constant, at most of its cells.
//!
//! The grid encoder pools its input points into the latent cells they fall in, so its first
//! convolution sees features at only the occupied cells (about 6 % of a 16³ grid, 13 % of an
//! 8³ one, on the training shapes) and zeros elsewhere; after it, every cell that no occupied
//! cell reaches holds the same value, `relu(bias)`. Written as a product over the cells that
//! carry something, and a constant term for the rest, the two convolutions cost in proportion
//! to those cells instead of the whole grid, and give the dense convolutions' values up to
//! rounding (test `the_sparse_grid_encoder_matches_the_dense_one`).
//!
//! Layout: rows `b * R^3 + (i * R + j) * R + k` for the cell `(i, j, k)` of batch item `b`,
//! as [`super::GridVae`]'s tokens.

use burn::nn::conv::Conv3d;
use burn::tensor::{IndexingUpdateOp, Int, Tensor, TensorData};

/// The conv's weight `[out, in, 3, 3, 3]` as `[in, 27 * out]`, offsets `(d, h, w)`-major.
fn weight_by_offset(conv: &Conv3d) -> (Tensor<2>, usize) {
    let w = conv.weight.val();
    let [o, i, _, _, _] = w.dims();
    (w.permute([1, 2, 3, 4, 0]).reshape([i, 27 * o]), o)
}

/// The conv's bias `[1, out]`, or zeros.
pub(crate) fn bias_row(conv: &Conv3d) -> Option<Tensor<2>> {
    conv.bias.as_ref().map(|b| b.val().unsqueeze_dim::<2>(0))
}

/// The cells of `r` per axis (batch `b`) that a 3x3x3 convolution with zero padding reaches
/// from `cells`: for each input cell and kernel offset, the output row it adds into, or `None`
/// past the grid's faces.
fn targets(cells: &[usize], r: usize, mut f: impl FnMut(Option<usize>)) {
    let r3 = r * r * r;
    for &row in cells {
        let (base, cell) = (row - row % r3, row % r3);
        let c = [cell / (r * r), cell / r % r, cell % r];
        for d in 0..27 {
            let d = [d / 9, d / 3 % 3, d % 3];
            // Cross-correlation: out[p] = sum_d W_d x[p + d - 1], so x[c] adds into p = c + 1 - d.
            let p: Option<Vec<usize>> = (0..3)
                .map(|a| (c[a] + 1).checked_sub(d[a]).filter(|&v| v < r))
                .collect();
            f(p.map(|p| base + (p[0] * r + p[1]) * r + p[2]));
        }
    }
}

/// The convolution, without its bias, of a grid `[b * r^3, in]` that is zero except at the
/// rows `cells` (in the full layout), whose values are `x` `[cells.len(), in]`: one product
/// `x W` over the kernel's 27 offsets, each row added into the output cell it reaches.
/// Returns the output `[b * r^3, out]` and the cells it is non-zero at, in layout order.
pub(crate) fn scatter_conv(
    conv: &Conv3d,
    x: Tensor<2>,
    cells: &[usize],
    r: usize,
    b: usize,
) -> (Tensor<2>, Vec<usize>) {
    let device = x.device();
    let n = cells.len();
    let rows = b * r * r * r;
    let (w, o) = weight_by_offset(conv);
    let y = x.matmul(w).reshape([27 * n, o]);
    let spare = rows as i64;
    let mut reached = vec![false; rows];
    let mut index = Vec::with_capacity(27 * n);
    targets(cells, r, |p| {
        index.push(p.map_or(spare, |p| {
            reached[p] = true;
            p as i64
        }))
    });
    let index = Tensor::<1, Int>::from_data(TensorData::new(index, [27 * n]), &device);
    let out = Tensor::<2>::zeros([rows + 1, o], &device)
        .select_assign(0, index, y, IndexingUpdateOp::Add)
        .slice([0..rows, 0..o]);
    let reached = (0..rows).filter(|&p| reached[p]).collect();
    (out, reached)
}

/// The convolution, without its bias, of a grid of `r` per axis that holds the row `c`
/// `[1, in]` at every cell (zero padding outside): `[r^3, out]`. Each cell sums `W_d c` over
/// the kernel offsets that stay inside the grid.
pub(crate) fn constant_conv(conv: &Conv3d, c: Tensor<2>, r: usize) -> Tensor<2> {
    let device = c.device();
    let (w, o) = weight_by_offset(conv);
    let per_offset = c.matmul(w).reshape([27, o]);
    let r3 = r * r * r;
    let mut inside = Vec::with_capacity(27 * r3);
    for cell in 0..r3 {
        let p = [cell / (r * r), cell / r % r, cell % r];
        for d in 0..27 {
            let d = [d / 9, d / 3 % 3, d % 3];
            let ok = (0..3).all(|a| (p[a] + d[a]).checked_sub(1).is_some_and(|v| v < r));
            inside.push(if ok { 1f32 } else { 0.0 });
        }
    }
    Tensor::<2>::from_data(TensorData::new(inside, [r3, 27]), &device).matmul(per_offset)
}

/// A 1x1x1 convolution of rows `[K, in]`: `[K, out]`.
pub(crate) fn pointwise(conv: &Conv3d, x: Tensor<2>) -> Tensor<2> {
    let w = conv.weight.val();
    let [o, i, _, _, _] = w.dims();
    let y = x.matmul(w.reshape([o, i]).transpose());
    match bias_row(conv) {
        Some(b) => y + b,
        None => y,
    }
}
