//! The grid VAE: a latent of `cells^3` tokens on a fixed grid over `[-1, 1]^3`, decoded into a
//! finer feature grid that is interpolated at each query and read out by a small MLP.
//!
//! Every query sees only the features around it, so the decoder learns local geometry (a leg,
//! a slat) once for the whole box instead of through global attention over a few tokens; on a
//! CPU budget that is the difference between a field that fits thin parts and a flat one
//! (MODELS.md). The convolutions run once per latent; a query costs a gather of 8 corners (27
//! with the B-spline) and the MLP, and its exact spatial gradient is the interpolation's plus
//! the MLP's.

use std::sync::Arc;

use burn::module::Module;
use burn::nn::conv::{Conv3d, Conv3dConfig, ConvTranspose3d, ConvTranspose3dConfig};
use burn::nn::{Linear, LinearConfig, PaddingConfig3d};
use burn::tensor::activation::relu;
use burn::tensor::{Device, IndexingUpdateOp, Int, Tensor, TensorData};

use crate::embed::PointEmbed;
use crate::vae::sparse_conv;
use crate::vae::weighted_gather::{GatherPlan, weighted_gather};
use crate::vae::{Interpolation, Posterior, VaeConfig};

/// The grid VAE's modules ([`crate::vae::VaeArchitecture::Grid`]).
#[derive(Module, Debug)]
pub struct GridVae {
    /// Fourier features of each input point, then the first layer of the point MLP.
    pub(crate) point_embed: PointEmbed,
    /// With `local_frequencies`: Fourier features of each input point's offset inside its
    /// latent cell, added to the point embedding (zero at the start).
    pub(crate) local_embed: Option<PointEmbed>,
    pub(crate) point_mlp: [Linear; 2],
    pub(crate) encoder_convs: [Conv3d; 2],
    pub(crate) to_mean: Conv3d,
    pub(crate) to_log_var: Conv3d,
    pub(crate) from_latent: Conv3d,
    pub(crate) upsample: ConvTranspose3d,
    pub(crate) feature_conv: Conv3d,
    /// With `fine_features`: a second doubling of the feature grid (to `4 * cells` per axis),
    /// a convolution there, and the projection of its interpolated features that is added to
    /// the first grid's (zero at the start, so a model loaded without them is unchanged).
    pub(crate) fine_upsample: Option<ConvTranspose3d>,
    pub(crate) fine_conv: Option<Conv3d>,
    pub(crate) fine_proj: Option<Linear>,
    /// Fourier features of the query, projected to the feature grid's channels.
    pub(crate) query_embed: PointEmbed,
    pub(crate) mlp: [Linear; 2],
    pub(crate) to_sdf: Linear,
    pub(crate) cells: usize,
    /// How the feature grid is read at a query; a setting, not a weight.
    #[module(skip)]
    pub(crate) interpolation: Interpolation,
}

/// The decoder's latent-only part: the feature grid, one row per cell, and the finer grid
/// when the model has one.
#[derive(Clone, Debug)]
pub struct FeatureGrid {
    /// `[B * S^3, F]`, row `b * S^3 + (i * S + j) * S + k` for the cell at `(i, j, k)`.
    rows: Tensor<2>,
    /// Cells per axis `S` of the feature grid.
    size: usize,
    /// The finer grid's rows `[B * (2S)^3, F']`, laid out alike.
    fine: Option<Tensor<2>>,
    /// Where only the cells that given queries read were computed
    /// ([`GridVae::decode_grid_at`]): the row in `rows` of each cell of the full layout, -1
    /// for the cells left out.
    index: Option<Vec<i64>>,
    /// The same for the finer grid's rows.
    fine_index: Option<Vec<i64>>,
}

impl FeatureGrid {
    /// Cells whose features were computed: all of them for [`GridVae::decode_grid`], those
    /// the queries read for [`GridVae::decode_grid_at`].
    pub fn cells_computed(&self) -> usize {
        self.rows.dims()[0]
    }
}

fn conv(c_in: usize, c_out: usize, kernel: usize, device: &Device) -> Conv3d {
    let pad = kernel / 2;
    Conv3dConfig::new([c_in, c_out], [kernel; 3])
        .with_padding(PaddingConfig3d::Explicit(pad, pad, pad))
        .init(device)
}

/// `[B, R^3, C]` token rows to the `[B, C, R, R, R]` volume the convolutions take.
fn tokens_to_volume(t: Tensor<3>, r: usize) -> Tensor<5> {
    let [b, _, c] = t.dims();
    t.swap_dims(1, 2).reshape([b, c, r, r, r])
}

