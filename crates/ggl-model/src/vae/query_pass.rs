//! The VecSet decoder's query side for many points at once, as one pass over plain `f32`
//! buffers on the CPU: what hierarchical meshing evaluates millions of times per shape.
//!
//! The query side ([`VecSetVae::sdf`]) is the Fourier embedding, the cross-attention from
//! each point to the latent's tokens (whose keys and values are computed once per latent),
//! the output norm and the SDF head. Through tensor operations each of its dozen steps
//! writes a new tensor for a batch of points (the scores alone are 4 MB for 4096 points at
//! the small model's size) that the next reads back; here the points go through in chunks
//! small enough that every intermediate stays in the cache, the heads are addressed by
//! stride instead of being copied apart and back together, and two products are folded
//! into one: the embedding's projection and the attention's query map are both linear, so
//! `(f W_e + b_e) W_q + b_q = f (W_e W_q) + (b_e W_q + b_q)`, with the attention's
//! `1/√d` folded in too. The values are those of the tensor path up to float rounding (the
//! tests compare them).

use burn::module::Param;
use burn::tensor::Tensor;
use ggl_core::math::{Point3, Real};

use crate::embed::fourier_features;
use crate::softmax::softmax_rows_serial;
use crate::vae::{VecSetTokens, VecSetVae};

/// Points per chunk: the scores of one head for a chunk are `CHUNK × M` values (64 KB at
/// 64 tokens), small enough for the second-level cache.
const CHUNK: usize = 256;

/// The layer norm's epsilon, as the decoder's `out_norm` has it.
const LN_EPS: f32 = 1e-5;

/// The query side of one latent's VecSet decoder, its weights and the latent's keys and
/// values read out once (see the module's docs).
#[derive(Clone, Debug)]
pub struct VecSetQueryPass {
    frequencies: usize,
    width: usize,
    heads: usize,
    tokens: usize,
    /// `W_e W_q / √d` `[6F + 3, W]`, row-major.
    embed_query: Vec<f32>,
    /// `(b_e W_q + b_q) / √d` `[W]`.
    embed_query_bias: Vec<f32>,
    /// `[H, M, d]`
    keys: Vec<f32>,
    /// `[H, M, d]`
    values: Vec<f32>,
    /// The attention's output map `[W, W]`.
    output: Vec<f32>,
    /// `[W]`
    output_bias: Vec<f32>,
    /// The norm's scale times the SDF head's weight `[W]`.
    head: Vec<f32>,
    /// The norm's shift through the SDF head, plus the head's bias.
    head_bias: f32,
}

fn data<const D: usize>(t: Tensor<D>) -> Vec<f32> {
    t.into_data()
        .convert::<f32>()
        .try_to_vec::<f32>()
        .expect("f32")
}

/// A layer's bias (or shift) of `len` values, zeros where it has none.
fn bias(b: &Option<Param<Tensor<1>>>, len: usize) -> Vec<f32> {
    b.as_ref()
        .map(|b| data(b.val()))
        .unwrap_or_else(|| vec![0.0; len])
}

/// A row-major matrix in a slice: its values and the stride between rows.
type Rows<'a> = (&'a [f32], usize);

/// `dst (m × n) = lhs (m × k) rhs (k × n)`, added to `dst` when `accumulate`; `rhs` is given
/// with its row and column strides, so a transposed matrix needs no copy.
fn product(
    (m, n, k): (usize, usize, usize),
    dst: &mut [f32],
    dst_row: usize,
    (lhs, lhs_row): Rows,
    (rhs, rhs_row, rhs_col): (&[f32], usize, usize),
    accumulate: bool,
) {
    if m == 0 || n == 0 || k == 0 {
        return;
    }
    assert!(dst.len() >= (m - 1) * dst_row + n);
    assert!(lhs.len() >= (m - 1) * lhs_row + k);
    assert!(rhs.len() > (k - 1) * rhs_row + (n - 1) * rhs_col);
    // SAFETY: the asserts above keep every index the strides reach inside the slices, and
    // `dst` does not overlap the inputs (it is borrowed mutably).
    unsafe {
        gemm::gemm(
            m,
            n,
            k,
            dst.as_mut_ptr(),
            1,
            dst_row as isize,
            accumulate,
            lhs.as_ptr(),
            1,
            lhs_row as isize,
            rhs.as_ptr(),
            rhs_col as isize,
            rhs_row as isize,
            1.0,
            1.0,
            false,
            false,
            false,
            gemm::Parallelism::None,
        );
    }
}

