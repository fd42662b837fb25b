//! Widening a trained grid VAE: a model with more channels in its encoder (`width`), feature
//! grid (`grid.features`) or read-out MLP (`grid.hidden`) that starts as the same function.
//!
//! Each layer of the wider model keeps its fresh initialisation, with the trained layer's
//! weights written over the channels the two share and every weight that reads one of the new
//! input channels set to zero. New channels then compute something (their own inputs are
//! random) but nothing reads them yet: the signed distances, the posterior and its latent
//! size are the trained model's, and training grows the new channels from there (their
//! outgoing weights get gradients at once). `ggl train vae` does this when a config's `init`
//! folder holds a narrower grid model of the same latent (`cells`, `channels`) and Fourier
//! features (`frequencies`).

use burn::module::Param;
use burn::nn::Linear;
use burn::nn::conv::{Conv3d, ConvTranspose3d};
use burn::tensor::{Tensor, TensorData};

use crate::vae::grid::GridVae;
use crate::vae::{VaeArchitecture, VaeConfig};
use crate::{ModelError, Result};

/// Check that a model of `trained`'s config can be widened into one of `wider`'s: both grid
/// models of the same latent and frequencies, no size smaller, the finer grid kept if there
/// was one.
pub fn check_widening(trained: &VaeConfig, wider: &VaeConfig) -> Result<()> {
    let (t, w) = (&trained.grid, &wider.grid);
    let problem = if trained.architecture != VaeArchitecture::Grid
        || wider.architecture != VaeArchitecture::Grid
    {
        Some("only grid models can be widened".to_string())
    } else if t.cells != w.cells || trained.channels != wider.channels {
        Some(format!(
            "the latent differs ({0}^3 cells of {1} channels against {2}^3 of {3})",
            t.cells, trained.channels, w.cells, wider.channels
        ))
    } else if trained.frequencies != wider.frequencies {
        Some(format!(
            "the Fourier frequencies differ ({} against {})",
            trained.frequencies, wider.frequencies
        ))
    } else if trained.width > wider.width || t.features > w.features || t.hidden > w.hidden {
        Some(format!(
            "a size shrinks (width {} → {}, features {} → {}, hidden {} → {})",
            trained.width, wider.width, t.features, w.features, t.hidden, w.hidden
        ))
    } else if t.local_frequencies > 0 && t.local_frequencies != w.local_frequencies {
        Some(format!(
            "the in-cell frequencies differ ({} against {})",
            t.local_frequencies, w.local_frequencies
        ))
    } else if t.fine_features > w.fine_features {
        Some(format!(
            "the finer grid shrinks ({} → {} channels)",
            t.fine_features, w.fine_features
        ))
    } else {
        None
    };
    match problem {
        Some(p) => Err(ModelError::InvalidSetting(format!(
            "the initial model cannot be widened into this config: {p}"
        ))),
        None => Ok(()),
    }
}

/// `fresh` (a model of the wider config) with `trained`'s weights written into it as the
/// module docs say. The configs must pass [`check_widening`].
pub(crate) fn widen(fresh: GridVae, trained: &GridVae) -> GridVae {
    let f_new = fresh.query_embed.linear().weight.dims()[1];
    let f_old = trained.query_embed.linear().weight.dims()[1];
    // The read-out's input is the feature grid's channels, then the query's.
    let readout_input = move |i: usize| match i {
        i if i < f_old => Some(i),
        i if (f_new..f_new + f_old).contains(&i) => Some(i - f_new + f_old),
        _ => None,
    };
    let point_embed = linear(
        fresh.point_embed.linear().clone(),
        trained.point_embed.linear(),
        prefix,
    );
    let query_embed = linear(
        fresh.query_embed.linear().clone(),
        trained.query_embed.linear(),
        prefix,
    );
    let [m0, m1] = fresh.mlp;
    let [p0, p1] = fresh.point_mlp;
    let [c0, c1] = fresh.encoder_convs;
    GridVae {
        point_embed: fresh.point_embed.with_linear(point_embed),
        // In-cell features the trained model lacks start at zero, as fresh ones do.
        local_embed: match (fresh.local_embed, &trained.local_embed) {
            (Some(f), Some(t)) => {
                let l = linear(f.linear().clone(), t.linear(), prefix);
                Some(f.with_linear(l))
            }
            (f, _) => f,
        },
        point_mlp: [
            linear(p0, &trained.point_mlp[0], prefix),
            linear(p1, &trained.point_mlp[1], prefix),
        ],
        encoder_convs: [
            conv(c0, &trained.encoder_convs[0]),
            conv(c1, &trained.encoder_convs[1]),
        ],
        to_mean: conv(fresh.to_mean, &trained.to_mean),
        to_log_var: conv(fresh.to_log_var, &trained.to_log_var),
        from_latent: conv(fresh.from_latent, &trained.from_latent),
        upsample: conv_transpose(fresh.upsample, &trained.upsample),
        feature_conv: conv(fresh.feature_conv, &trained.feature_conv),
        // A finer grid the trained model lacks keeps its fresh layers: its projection
        // starts at zero, so it adds nothing yet.
        fine_upsample: match (fresh.fine_upsample, &trained.fine_upsample) {
            (Some(f), Some(t)) => Some(conv_transpose(f, t)),
            (f, _) => f,
        },
        fine_conv: match (fresh.fine_conv, &trained.fine_conv) {
            (Some(f), Some(t)) => Some(conv(f, t)),
            (f, _) => f,
        },
        fine_proj: match (fresh.fine_proj, &trained.fine_proj) {
            (Some(f), Some(t)) => Some(linear(f, t, prefix)),
            (f, _) => f,
        },
        query_embed: fresh.query_embed.with_linear(query_embed),
        mlp: [
            linear(m0, &trained.mlp[0], readout_input),
            linear(m1, &trained.mlp[1], prefix),
        ],
        to_sdf: linear(fresh.to_sdf, &trained.to_sdf, prefix),
        ..fresh
    }
}