/// The inverse of [`tokens_to_volume`].
fn volume_to_tokens(v: Tensor<5>) -> Tensor<3> {
    let [b, c, r, _, _] = v.dims();
    v.reshape([b, c, r * r * r]).swap_dims(1, 2)
}

fn xyz(x: &Tensor<3>) -> Vec<f32> {
    x.clone()
        .into_data()
        .try_to_vec::<f32>()
        .expect("f32 points")
}

/// Each point's offset inside the latent cell it falls in, per axis in [-1, 1] (-1 at the
/// cell's lower face); points outside the box get the offset of the nearest cell's face.
///
/// # Shapes
/// - `points`: `[B, N, 3]`, output: `[B, N, 3]`
fn cell_offsets(points: &Tensor<3>, r: usize) -> Tensor<3> {
    let offsets: Vec<f32> = xyz(points)
        .into_iter()
        .map(|v| {
            let u = ((v + 1.0) * 0.5 * r as f32).clamp(0.0, r as f32);
            let cell = (u.floor()).min(r as f32 - 1.0);
            2.0 * (u - cell) - 1.0
        })
        .collect();
    Tensor::<3>::from_data(TensorData::new(offsets, points.dims()), &points.device())
}

/// The cell of `[-1, 1]` that coordinate `v` falls in, on `r` cells; `None` outside.
fn cell_of(v: f32, r: usize) -> Option<usize> {
    let u = (v + 1.0) * 0.5 * r as f32;
    (u >= 0.0 && u <= r as f32).then(|| (u as usize).min(r - 1))
}

/// The interpolation of a cell-centred grid of `s` cells per axis at the points `xyz` (flat),
/// for batch rows `b = point / per_batch`: each point's `per_point` cell rows (8 for the
/// trilinear weights, 27 for the quadratic B-spline), their weights, and the weights'
/// derivatives along x, y and z. Near the border the weights extrapolate (linearly, or the
/// B-spline's quadratics), so the field and its gradient stay continuous up to the box's
/// faces.
struct Corners {
    per_point: usize,
    rows: Vec<i64>,
    weights: Vec<f32>,
    /// `[point][axis][corner]`
    tangents: Vec<f32>,
}

/// Along one axis at grid coordinate `u` (cell `i`'s centre at `u = i`): the first cell read,
/// and the weights of the cells from it on and their derivatives in `u` (2 cells for the
/// trilinear weights, 3 for the B-spline).
fn axis_weights(u: f32, s: usize, bspline: bool) -> (usize, [f32; 3], [f32; 3]) {
    if bspline {
        let i = u.round().clamp(1.0, (s - 2) as f32);
        let f = u - i;
        let w = [
            0.5 * (0.5 - f) * (0.5 - f),
            0.75 - f * f,
            0.5 * (0.5 + f) * (0.5 + f),
        ];
        (i as usize - 1, w, [f - 0.5, -2.0 * f, 0.5 + f])
    } else {
        let i = u.floor().clamp(0.0, (s - 2) as f32);
        let t = u - i;
        (i as usize, [1.0 - t, t, 0.0], [-1.0, 1.0, 0.0])
    }
}

fn corners(
    xyz: &[f32],
    per_batch: usize,
    s: usize,
    with_tangents: bool,
    interpolation: Interpolation,
) -> Corners {
    let n = xyz.len() / 3;
    let bspline = interpolation == Interpolation::Bspline;
    let m = if bspline { 3 } else { 2 };
    let k_all = m * m * m;
    let mut c = Corners {
        per_point: k_all,
        rows: Vec::with_capacity(k_all * n),
        weights: Vec::with_capacity(k_all * n),
        tangents: Vec::with_capacity(if with_tangents { 3 * k_all * n } else { 0 }),
    };
    let du = 0.5 * s as f32; // du/dx
    for p in 0..n {
        let base = (p / per_batch * s * s * s) as i64;
        let axes: [(usize, [f32; 3], [f32; 3]); 3] =
            std::array::from_fn(|a| axis_weights((xyz[3 * p + a] + 1.0) * du - 0.5, s, bspline));
        let w = |a: usize, d: usize| axes[a].1[d];
        let dw = |a: usize, d: usize| axes[a].2[d] * du;
        let offsets = |k: usize| [k / (m * m), (k / m) % m, k % m];
        for k in 0..k_all {
            let d = offsets(k);
            let cell = ((axes[0].0 + d[0]) * s + axes[1].0 + d[1]) * s + axes[2].0 + d[2];
            c.rows.push(base + cell as i64);
            c.weights.push(w(0, d[0]) * w(1, d[1]) * w(2, d[2]));
        }
        if with_tangents {
            for a in 0..3 {
                for k in 0..k_all {
                    let d = offsets(k);
                    let mut v = dw(a, d[a]);
                    for o in (0..3).filter(|&o| o != a) {
                        v *= w(o, d[o]);
                    }
                    c.tangents.push(v);
                }
            }
        }
    }
    c
}