/// `out = x W + b` for the first `p` rows of `x` (`W` row-major `[in, out]`, `b` `[out]`).
fn affine(p: usize, x: Rows, weight: &[f32], bias: &[f32], out: &mut [f32]) {
    let o = bias.len();
    for row in out.chunks_exact_mut(o).take(p) {
        row.copy_from_slice(bias);
    }
    product((p, o, x.1), out, o, x, (weight, o, 1), true);
}

impl VecSetQueryPass {
    /// Read the query side of `vae` and the keys and values of `tokens` (one latent).
    pub fn new(vae: &VecSetVae, tokens: &VecSetTokens) -> Self {
        let attn = &vae.query_attn;
        let heads = attn.heads();
        let keys = tokens.keys_values().keys.clone();
        let [b, h, m, d] = keys.dims();
        assert!(b == 1 && h == heads, "one latent's tokens");
        let width = h * d;
        let scale = 1.0 / (d as f32).sqrt();
        // Folded in f64, then rounded once.
        let we = data(vae.embed.linear().weight.val());
        let be = bias(&vae.embed.linear().bias, width);
        let wq = data(attn.query().weight.val());
        let bq = bias(&attn.query().bias, width);
        let inputs = we.len() / width;
        let mut embed_query = vec![0.0f32; inputs * width];
        for i in 0..inputs {
            for j in 0..width {
                let s: f64 = (0..width)
                    .map(|t| we[i * width + t] as f64 * wq[t * width + j] as f64)
                    .sum();
                embed_query[i * width + j] = (s * scale as f64) as f32;
            }
        }
        let embed_query_bias: Vec<f32> = (0..width)
            .map(|j| {
                let s: f64 = (0..width)
                    .map(|t| be[t] as f64 * wq[t * width + j] as f64)
                    .sum::<f64>()
                    + bq[j] as f64;
                (s * scale as f64) as f32
            })
            .collect();
        let output = data(attn.output().weight.val());
        let output_bias = bias(&attn.output().bias, width);
        let gamma = data(vae.out_norm.gamma.val());
        let beta = bias(&vae.out_norm.beta, width);
        let w_sdf = data(vae.to_sdf.weight.val());
        let b_sdf = bias(&vae.to_sdf.bias, 1)[0];
        let head = gamma.iter().zip(&w_sdf).map(|(g, w)| g * w).collect();
        let head_bias = beta
            .iter()
            .zip(&w_sdf)
            .map(|(b, w)| *b as f64 * *w as f64)
            .sum::<f64>() as f32
            + b_sdf;
        VecSetQueryPass {
            frequencies: vae.embed.frequencies(),
            width,
            heads,
            tokens: m,
            embed_query,
            embed_query_bias,
            keys: data(keys),
            values: data(tokens.keys_values().values.clone()),
            output,
            output_bias,
            head,
            head_bias,
        }
    }

