//! Training the VAE: `ggl train vae`.

use std::path::{Path, PathBuf};

use burn::optim::AdamWConfig;
use burn::tensor::{Device, Tensor, TensorData};
use ggl_core::rng::{derive_seed, seeded};
use rand::RngExt;
use rand_distr::{Distribution, StandardNormal};
use serde::{Deserialize, Serialize};

use crate::run::{CONFIG_FILE, WEIGHTS_FILE, load_run, read_config, write_config};
use crate::train::data::{BatchConfig, ShapeSet, draw_shape_batch};
use crate::train::normal_term::normal_term;
use crate::train::session::{LoopSettings, open_run, run_steps, sharded};
use crate::train::{LrDecay, LrSchedule, StepReport, TrainSummary};
use crate::vae::{Vae, VaeConfig, check_widening};
use crate::{ModelError, Result};

/// How the VAE is trained. The loss is docs/REFERENCE.md's:
/// `L1(volume) + near_weight * L1(near) + surface_weight * mean|f(surface)| +
/// eikonal_weight * eikonal + kl_weight * KL`, plus `normal_weight * mean‖∇f(surface) − n‖`
/// when `normal_weight` is set.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TrainVaeConfig {
    /// Optimiser steps. Default 2000.
    pub steps: usize,
    /// Shapes per step. Default 8.
    pub batch: usize,
    /// AdamW learning rate (reference 5e-5 at a far larger batch), the peak of the schedule.
    /// Default 3e-4.
    pub lr: f64,
    /// Steps of linear warm-up to `lr`. Default 0.
    pub warmup_steps: usize,
    /// What the rate does after the warm-up. Default constant.
    pub lr_decay: LrDecay,
    /// Where a cosine decay ends at the last step, as a fraction of `lr`. Default 0.1.
    pub final_lr_fraction: f64,
    /// AdamW betas (reference 0.3, 0.9). Default (0.9, 0.99).
    pub betas: (f32, f32),
    /// AdamW weight decay. Default 1e-4.
    pub weight_decay: f32,
    /// Weight of the near-surface L1 term (reference 10).
    pub near_weight: f32,
    /// Weight of the surface term (reference 1).
    pub surface_weight: f32,
    /// Weight of the eikonal term (reference 1e-3).
    pub eikonal_weight: f32,
    /// Weight of the KL term (reference 1e-3).
    pub kl_weight: f32,
    /// Weight of the normal term: the mean of `‖∇f(x) − n(x)‖` over the first
    /// `data.normal_points` surface points of each shape, `n` the surface's outward normal
    /// there (IGR's normal term). It asks the field to turn at the surface as the shape does,
    /// so a thin part's two faces, whose normals point apart, pull the field below zero between
    /// them. Default 0 (no term and no `normal` column in `loss.csv`); when set,
    /// `data.normal_points` must be positive.
    pub normal_weight: f32,
    /// Seed of initialisation and of every batch.
    pub seed: u64,
    /// Seconds between checkpoints. Default 120.
    pub checkpoint_seconds: f64,
    /// A budget of training seconds (over every resume of the run): training stops at the first
    /// step past it, even before `steps` (for comparing models at equal time; the step count
    /// then depends on the machine). Default none.
    pub max_seconds: Option<f64>,
    /// How batches are drawn.
    pub data: BatchConfig,
    /// Shards of each batch differentiated at the same time on the CPU's threads (data
    /// parallelism; their gradients add up to the batch's). Default 2; a config file that does
    /// not name it gets 1, the single graph that runs made before this option used, so that
    /// they reproduce.
    #[serde(default = "one_shard")]
    pub shards: usize,
    /// A VAE folder (`model.bpk` and `config.json`, as `ggl train vae` writes) whose weights
    /// start the run instead of a fresh initialisation, for parameters the two models share;
    /// parameters it lacks (a finer feature grid added to a grid model) keep their fresh
    /// values. A narrower grid model (smaller `width`, `grid.features` or `grid.hidden`, the
    /// same latent) is widened into this one: the run starts from the same function, the new
    /// channels unread at first (`ggl_model::vae::check_widening`). Ignored on resume.
    /// Default none.
    pub init: Option<PathBuf>,
    /// Train the decoder alone: the encoder's parameters get no gradient and stay as they
    /// start ([`Vae::with_encoder_frozen`]), so every shape's latent stays what it was and a
    /// prior trained on the starting model's latents stays valid. Meant with `init`, to
    /// fine-tune a trained model's decoder (say to another `grid.interpolation`). The KL
    /// term then has no parameter to act on. Default false.
    pub freeze_encoder: bool,
}