impl GridVae {
    /// A freshly initialised grid VAE.
    pub fn new(config: &VaeConfig, device: &Device) -> Self {
        let g = &config.grid;
        let (w, c, f, h) = (config.width, config.channels, g.features, g.hidden);
        let lin = |i: usize, o: usize| LinearConfig::new(i, o).init(device);
        let up = |i: usize, o: usize| {
            ConvTranspose3dConfig::new([i, o], [2; 3])
                .with_stride([2; 3])
                .init(device)
        };
        let fine = g.fine_features;
        GridVae {
            point_embed: PointEmbed::new(config.frequencies, w, device),
            local_embed: (g.local_frequencies > 0)
                .then(|| PointEmbed::zeros(g.local_frequencies, w, device)),
            point_mlp: [lin(w, w), lin(w, w)],
            encoder_convs: [conv(w, w, 3, device), conv(w, w, 3, device)],
            to_mean: conv(w, c, 1, device),
            to_log_var: conv(w, c, 1, device),
            from_latent: conv(c, w, 3, device),
            upsample: up(w, f),
            feature_conv: conv(f, f, 3, device),
            fine_upsample: (fine > 0).then(|| up(f, fine)),
            fine_conv: (fine > 0).then(|| conv(fine, fine, 3, device)),
            fine_proj: (fine > 0).then(|| {
                LinearConfig::new(fine, f)
                    .with_bias(false)
                    .with_initializer(burn::nn::Initializer::Zeros)
                    .init(device)
            }),
            query_embed: PointEmbed::new(config.frequencies, f, device),
            mlp: [lin(2 * f, h), lin(h, h)],
            to_sdf: lin(h, 1),
            cells: g.cells,
            interpolation: g.interpolation,
        }
    }

    /// The point MLP's features `[B, N, W]` of `points`, averaged over the points of each of
    /// `len` slots: `slots[p]` is point `p`'s (flat over the batch), `len` for a point that
    /// counts nowhere. Output `[len, W]`, zero for a slot no point has.
    fn pool(&self, points: Tensor<3>, slots: Vec<usize>, len: usize) -> Tensor<2> {
        let [b, n, _] = points.dims();
        let device = points.device();
        let mut counts = vec![0f32; len + 1];
        for &s in &slots {
            counts[s] += 1.0;
        }
        let inv: Vec<f32> = counts.iter().map(|&c| 1.0 / c.max(1.0)).collect();
        let mut h = self.point_embed.forward(points.clone());
        if let Some(local) = &self.local_embed {
            h = h + local.forward(cell_offsets(&points, self.cells));
        }
        h = relu(self.point_mlp[0].forward(relu(h)));
        let h = self.point_mlp[1].forward(h);
        let w = h.dims()[2];
        let slots = slots.into_iter().map(|s| s as i64).collect();
        let rows = Tensor::<1, Int>::from_data(TensorData::new(slots, [b * n]), &device);
        let inv = Tensor::<2>::from_data(TensorData::new(inv, [len + 1, 1]), &device);
        (Tensor::<2>::zeros([len + 1, w], &device).select_assign(
            0,
            rows,
            h.reshape([b * n, w]),
            IndexingUpdateOp::Add,
        ) * inv)
            .slice([0..len, 0..w])
    }