    /// The signed distance at each point, in order.
    pub fn sdf(&self, points: &[Point3]) -> Vec<Real> {
        let (w, m, f) = (self.width, self.tokens, self.frequencies);
        let d = w / self.heads;
        let inputs = 6 * f + 3;
        let mut features = vec![0.0f32; CHUNK * inputs];
        let mut q = vec![0.0f32; CHUNK * w];
        let mut scores = vec![0.0f32; CHUNK * m];
        let mut attended = vec![0.0f32; CHUNK * w];
        let mut out = vec![0.0f32; CHUNK * w];
        let mut sdf = Vec::with_capacity(points.len());
        for chunk in points.chunks(CHUNK) {
            let p = chunk.len();
            let xyz: Vec<f32> = chunk.iter().flat_map(|p| [p.x, p.y, p.z]).collect();
            fourier_features(&xyz, f, &mut features[..p * inputs]);
            affine(
                p,
                (&features, inputs),
                &self.embed_query,
                &self.embed_query_bias,
                &mut q,
            );
            for h in 0..self.heads {
                let keys = &self.keys[h * m * d..(h + 1) * m * d];
                let values = &self.values[h * m * d..(h + 1) * m * d];
                // scores = q_h K_h^T: K_h^T's (i, j) is keys[j d + i].
                product(
                    (p, m, d),
                    &mut scores,
                    m,
                    (&q[h * d..], w),
                    (keys, 1, d),
                    false,
                );
                softmax_rows_serial(&mut scores[..p * m], m);
                product(
                    (p, d, m),
                    &mut attended[h * d..],
                    w,
                    (&scores, m),
                    (values, d, 1),
                    false,
                );
            }
            affine(p, (&attended, w), &self.output, &self.output_bias, &mut out);
            for row in out.chunks_exact(w).take(p) {
                let mean = row.iter().sum::<f32>() / w as f32;
                let var = row.iter().map(|v| (v - mean) * (v - mean)).sum::<f32>() / w as f32;
                let dot: f32 = row
                    .iter()
                    .zip(&self.head)
                    .map(|(v, c)| (v - mean) * c)
                    .sum();
                sdf.push(dot / (var + LN_EPS).sqrt() + self.head_bias);
            }
        }
        sdf
    }
}

#[cfg(test)]
mod tests {
    use burn::tensor::{Device, Tensor, TensorData};

    use super::*;
    use crate::vae::testing::{randomise_sdf_head, tiny_vecset};
    use crate::vae::{Vae, VaeConfig};

    /// The pass gives the tensor path's signed distances, for more points than a chunk and
    /// a count that is not a multiple of it, on a VecSet with several heads.
    #[test]
    fn matches_the_tensor_path() {
        let device = Device::flex();
        let config = VaeConfig {
            heads: 4,
            ..tiny_vecset(16)
        };
        let Vae::VecSet(vae) = randomise_sdf_head(Vae::new(&config, &device), 3) else {
            panic!("the default architecture is the VecSet");
        };
        let z: Vec<f32> = (0..64).map(|i| (i as f32 * 0.37).sin()).collect();
        let z = Tensor::<3>::from_data(TensorData::new(z, [1, 16, 4]), &device);
        let tokens = vae.decode_tokens(z);
        let n = CHUNK + 77;
        let points: Vec<Point3> = (0..n)
            .map(|i| {
                let t = i as f32;
                Point3::new((t * 0.71).cos(), (t * 0.13).sin(), (t * 0.029).cos() * 0.9)
            })
            .collect();
        let flat: Vec<f32> = points.iter().flat_map(|p| [p.x, p.y, p.z]).collect();
        let x = Tensor::<3>::from_data(TensorData::new(flat, [1, n, 3]), &device);
        let expected = data(vae.sdf(&tokens, x));
        let got = VecSetQueryPass::new(&vae, &tokens).sdf(&points);
        assert_eq!(got.len(), n);
        let scale = expected.iter().fold(0f32, |m, v| m.max(v.abs()));
        assert!(scale > 1e-3, "the field is trivially small ({scale})");
        for (i, (g, e)) in got.iter().zip(&expected).enumerate() {
            assert!(
                (g - e).abs() <= 1e-5 * scale.max(1.0),
                "point {i}: {g} against {e}"
            );
        }
    }
}