fn one_shard() -> usize {
    1
}

impl Default for TrainVaeConfig {
    fn default() -> Self {
        TrainVaeConfig {
            steps: 2000,
            batch: 8,
            lr: 3e-4,
            warmup_steps: 0,
            lr_decay: LrDecay::Constant,
            final_lr_fraction: 0.1,
            betas: (0.9, 0.99),
            weight_decay: 1e-4,
            near_weight: 10.0,
            surface_weight: 1.0,
            eikonal_weight: 1e-3,
            kl_weight: 1e-3,
            normal_weight: 0.0,
            seed: 0,
            checkpoint_seconds: 120.0,
            max_seconds: None,
            data: BatchConfig::default(),
            shards: 2,
            init: None,
            freeze_encoder: false,
        }
    }
}

/// Whether the `init` folder's model is narrower than `vc` (then it is widened into the
/// run's model rather than loaded): its config names another width, feature or hidden size.
/// A folder without a config is loaded as it is.
fn needs_widening(dir: &Path, vc: &VaeConfig) -> Result<bool> {
    let path = dir.join(CONFIG_FILE);
    if !path.is_file() {
        return Ok(false);
    }
    let c: VaeConfig = read_config(&path)?;
    Ok((c.width, c.grid.features, c.grid.hidden) != (vc.width, vc.grid.features, vc.grid.hidden))
}

const COLUMNS: [&str; 7] = [
    "loss",
    "volume_l1",
    "near_l1",
    "surface",
    "eikonal",
    "kl",
    "seconds",
];

/// The columns of `loss.csv`: [`COLUMNS`], with `normal` before `seconds` when the run has
/// the normal term (runs without it keep the columns they always had, and resume as before).
fn columns(tc: &TrainVaeConfig) -> Vec<&'static str> {
    let mut c = COLUMNS.to_vec();
    if tc.normal_weight != 0.0 {
        c.insert(c.len() - 1, "normal");
    }
    c
}

/// The pieces of one step's loss, in the order of [`columns`].
struct LossParts {
    total: Tensor<1>,
    parts: Vec<Tensor<1>>,
}

/// One step's shapes, drawn on the calling thread (every random number of the step is drawn
/// here, so shards of it can be differentiated anywhere).
struct VaeBatch {
    shapes: usize,
    input: Vec<f32>,
    queries: Vec<f32>,
    points: Vec<f32>,
    sdf: Vec<f32>,
    /// `[shapes * surface_points * 3]`
    normals: Vec<f32>,
    noise: Vec<f32>,
}

fn draw_vae_batch(
    set: &ShapeSet,
    vc: &VaeConfig,
    tc: &TrainVaeConfig,
    step: usize,
) -> Result<VaeBatch> {
    let mut rng = seeded(derive_seed(tc.seed, &format!("vae-step-{step}")));
    let b = tc.batch;
    let d = &tc.data;
    let (mut input, mut queries, mut points, mut sdf, mut normals) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for _ in 0..b {
        let s = &set.samples[rng.random_range(0..set.samples.len())];
        let sb = draw_shape_batch(s, d, vc.query_tokens(), &mut rng)?;
        input.extend(sb.input);
        queries.extend(sb.queries);
        points.extend(sb.points);
        sdf.extend(sb.sdf);
        normals.extend(sb.normals);
    }
    let noise: Vec<f32> = (0..b * vc.latent_len())
        .map(|_| StandardNormal.sample(&mut rng))
        .collect();
    Ok(VaeBatch {
        shapes: b,
        input,
        queries,
        points,
        sdf,
        normals,
        noise,
    })
}