    /// Encode point clouds: a point MLP, the mean of its features over the points in each
    /// latent cell (empty cells and points outside `[-1, 1]^3` give nothing), convolutions.
    /// The convolutions run over only the cells that carry something
    /// ([`super::sparse_conv`]); the posterior equals [`Self::encode_dense`]'s up to rounding.
    ///
    /// # Shapes
    /// - `points`: `[B, N, 3]`, output: `[B, cells^3, C]` twice
    pub fn encode(&self, points: Tensor<3>) -> Posterior {
        let [b, n, _] = points.dims();
        let r = self.cells;
        let cells = r * r * r;
        let device = points.device();
        let flat = xyz(&points);
        let full: Vec<Option<usize>> = (0..b * n)
            .map(|p| match [0, 1, 2].map(|a| cell_of(flat[3 * p + a], r)) {
                [Some(i), Some(j), Some(k)] => Some(p / n * cells + (i * r + j) * r + k),
                _ => None,
            })
            .collect();
        // The occupied cells in layout order, numbered; with none, one cell of zeros keeps
        // the products non-empty (it adds nothing). Points outside the box go to a spare slot
        // past them, dropped below.
        let mut slot = vec![-1i64; b * cells];
        for &c in full.iter().flatten() {
            slot[c] = 0;
        }
        let mut occupied = Vec::new();
        for (row, s) in slot.iter_mut().enumerate() {
            if *s == 0 {
                *s = occupied.len() as i64;
                occupied.push(row);
            }
        }
        if occupied.is_empty() {
            occupied.push(0);
        }
        let spare = occupied.len();
        let slots = full
            .iter()
            .map(|c| c.map_or(spare, |c| slot[c] as usize))
            .collect();
        let pooled = self.pool(points, slots, spare);
        let w = pooled.dims()[1];
        // The first convolution from the occupied cells; everywhere else it is relu(bias).
        let [conv1, conv2] = &self.encoder_convs;
        let (s1, reached) = sparse_conv::scatter_conv(conv1, pooled, &occupied, r, b);
        let (h1, c1) = match sparse_conv::bias_row(conv1) {
            Some(bias) => (relu(s1 + bias.clone()), relu(bias)),
            None => (relu(s1), Tensor::zeros([1, w], &device)),
        };
        // The second: its input is c1 plus a part that is zero outside the cells reached.
        let idx = Tensor::<1, Int>::from_data(
            TensorData::new(
                reached.iter().map(|&p| p as i64).collect::<Vec<_>>(),
                [reached.len()],
            ),
            &device,
        );
        let delta = h1.select(0, idx) - c1.clone();
        let (s2, _) = sparse_conv::scatter_conv(conv2, delta, &reached, r, b);
        let mut pre = s2.reshape([b, cells, w])
            + sparse_conv::constant_conv(conv2, c1, r).unsqueeze_dim::<3>(0);
        if let Some(bias) = sparse_conv::bias_row(conv2) {
            pre = pre + bias.unsqueeze_dim::<3>(0);
        }
        let h2 = relu(pre).reshape([b * cells, w]);
        let c = |t: Tensor<2>| {
            let ch = t.dims()[1];
            t.reshape([b, cells, ch])
        };
        Posterior {
            mean: c(sparse_conv::pointwise(&self.to_mean, h2.clone())),
            log_var: c(sparse_conv::pointwise(&self.to_log_var, h2)).clamp(-30.0, 20.0),
        }
    }

    /// [`Self::encode`] with dense convolutions over the whole grid: the reference the
    /// sparse encoder is tested against, several times slower.
    ///
    /// # Shapes
    /// - `points`: `[B, N, 3]`, output: `[B, cells^3, C]` twice
    pub fn encode_dense(&self, points: Tensor<3>) -> Posterior {
        let [b, n, _] = points.dims();
        let r = self.cells;
        let cells = r * r * r;
        let flat = xyz(&points);
        // Points outside the box go to one spare row past the grid, dropped below.
        let slots = (0..b * n)
            .map(|p| match [0, 1, 2].map(|a| cell_of(flat[3 * p + a], r)) {
                [Some(i), Some(j), Some(k)] => p / n * cells + (i * r + j) * r + k,
                _ => b * cells,
            })
            .collect();
        let pooled = self.pool(points, slots, b * cells);
        let w = pooled.dims()[1];
        let pooled = pooled.reshape([b, cells, w]);
        let mut v = tokens_to_volume(pooled, r);
        for c in &self.encoder_convs {
            v = relu(c.forward(v));
        }
        Posterior {
            mean: volume_to_tokens(self.to_mean.forward(v.clone())),
            log_var: volume_to_tokens(self.to_log_var.forward(v)).clamp(-30.0, 20.0),
        }
    }

    /// The feature grid of latents `z` `[B, cells^3, C]`.
    pub fn decode_grid(&self, z: Tensor<3>) -> FeatureGrid {
        let v = relu(self.from_latent.forward(tokens_to_volume(z, self.cells)));
        let v = self.feature_conv.forward(relu(self.upsample.forward(v)));
        let fine = match (&self.fine_upsample, &self.fine_conv) {
            (Some(up), Some(conv)) => {
                Some(rows_of(conv.forward(relu(up.forward(relu(v.clone()))))))
            }
            _ => None,
        };
        FeatureGrid {
            rows: rows_of(v),
            size: 2 * self.cells,
            fine,
            index: None,
            fine_index: None,
        }
    }