/// The input map of a layer whose trained inputs are the first of the wider one's (an index
/// past the trained layer's inputs is a new channel).
fn prefix(i: usize) -> Option<usize> {
    Some(i)
}

/// A weight of shape `dims`, flat in row-major order, with `old` (shape `old_dims`) written
/// in: along `input_axis` the wider index `i` reads `input(i)` of the trained layer (`None`:
/// a new input channel, weight zero); along the other axes the trained layer's indices are
/// the first ones, and the rest keep `fresh`'s values.
fn embed(
    fresh: Vec<f32>,
    dims: &[usize],
    old: &[f32],
    old_dims: &[usize],
    input_axis: Option<usize>,
    input: impl Fn(usize) -> Option<usize>,
) -> Vec<f32> {
    let mut out = fresh;
    let mut index = vec![0usize; dims.len()];
    for value in out.iter_mut() {
        let mut old_flat = Some(0usize);
        let mut zero = false;
        for (axis, (&i, &n_old)) in index.iter().zip(old_dims).enumerate() {
            let mapped = if Some(axis) == input_axis {
                let m = input(i).filter(|&m| m < n_old);
                zero |= m.is_none();
                m
            } else {
                (i < n_old).then_some(i)
            };
            old_flat = match (old_flat, mapped) {
                (Some(f), Some(m)) => Some(f * n_old + m),
                _ => None,
            };
        }
        if zero {
            *value = 0.0;
        } else if let Some(f) = old_flat {
            *value = old[f];
        }
        // The next index in row-major order.
        for axis in (0..dims.len()).rev() {
            index[axis] += 1;
            if index[axis] < dims[axis] {
                break;
            }
            index[axis] = 0;
        }
    }
    out
}

/// `fresh`'s parameter with `old`'s written in ([`embed`]); through plain data, so the
/// result is a fresh parameter on an autodiff device too.
fn embed_param<const D: usize>(
    fresh: &Param<Tensor<D>>,
    old: &Param<Tensor<D>>,
    input_axis: Option<usize>,
    input: impl Fn(usize) -> Option<usize>,
) -> Param<Tensor<D>> {
    let fresh = fresh.val();
    let device = fresh.device();
    let dims = fresh.dims();
    let old = old.val();
    let old_dims = old.dims();
    let values = embed(
        values_of(fresh),
        &dims,
        &values_of(old),
        &old_dims,
        input_axis,
        input,
    );
    Param::from_tensor(Tensor::from_data(TensorData::new(values, dims), &device))
}

fn values_of<const D: usize>(t: Tensor<D>) -> Vec<f32> {
    t.into_data()
        .convert::<f32>()
        .try_into_vec::<f32>()
        .expect("a float tensor's values")
}

fn bias(
    fresh: &Option<Param<Tensor<1>>>,
    old: &Option<Param<Tensor<1>>>,
) -> Option<Param<Tensor<1>>> {
    match (fresh, old) {
        (Some(f), Some(o)) => Some(embed_param(f, o, None, prefix)),
        (f, _) => f.clone(),
    }
}

/// A linear layer (weight `[in, out]`) with `old` written in, inputs mapped by `input`.
fn linear(fresh: Linear, old: &Linear, input: impl Fn(usize) -> Option<usize>) -> Linear {
    Linear {
        weight: embed_param(&fresh.weight, &old.weight, Some(0), input),
        bias: bias(&fresh.bias, &old.bias),
    }
}

/// A convolution (weight `[out, in, k, k, k]`) with `old` written in.
fn conv(fresh: Conv3d, old: &Conv3d) -> Conv3d {
    Conv3d {
        weight: embed_param(&fresh.weight, &old.weight, Some(1), prefix),
        bias: bias(&fresh.bias, &old.bias),
        ..fresh
    }
}

/// A transposed convolution (weight `[in, out, k, k, k]`) with `old` written in.
fn conv_transpose(fresh: ConvTranspose3d, old: &ConvTranspose3d) -> ConvTranspose3d {
    ConvTranspose3d {
        weight: embed_param(&fresh.weight, &old.weight, Some(0), prefix),
        bias: bias(&fresh.bias, &old.bias),
        ..fresh
    }
}