/// The loss of shapes `range` of `batch`, weighted by their share of the batch (so that the
/// shards' losses add up to the batch's mean loss).
fn vae_loss(
    vae: &Vae,
    batch: &VaeBatch,
    range: std::ops::Range<usize>,
    vc: &VaeConfig,
    tc: &TrainVaeConfig,
    device: &Device,
) -> LossParts {
    let d = &tc.data;
    let b = range.len();
    let share = b as f32 / batch.shapes as f32;
    let nq = d.volume_points + d.near_points + d.gap_points + d.thin_points + d.surface_points;
    let rows = |v: &[f32], per: usize| v[range.start * per..range.end * per].to_vec();
    let t3 = |v: Vec<f32>, n: usize| Tensor::<3>::from_data(TensorData::new(v, [b, n, 3]), device);
    let noise = Tensor::<3>::from_data(
        TensorData::new(
            rows(&batch.noise, vc.latent_len()),
            [b, vc.tokens, vc.channels],
        ),
        device,
    );
    let posterior = vae.encode(
        t3(rows(&batch.input, d.input_points * 3), d.input_points),
        t3(
            rows(&batch.queries, vc.query_tokens() * 3),
            vc.query_tokens(),
        ),
    );
    let z = posterior.sample(noise);
    let points = t3(rows(&batch.points, nq * 3), nq);
    // The eikonal points below are some of these: the grid is needed at their cells only.
    let tokens = vae.decode_tokens_at(z, &[&points]);
    let f = vae.sdf(&tokens, points.clone());
    // The eikonal term on a subset: half from the volume points, half near the surface.
    // The near-surface term covers the gap and thin-part points drawn after the ordinary ones.
    let (v, n) = (
        d.volume_points,
        d.near_points + d.gap_points + d.thin_points,
    );
    let (ev, en) = (
        (d.eikonal_points / 2).min(v),
        (d.eikonal_points - d.eikonal_points / 2).min(d.near_points),
    );
    // The normal term's points are the first surface points; their gradients come from the
    // same pass as the eikonal points'.
    let nn = if tc.normal_weight != 0.0 {
        d.normal_points.min(d.surface_points)
    } else {
        0
    };
    let s0 = v + n;
    let mut grad_points = vec![
        points.clone().slice([0..b, 0..ev, 0..3]),
        points.clone().slice([0..b, v..v + en, 0..3]),
    ];
    if nn > 0 {
        grad_points.push(points.clone().slice([0..b, s0..s0 + nn, 0..3]));
    }
    let (_, g_all) = vae.sdf_with_gradient(&tokens, Tensor::cat(grad_points, 1));
    let ne = ev + en;
    let g = g_all.clone().slice([0..b, 0..ne, 0..3]);
    let target = Tensor::<2>::from_data(TensorData::new(rows(&batch.sdf, nq), [b, nq]), device);
    let err = (f.clone() - target).abs();
    let volume = err.clone().slice([0..b, 0..v]).mean();
    let near = err.slice([0..b, v..v + n]).mean();
    let surface = f.slice([0..b, v + n..nq]).abs().mean();
    let gn = g.powi_scalar(2).sum_dim(2).add_scalar(1e-12).sqrt();
    let eikonal = gn.sub_scalar(1.0).powi_scalar(2).mean();
    let kl = posterior.kl();
    let mut total = volume.clone()
        + near.clone().mul_scalar(tc.near_weight)
        + surface.clone().mul_scalar(tc.surface_weight)
        + eikonal.clone().mul_scalar(tc.eikonal_weight)
        + kl.clone().mul_scalar(tc.kl_weight);
    let w = |t: Tensor<1>| t.mul_scalar(share);
    let mut parts = vec![w(volume), w(near), w(surface), w(eikonal), w(kl)];
    // `train_vae` refuses a normal weight with no points to carry it, so `nn > 0` here.
    if tc.normal_weight != 0.0 {
        let sp = d.surface_points;
        let normals = Tensor::<3>::from_data(
            TensorData::new(rows(&batch.normals, sp * 3), [b, sp, 3]),
            device,
        )
        .slice([0..b, 0..nn, 0..3]);
        let normal = normal_term(g_all.slice([0..b, ne..ne + nn, 0..3]), normals);
        total = total + normal.clone().mul_scalar(tc.normal_weight);
        parts.push(w(normal));
    }
    LossParts {
        total: w(total),
        parts,
    }
}