    /// The feature grid of latents `z` `[B, cells^3, C]` at only the cells that the
    /// `queries` (`[B, N, 3]` each) interpolate from. Each of the decoder's latent layers runs
    /// as one matrix product over just the cells the next one reads: the last convolution
    /// over the 3x3x3 neighbourhoods of the queries' cells, the upsampling (a 2x2x2 transposed
    /// convolution of stride 2, so each coarse cell alone gives its 8 fine cells) at the
    /// parents of those neighbourhoods, and the first convolution at the parents'
    /// neighbourhoods in `z`. With the finer grid, its convolution and upsampling run the same
    /// way at the queries' cells of the finer grid, and the first grid is computed at the
    /// parents they need as well. The features equal [`Self::decode_grid`]'s at those cells up
    /// to rounding, and so do the signed distances at the queries and their gradients.
    pub fn decode_grid_at(&self, z: Tensor<3>, queries: &[&Tensor<3>]) -> FeatureGrid {
        let [b, _, c_lat] = z.dims();
        let device = z.device();
        let r = self.cells;
        let s = 2 * r;
        let points: Vec<(Vec<f32>, usize)> =
            queries.iter().map(|x| (xyz(x), x.dims()[1])).collect();
        // The cells of a grid of `size` per axis that the queries' trilinear corners fall on,
        // marked 0 (-1 elsewhere) in the full layout.
        let read = |size: usize| {
            let mut index = vec![-1i64; b * size * size * size];
            for (flat, n) in &points {
                for row in corners(flat, *n, size, false, self.interpolation).rows {
                    index[row as usize] = 0;
                }
            }
            index
        };
        let mut index = read(s);
        let fine_plan = match (&self.fine_upsample, &self.fine_conv) {
            (Some(up), Some(conv)) => {
                let mut fine_index = read(2 * s);
                let fine_cells = number_marked(&mut fine_index);
                let (parents, gather) = upsampled_neighbourhoods(&fine_cells, 2 * s, b);
                // The first grid is needed at the parents of the finer grid's neighbourhoods.
                for &p in &parents {
                    index[p] = 0;
                }
                Some((up, conv, fine_index, parents, gather))
            }
            _ => None,
        };
        let cells = number_marked(&mut index);
        let (parents, fine_rows) = upsampled_neighbourhoods(&cells, s, b);
        // The first convolution at the parents: their 3x3x3 neighbourhoods in z, a zero row
        // past the end for the padding.
        let zero_z = (b * r * r * r) as i64;
        let mut z_rows = Vec::with_capacity(27 * parents.len());
        for &p in &parents {
            neighbourhood(p, r, |cell| {
                z_rows.push(match cell {
                    Some((base, [a, bb, c])) => (base + (a * r + bb) * r + c) as i64,
                    None => zero_z,
                })
            });
        }
        let k = parents.len();
        let z = Tensor::cat(
            vec![
                z.reshape([b * r * r * r, c_lat]),
                Tensor::zeros([1, c_lat], &device),
            ],
            0,
        );
        let idx = Tensor::<1, Int>::from_data(TensorData::new(z_rows, [27 * k]), &device);
        let v = relu(conv_rows(
            &self.from_latent,
            z.select(0, idx).reshape([k, 27 * c_lat]),
        ));
        let out = conv_at(
            &self.feature_conv,
            upsample_rows(&self.upsample, v),
            fine_rows,
        );
        let (fine, fine_index) = match fine_plan {
            Some((up, conv, fine_index, parents, gather)) => {
                let rows: Vec<i64> = parents.iter().map(|&p| index[p]).collect();
                let idx =
                    Tensor::<1, Int>::from_data(TensorData::new(rows, [parents.len()]), &device);
                let u = upsample_rows(up, relu(out.clone().select(0, idx)));
                (Some(conv_at(conv, u, gather)), Some(fine_index))
            }
            None => (None, None),
        };
        FeatureGrid {
            rows: out,
            size: s,
            fine,
            index: Some(index),
            fine_index,
        }
    }

    /// The features at `x`: the first grid's, plus the finer grid's projected (a linear map,
    /// so its tangents are the projected tangents).
    fn interpolate(&self, grid: &FeatureGrid, x: &Tensor<3>, with_tangents: bool) -> Interp {
        let flat = xyz(x);
        let mut out = interpolate_rows(
            &grid.rows,
            grid.size,
            grid.index.as_deref(),
            x,
            &flat,
            with_tangents,
            self.interpolation,
        );
        if let (Some(rows), Some(proj)) = (&grid.fine, &self.fine_proj) {
            let fine = interpolate_rows(
                rows,
                2 * grid.size,
                grid.fine_index.as_deref(),
                x,
                &flat,
                with_tangents,
                self.interpolation,
            );
            out.features = out.features + proj.forward(fine.features);
            out.tangents = match (out.tangents, fine.tangents) {
                (Some(t), Some(ft)) => Some(t + proj.forward(ft)),
                (t, _) => t,
            };
        }
        out
    }

