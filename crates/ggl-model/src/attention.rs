//! Multi-head attention, written out so that tangents can be carried through the query side.

use burn::module::Module;
use burn::nn::{Linear, LinearConfig};
use burn::tensor::{Device, Tensor};

use crate::softmax::softmax_last;

/// Multi-head (cross- or self-) attention with separate query, key, value and output maps.
#[derive(Module, Debug)]
pub struct Attention {
    query: Linear,
    key: Linear,
    value: Linear,
    output: Linear,
    heads: usize,
}

/// Keys and values of a context, split into heads: computed once, attended to many times.
#[derive(Clone, Debug)]
pub struct KeysValues {
    /// `[B, H, M, d]`
    pub keys: Tensor<4>,
    /// `[B, H, M, d]`
    pub values: Tensor<4>,
}

fn split_heads(x: Tensor<3>, heads: usize) -> Tensor<4> {
    let [b, n, w] = x.dims();
    x.reshape([b, n, heads, w / heads]).swap_dims(1, 2)
}

fn merge_heads(x: Tensor<4>) -> Tensor<3> {
    let [b, h, n, d] = x.dims();
    x.swap_dims(1, 2).reshape([b, n, h * d])
}

fn weight3(l: &Linear, b: usize) -> Tensor<3> {
    l.weight.val().unsqueeze_dim::<3>(0).repeat_dim(0, b)
}

/// `g W^T` for a linear layer's weight `W` `[in, out]` and `g` `[B, N, out]`: the gradient
/// in the layer's input.
fn transposed(g: Tensor<3>, l: &Linear) -> Tensor<3> {
    let [b, n, o] = g.dims();
    let w = l.weight.val();
    let i = w.dims()[0];
    g.reshape([b * n, o])
        .matmul(w.transpose())
        .reshape([b, n, i])
}

impl Attention {
    /// `width` channels in `heads` heads (width must be a multiple of heads).
    pub fn new(width: usize, heads: usize, device: &Device) -> Self {
        assert!(
            heads > 0 && width.is_multiple_of(heads),
            "width {width} is not a multiple of {heads} heads"
        );
        let lin = || LinearConfig::new(width, width).init(device);
        Attention {
            query: lin(),
            key: lin(),
            value: lin(),
            output: lin(),
            heads,
        }
    }

    /// The number of heads.
    pub(crate) fn heads(&self) -> usize {
        self.heads
    }

    /// The query map.
    pub(crate) fn query(&self) -> &Linear {
        &self.query
    }

    /// The output map.
    pub(crate) fn output(&self) -> &Linear {
        &self.output
    }

    /// # Shapes
    /// - `context`: `[B, M, W]`
    pub fn keys_values(&self, context: Tensor<3>) -> KeysValues {
        KeysValues {
            keys: split_heads(self.key.forward(context.clone()), self.heads),
            values: split_heads(self.value.forward(context), self.heads),
        }
    }

    /// # Shapes
    /// - `x`: `[B, N, W]`, `context`: `[B, M, W]`, output: `[B, N, W]`
    pub fn forward(&self, x: Tensor<3>, context: Tensor<3>) -> Tensor<3> {
        let kv = self.keys_values(context);
        self.attend(x, &kv)
    }

    /// Attend from `x` to precomputed keys and values.
    pub fn attend(&self, x: Tensor<3>, kv: &KeysValues) -> Tensor<3> {
        self.attend_keeping_weights(x, kv).0
    }

    /// [`Self::attend`], also returning the attention weights `[B, H, N, M]` that
    /// [`Self::input_gradient`] needs.
    pub fn attend_keeping_weights(&self, x: Tensor<3>, kv: &KeysValues) -> (Tensor<3>, Tensor<4>) {
        let q = split_heads(self.query.forward(x), self.heads);
        let [_, _, _, d] = q.dims();
        let scores = q
            .matmul(kv.keys.clone().swap_dims(2, 3))
            .div_scalar((d as f32).sqrt());
        let weights = softmax_last(scores);
        let out = self
            .output
            .forward(merge_heads(weights.clone().matmul(kv.values.clone())));
        (out, weights)
    }

    /// The gradient in the attention's input `x` `[B, N, W]` of a scalar whose gradient in
    /// the output is `g` `[B, N, W]`, through the query side only (the keys and values are the
    /// context's): reverse mode, given the `weights` of [`Self::attend_keeping_weights`]. With
    /// `a = softmax(s)`, `s = q k^T / sqrt(d)` and `out = a v`: `g_a = g_out v^T`,
    /// `g_s = a * (g_a - sum(a * g_a))`, `g_q = g_s k / sqrt(d)`. It stays differentiable in
    /// `g`, the keys, the values and the weights; it costs a third of carrying three tangents
    /// through ([`Self::attend_with_tangents`]).
    pub fn input_gradient(&self, weights: Tensor<4>, kv: &KeysValues, g: Tensor<3>) -> Tensor<3> {
        let g_av = split_heads(transposed(g, &self.output), self.heads); // [B, H, N, d]
        let d = g_av.dims()[3];
        let g_a = g_av.matmul(kv.values.clone().swap_dims(2, 3)); // [B, H, N, M]
        let ag = weights.clone() * g_a;
        let g_s = ag.clone() - weights * ag.sum_dim(3);
        let g_q = g_s.matmul(kv.keys.clone()).div_scalar((d as f32).sqrt());
        transposed(merge_heads(g_q), &self.query)
    }

    /// Attend from `x` and carry the tangents `dx` (3 per query, axis-major) through.
    ///
    /// # Shapes
    /// - `x`: `[B, N, W]`, `dx`: `[B, 3N, W]`; outputs likewise.
    pub fn attend_with_tangents(
        &self,
        x: Tensor<3>,
        dx: Tensor<3>,
        kv: &KeysValues,
    ) -> (Tensor<3>, Tensor<3>) {
        let [b, n, _] = x.dims();
        let q = split_heads(self.query.forward(x), self.heads);
        let dq = split_heads(dx.matmul(weight3(&self.query, b)), self.heads);
        let [_, h, _, d] = q.dims();
        let scale = 1.0 / (d as f32).sqrt();
        let kt = kv.keys.clone().swap_dims(2, 3);
        let a = softmax_last(q.matmul(kt.clone()).mul_scalar(scale)); // [B, H, N, M]
        let ds = dq.matmul(kt).mul_scalar(scale); // [B, H, 3N, M]
        let m = ds.dims()[3];
        // d softmax = a * (ds - sum(a * ds)), so d(a v) = (a * ds) v - sum(a * ds) (a v):
        // no tensor of the full tangent weights is formed. The three axes broadcast against
        // the primal instead of copies of it.
        let ads = (ds.reshape([b, h, 3, n, m]) * a.clone().unsqueeze_dim::<5>(2)).reshape([
            b,
            h,
            3 * n,
            m,
        ]);
        let row = ads.clone().sum_dim(3).reshape([b, h, 3, n, 1]); // [B, H, 3, N, 1]
        let av = a.matmul(kv.values.clone()); // [B, H, N, d]
        let dav = ads.matmul(kv.values.clone()).reshape([b, h, 3, n, d])
            - row * av.clone().unsqueeze_dim::<5>(2);
        let dav = dav.reshape([b, h, 3 * n, d]);
        let out = self.output.forward(merge_heads(av));
        let dout = merge_heads(dav).matmul(weight3(&self.output, b));
        (out, dout)
    }
}