/// Train a VAE on the prepared shapes under `data` into the run folder `out`.
///
/// Initialisation draws from burn's per-device random stream (seeded from `train.seed`), so
/// two trainings in one process at once would disturb each other's seeding; run them in turn.
///
/// With `resume`, the run continues from its last checkpoint with the configs saved in it
/// (only `steps` is taken from `train`, so a run can be extended). `device` must have autodiff.
pub fn train_vae(
    data: &Path,
    out: &Path,
    vae_config: &VaeConfig,
    train: &TrainVaeConfig,
    resume: bool,
    device: &Device,
    on_step: &mut dyn FnMut(&StepReport),
) -> Result<TrainSummary> {
    let (vc, tc, ckpt) = open_run(out, resume, vae_config, train, |t, new| t.steps = new.steps)?;
    vc.validate()?;
    if tc.batch == 0 || tc.steps == 0 {
        return Err(ModelError::InvalidSetting(
            "steps and batch must be positive".into(),
        ));
    }
    if tc.normal_weight != 0.0 && tc.data.normal_points.min(tc.data.surface_points) == 0 {
        return Err(ModelError::InvalidSetting(format!(
            "normal_weight is {} but no surface point carries the normal term (set \
             data.normal_points and data.surface_points above 0)",
            tc.normal_weight
        )));
    }
    let set = ShapeSet::load(data)?;
    let asked = [
        (
            "gap_points",
            tc.data.gap_points,
            "--gap",
            set.samples.iter().any(|s| !s.gap_points.is_empty()),
        ),
        (
            "thin_points",
            tc.data.thin_points,
            "--thin",
            set.samples.iter().any(|s| !s.thin_points.is_empty()),
        ),
    ];
    for (name, count, flag, present) in asked {
        if count > 0 && !present {
            return Err(ModelError::InvalidSetting(format!(
                "{name} is {count} but no shape under {} has such points (prepare them with \
                 `ggl data prepare {flag} N`)",
                data.display()
            )));
        }
    }
    std::fs::create_dir_all(out).map_err(|e| ModelError::Io {
        path: out.into(),
        source: e,
    })?;
    write_config(&out.join("config.json"), &vc)?;
    write_config(&out.join("train.json"), &tc)?;

    let first = match &ckpt {
        None => Some(draw_vae_batch(&set, &vc, &tc, 0)?),
        Some(_) => None,
    };
    let vae = crate::seeding::build_seeded(device, tc.seed, || {
        let vae = Vae::new(&vc, device);
        if let Some(first) = &first {
            // Parameters are drawn from the device's stream lazily, on first use. One forward
            // pass here fixes them in the forward order, the same for any number of shards
            // (and the order of runs made before sharding existed).
            let _ = vae_loss(&vae, first, 0..tc.batch.min(1), &vc, &tc, device);
        }
        vae
    });
    let vae = match (&ckpt, &tc.init) {
        (None, Some(dir)) if needs_widening(dir, &vc)? => {
            let (_, trained) = load_run(dir, device, |c: &VaeConfig, d| {
                check_widening(c, &vc)?;
                Ok(Vae::new(c, d))
            })?;
            vae.widened_from(&trained)?
        }
        (None, Some(dir)) => {
            let path = dir.join(WEIGHTS_FILE);
            let bytes = std::fs::read(&path).map_err(|e| ModelError::Io {
                path: path.clone(),
                source: e,
            })?;
            vae.with_partial_weights(&bytes, &path.display().to_string())?
        }
        _ => vae,
    };
    let optim = AdamWConfig::new()
        .with_beta_1(tc.betas.0)
        .with_beta_2(tc.betas.1)
        .with_weight_decay(tc.weight_decay)
        .init();
    let log_columns = columns(&tc);
    let settings = LoopSettings {
        out,
        config: &vc,
        title: "VAE training loss",
        columns: &log_columns,
        steps: tc.steps,
        lr: LrSchedule {
            peak: tc.lr,
            warmup: tc.warmup_steps,
            decay: tc.lr_decay,
            final_fraction: tc.final_lr_fraction,
            steps: tc.steps,
        },
        checkpoint_seconds: tc.checkpoint_seconds,
        max_seconds: tc.max_seconds,
    };
    run_steps(
        &settings,
        vae,
        optim,
        ckpt,
        |vae, step| {
            let batch = draw_vae_batch(&set, &vc, &tc, step)?;
            let shards = tc.shards.clamp(1, tc.batch);
            // The same parameters (ids and values) with the encoder's taken out of autodiff:
            // their gradients are never formed, and the optimiser steps only the others.
            let frozen;
            let vae = if tc.freeze_encoder {
                frozen = vae.clone().with_encoder_frozen();
                &frozen
            } else {
                vae
            };
            sharded(vae, shards, |vae, k| {
                let range = tc.batch * k / shards..tc.batch * (k + 1) / shards;
                let l = vae_loss(vae, &batch, range, &vc, &tc, device);
                Ok((l.total, l.parts))
            })
        },
        on_step,
    )
}