    /// Signed distance at query points (raw, untruncated).
    ///
    /// # Shapes
    /// - `x`: `[B, N, 3]`, output: `[B, N]`
    pub fn sdf(&self, grid: &FeatureGrid, x: Tensor<3>) -> Tensor<2> {
        let interp = self.interpolate(grid, &x, false);
        let mut h = Tensor::cat(vec![interp.features, self.query_embed.forward(x)], 2);
        for l in &self.mlp {
            h = relu(l.forward(h));
        }
        self.to_sdf.forward(h).squeeze_dim(2)
    }

    /// Signed distance and its exact gradient in `x` (forward-mode tangents through the
    /// interpolation weights, the Fourier features and the MLP); both stay differentiable in
    /// the latent and the weights.
    ///
    /// # Shapes
    /// - `x`: `[B, N, 3]`, output: `([B, N], [B, N, 3])`
    pub fn sdf_with_gradient(&self, grid: &FeatureGrid, x: Tensor<3>) -> (Tensor<2>, Tensor<3>) {
        let [b, n, _] = x.dims();
        let interp = self.interpolate(grid, &x, true);
        let (q, dq) = self.query_embed.forward_with_tangents(x);
        let mut h = Tensor::cat(vec![interp.features, q], 2);
        let mut dh = Tensor::cat(vec![interp.tangents.expect("asked for tangents"), dq], 2);
        for l in &self.mlp {
            let pre = l.forward(h);
            let width = pre.dims()[2];
            let on = pre.clone().greater_elem(0.0).float(); // relu'
            let dpre = matmul_weight(dh, l);
            dh = (dpre.reshape([b, 3, n, width]) * on.unsqueeze_dim::<4>(1)).reshape([
                b,
                3 * n,
                width,
            ]);
            h = relu(pre);
        }
        let f = self.to_sdf.forward(h).squeeze_dim(2);
        let df = matmul_weight(dh, &self.to_sdf)
            .reshape([b, 3, n])
            .swap_dims(1, 2);
        (f, df)
    }
}

/// `[B, C, S, S, S]` to rows `[B * S^3, C]`.
fn rows_of(v: Tensor<5>) -> Tensor<2> {
    let t = volume_to_tokens(v); // [B, S^3, C]
    let [b, s3, c] = t.dims();
    t.reshape([b * s3, c])
}

/// The 3x3x3 neighbourhood of the cell at `row` (`b * S^3 + (i * S + j) * S + k`) of a grid of
/// `s` cells per axis, in a 3x3x3 convolution's weight order: `f` gets each neighbour's
/// batch base row and cell, or `None` past the grid's faces (the zero padding).
fn neighbourhood(row: usize, s: usize, mut f: impl FnMut(Option<(usize, [usize; 3])>)) {
    let s3 = s * s * s;
    let (base, cell) = (row - row % s3, row % s3);
    let (i, j, k) = (cell / (s * s), cell / s % s, cell % s);
    for di in 0..3 {
        for dj in 0..3 {
            for dk in 0..3 {
                let (a, bb, c) = (i + di, j + dj, k + dk);
                let inside = (1..=s).contains(&a) && (1..=s).contains(&bb) && (1..=s).contains(&c);
                f(inside.then(|| (base, [a - 1, bb - 1, c - 1])));
            }
        }
    }
}

/// Number the cells marked 0 in `index` (the full layout of a grid) in layout order, writing
/// each one's number in its place; the marked cells' rows, in that order.
fn number_marked(index: &mut [i64]) -> Vec<usize> {
    let mut cells = Vec::new();
    for (row, slot) in index.iter_mut().enumerate() {
        if *slot == 0 {
            *slot = cells.len() as i64;
            cells.push(row);
        }
    }
    cells
}

/// For a 3x3x3 convolution at `cells` (rows of the full layout of `b` grids of `s` cells per
/// axis) whose input is the 2x2x2 stride-2 upsampling of the grid of `s / 2`: the coarse
/// cells (parents) whose upsampling gives the cells' neighbourhoods, in order of first use,
/// and for each cell's 27 neighbours in [`neighbourhood`]'s order the row of the upsampled
/// parents (`8 * parent + offset`, see [`upsample_rows`]), -1 past the grid's faces.
fn upsampled_neighbourhoods(cells: &[usize], s: usize, b: usize) -> (Vec<usize>, Vec<i64>) {
    let r = s / 2;
    let mut parent_slot = vec![-1i64; b * r * r * r];
    let mut parents = Vec::new();
    let mut rows = Vec::with_capacity(27 * cells.len());
    for &row in cells {
        neighbourhood(row, s, |cell| {
            let Some((base, [a, bb, c])) = cell else {
                rows.push(-1);
                return;
            };
            let parent = base / 8 + ((a / 2) * r + bb / 2) * r + c / 2;
            if parent_slot[parent] < 0 {
                parent_slot[parent] = parents.len() as i64;
                parents.push(parent);
            }
            let offset = ((a % 2) * 2 + bb % 2) * 2 + c % 2;
            rows.push(parent_slot[parent] * 8 + offset as i64);
        });
    }
    (parents, rows)
}

/// The 2x2x2 stride-2 transposed convolution `up` of the rows `v` `[K, in]`, then relu: row
/// `8 * k + offset` is the fine cell at `offset` (`(d, h, w)`-major) of input row `k`; one
/// zero row past the end stands for the padding.
fn upsample_rows(up: &ConvTranspose3d, v: Tensor<2>) -> Tensor<2> {
    let [k, c_in] = v.dims();
    let device = v.device();
    // The weight [in, out, 2, 2, 2] as [in, 8 * out], offsets (d, h, w)-major.
    let w = up.weight.val();
    let c_out = w.dims()[1];
    let w = w.permute([0, 2, 3, 4, 1]).reshape([c_in, 8 * c_out]);
    let mut u = v.matmul(w).reshape([8 * k, c_out]);
    if let Some(bias) = &up.bias {
        u = u + bias.val().unsqueeze_dim::<2>(0);
    }
    Tensor::cat(vec![relu(u), Tensor::zeros([1, c_out], &device)], 0)
}

/// The 3x3x3 convolution `conv` at the cells whose neighbourhoods' rows in `u` (from
/// [`upsample_rows`], its last row zero) are `rows`, 27 a cell, -1 for the padding.
fn conv_at(conv: &Conv3d, u: Tensor<2>, rows: Vec<i64>) -> Tensor<2> {
    let [len, c] = u.dims();
    let zero = (len - 1) as i64;
    let n = rows.len() / 27;
    let rows: Vec<i64> = rows
        .into_iter()
        .map(|r| if r < 0 { zero } else { r })
        .collect();
    let idx = Tensor::<1, Int>::from_data(TensorData::new(rows, [27 * n]), &u.device());
    conv_rows(conv, u.select(0, idx).reshape([n, 27 * c]))
}

/// A 3x3x3 convolution as one product over gathered neighbourhoods `[K, 27 * in]` (rows in
/// [`neighbourhood`]'s order, channels innermost): the weight `[out, in, 3, 3, 3]` as
/// `[27 * in, out]`, plus the bias.
fn conv_rows(conv: &Conv3d, patches: Tensor<2>) -> Tensor<2> {
    let w = conv.weight.val();
    let [f_out, f_in, _, _, _] = w.dims();
    let w = w.permute([2, 3, 4, 1, 0]).reshape([27 * f_in, f_out]);
    let out = patches.matmul(w);
    match &conv.bias {
        Some(bias) => out + bias.val().unsqueeze_dim::<2>(0),
        None => out,
    }
}

/// The interpolation of the grid `rows` of `size` cells per axis at the points `x` (`flat`:
/// their coordinates), and the interpolation's tangents along x, y and z; `index` maps the
/// full layout's cells to `rows` where only some were computed.
fn interpolate_rows(
    rows: &Tensor<2>,
    size: usize,
    index: Option<&[i64]>,
    x: &Tensor<3>,
    flat: &[f32],
    with_tangents: bool,
    interpolation: Interpolation,
) -> Interp {
    let [b, n, _] = x.dims();
    let mut c = corners(flat, n, size, with_tangents, interpolation);
    let k = c.per_point;
    if let Some(index) = index {
        for r in &mut c.rows {
            *r = index[*r as usize];
            debug_assert!(
                *r >= 0,
                "a query outside the cells the grid was computed at"
            );
        }
    }
    let f = rows.dims()[1];
    let corner_rows: Vec<usize> = c.rows.iter().map(|&r| r as usize).collect();
    // The tangents' output rows are axis-major, (batch, axis, point): each a point's k
    // corners weighted by the weights' derivative along the axis.
    let tangents = with_tangents.then(|| {
        let mut index = Vec::with_capacity(3 * k * b * n);
        let mut weights = Vec::with_capacity(3 * k * b * n);
        for batch in 0..b {
            for a in 0..3 {
                for q in batch * n..(batch + 1) * n {
                    index.extend_from_slice(&corner_rows[k * q..k * q + k]);
                    weights.extend_from_slice(&c.tangents[(3 * q + a) * k..][..k]);
                }
            }
        }
        let plan = Arc::new(GatherPlan {
            index,
            weights,
            per_row: k,
        });
        weighted_gather(rows.clone(), &plan).reshape([b, 3 * n, f])
    });
    let plan = Arc::new(GatherPlan {
        index: corner_rows,
        weights: c.weights,
        per_row: k,
    });
    let features = weighted_gather(rows.clone(), &plan).reshape([b, n, f]);
    Interp { features, tangents }
}

struct Interp {
    /// `[B, N, F]`
    features: Tensor<3>,
    /// `[B, 3N, F]`, axis-major.
    tangents: Option<Tensor<3>>,
}

/// `t W` for tangents `[B, K, in]` and a linear layer's weight `[in, out]` (no bias).
fn matmul_weight(t: Tensor<3>, l: &Linear) -> Tensor<3> {
    let [b, k, i] = t.dims();
    let w = l.weight.val();
    let o = w.dims()[1];
    t.reshape([b * k, i]).matmul(w).reshape([b, k, o])
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Along one axis of 6 cells, a field `g(i)` at the cell centres read at `u`, and its
    /// slope in `u`.
    fn read_1d(g: &[f32], u: f32, bspline: bool) -> (f32, f32) {
        let (i0, w, dw) = axis_weights(u, g.len(), bspline);
        let m = if bspline { 3 } else { 2 };
        (0..m).fold((0.0, 0.0), |(v, d), k| {
            (v + w[k] * g[i0 + k], d + dw[k] * g[i0 + k])
        })
    }

    /// Both interpolations weigh to one and give back a linear field and its slope exactly,
    /// inside the box and past its border; the B-spline's slope of a curved field is
    /// continuous where it changes cells (u = i + 1/2) and the trilinear one's jumps at the
    /// centres (u = i).
    #[test]
    fn bspline_weights_are_smooth_where_trilinear_ones_crease() {
        let linear: Vec<f32> = (0..6).map(|i| 0.3 * i as f32 - 0.7).collect();
        for bspline in [false, true] {
            for step in 0..=70 {
                let u = -0.5 + step as f32 * 0.1;
                let (_, w, _) = axis_weights(u, 6, bspline);
                assert!((w.iter().sum::<f32>() - 1.0).abs() < 1e-5, "{u} {w:?}");
                let (v, d) = read_1d(&linear, u, bspline);
                assert!((v - (0.3 * u - 0.7)).abs() < 1e-5, "{bspline} at {u}: {v}");
                assert!((d - 0.3).abs() < 1e-5, "{bspline} slope at {u}: {d}");
            }
        }
        let curved = [0.0, 1.0, 0.0, 1.0, 0.0, 1.0];
        let jump = |u: f32, bspline: bool| {
            let e = 1e-3;
            let (v0, d0) = read_1d(&curved, u - e, bspline);
            let (v1, d1) = read_1d(&curved, u + e, bspline);
            ((v1 - v0).abs(), (d1 - d0).abs())
        };
        for i in 1..4 {
            let (dv, dd) = jump(i as f32 + 0.5, true);
            assert!(dv < 1e-2 && dd < 1e-2, "B-spline at {i}.5: {dv} {dd}");
            let (dv, dd) = jump(i as f32 + 1.0, false);
            assert!(dv < 1e-2 && dd > 0.3, "trilinear at {}: {dv} {dd}", i + 1);
        }
    }

    /// A point's offset is -1 at its cell's lower face, 0 at its centre, near 1 at its upper
    /// face; the box's upper face and points outside take the nearest cell's face.
    #[test]
    fn cell_offsets_run_across_each_cell() {
        let device = Device::flex();
        // 4 cells over [-1, 1]: cells 0.5 wide, the second from -0.5 to 0.
        let xs = [-0.5, -0.25, -0.01, 1.0, 1.5, -3.0];
        let flat: Vec<f32> = xs.iter().flat_map(|&x| [x, 0.0, 0.0]).collect();
        let points = Tensor::<3>::from_data(TensorData::new(flat, [1, xs.len(), 3]), &device);
        let got = cell_offsets(&points, 4)
            .into_data()
            .try_to_vec::<f32>()
            .unwrap();
        let along_x: Vec<f32> = got.chunks(3).map(|p| p[0]).collect();
        let want = [-1.0, 0.0, 0.96, 1.0, 1.0, -1.0];
        for (g, w) in along_x.iter().zip(want) {
            assert!((g - w).abs() < 1e-5, "{along_x:?} against {want:?}");
        }
        // y = 0 is the lower face of cell 2.
        assert!(got.chunks(3).all(|p| (p[1] + 1.0).abs() < 1e-6));
    }
}
