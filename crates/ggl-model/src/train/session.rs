//! What the VAE and prior training loops share: opening a run folder (fresh or resumed), and
//! the step loop with its loss log, checkpoints and progress reports.

use std::path::Path;
use std::time::Instant;

use burn::module::Module;
use burn::optim::{GradientsAccumulator, GradientsParams, ModuleOptimizer};
use burn::tensor::Tensor;
use rayon::prelude::*;
use serde::Serialize;
use serde::de::DeserializeOwned;

use crate::run::{Weights, read_config, save_run};
use crate::train::checkpoint::{self, Checkpoint, CheckpointState};
use crate::train::log::LossLog;
use crate::train::schedule::LrSchedule;
use crate::train::{StepReport, TrainSummary};
use crate::{ModelError, Result};

/// The architecture and training configs of a run, and its checkpoint when resumed.
///
/// Resuming reads both configs from the folder and takes only the step count from `train`
/// (through `set_steps`), so a run can be extended; a fresh start refuses a folder that
/// already holds a run.
pub(crate) fn open_run<C, T>(
    out: &Path,
    resume: bool,
    config: &C,
    train: &T,
    set_steps: impl FnOnce(&mut T, &T),
) -> Result<(C, T, Option<Checkpoint>)>
where
    C: DeserializeOwned + Clone,
    T: DeserializeOwned + Clone,
{
    if resume {
        let ckpt = checkpoint::load(out)?.ok_or_else(|| {
            ModelError::RunFolder(format!("{}: no checkpoint to resume from", out.display()))
        })?;
        let c: C = read_config(&out.join("config.json"))?;
        let mut t: T = read_config(&out.join("train.json"))?;
        set_steps(&mut t, train);
        Ok((c, t, Some(ckpt)))
    } else {
        if checkpoint::load(out)?.is_some() {
            return Err(ModelError::RunFolder(format!(
                "{}: already holds a training run; pass --resume to continue it or choose another folder",
                out.display()
            )));
        }
        Ok((config.clone(), train.clone(), None))
    }
}

/// The fixed settings of a step loop.
pub(crate) struct LoopSettings<'a, C> {
    /// The run folder.
    pub out: &'a Path,
    /// The architecture config saved next to the weights.
    pub config: &'a C,
    /// Title of the loss plot.
    pub title: &'a str,
    /// Log columns: `loss`, the loss parts, `seconds`.
    pub columns: &'a [&'a str],
    /// Total steps.
    pub steps: usize,
    /// Learning rate of each step.
    pub lr: LrSchedule,
    /// Seconds between checkpoints.
    pub checkpoint_seconds: f64,
    /// Stop once this many seconds of training (over every resume of the run) are done, even before
    /// `steps`; `None`: no limit.
    pub max_seconds: Option<f64>,
}

/// One step's gradients in the model's parameters, with the values of its loss.
pub(crate) struct StepGrads {
    /// The gradients, by parameter.
    pub grads: GradientsParams,
    /// The loss.
    pub total: f64,
    /// Its parts.
    pub parts: Vec<f64>,
}

fn value(t: Tensor<1>) -> f64 {
    t.into_data()
        .try_to_vec::<f32>()
        .map(|v| v[0] as f64)
        .unwrap_or(f64::NAN)
}

/// Backpropagate one graph's loss through `model`.
pub(crate) fn single_graph<M: Module>(model: &M, total: Tensor<1>, parts: Vec<f64>) -> StepGrads {
    let grads = GradientsParams::from_grads(total.backward(), model);
    StepGrads {
        grads,
        total: value(total),
        parts,
    }
}

/// Data parallelism over the CPU's threads: `loss(model, k)` gives shard `k`'s loss and parts,
/// already weighted by the shard's share of the batch, so that the shards add up to the step's
/// loss. Each shard is differentiated on its own fork of the model (fresh autodiff leaves, the
/// same parameter ids), so the graphs stay apart; the gradients are summed in shard order, the
/// same on any number of threads. The shards must not draw from burn's device random stream.
pub(crate) fn sharded<M, F>(model: &M, shards: usize, loss: F) -> Result<StepGrads>
where
    M: Module + Send + Sync,
    F: Fn(&M, usize) -> Result<(Tensor<1>, Vec<Tensor<1>>)> + Sync,
{
    if shards <= 1 {
        // One graph on the model itself: exactly the computation of runs made before sharding.
        let (total, parts) = loss(model, 0)?;
        return Ok(single_graph(
            model,
            total,
            parts.into_iter().map(value).collect(),
        ));
    }
    let device = model
        .devices()
        .into_iter()
        .next()
        .ok_or_else(|| ModelError::InvalidSetting("the model has no parameters".into()))?;
    // Forked here, in turn: a lazily initialised parameter is drawn from the device's random
    // stream on first use, and clones share that initialisation, so the first fork fixes every
    // value in a deterministic order before the threads start.
    let forks: Vec<M> = (0..shards).map(|_| model.clone().fork(&device)).collect();
    let results: Vec<Result<StepGrads>> = forks
        .into_par_iter()
        .enumerate()
        .map(|(k, fork)| {
            let (total, parts) = loss(&fork, k)?;
            let parts = parts.into_iter().map(value).collect();
            Ok(single_graph(&fork, total, parts))
        })
        .collect();
    let mut acc = GradientsAccumulator::<M>::new();
    let (mut total, mut parts) = (0.0, Vec::new());
    for r in results {
        let r = r?;
        acc.accumulate(model, r.grads);
        total += r.total;
        if parts.is_empty() {
            parts = vec![0.0; r.parts.len()];
        }
        parts.iter_mut().zip(&r.parts).for_each(|(a, b)| *a += b);
    }
    Ok(StepGrads {
        grads: acc.grads(),
        total,
        parts,
    })
}

/// Run optimiser steps from the checkpoint (if any) to `settings.steps`. `step_grads(model,
/// step)` gives the step's gradients and loss values; the loop steps the optimiser, logs,
/// reports, and checkpoints every `checkpoint_seconds` and at the end.
pub(crate) fn run_steps<M: Weights, C: Serialize>(
    settings: &LoopSettings<'_, C>,
    mut model: M,
    mut optim: ModuleOptimizer,
    ckpt: Option<Checkpoint>,
    mut step_grads: impl FnMut(&M, usize) -> Result<StepGrads>,
    on_step: &mut dyn FnMut(&StepReport),
) -> Result<TrainSummary> {
    let s = settings;
    let (mut step, mut seconds) = (0, 0.0);
    let mut log = LossLog::new(s.columns);
    if let Some(c) = ckpt {
        model = model.with_weights(&c.model, "checkpoint")?;
        optim = optim
            .from_bytes(burn::tensor::Bytes::from_bytes_vec(c.optimizer))
            .map_err(|e| ModelError::Weights {
                what: "optimizer checkpoint".into(),
                message: e.to_string(),
            })?;
        step = c.state.step;
        seconds = c.state.seconds;
        log = LossLog::read(&s.out.join("loss.csv"), s.columns, step)?;
    }
    let save = |model: &M,
                optim: &ModuleOptimizer,
                step: usize,
                seconds: f64,
                log: &LossLog|
     -> Result<()> {
        let opt = optim
            .into_bytes()
            .map_err(|e| ModelError::Serialize(format!("cannot serialise the optimizer: {e}")))?;
        checkpoint::save(
            s.out,
            &CheckpointState { step, seconds },
            &model.to_weights()?,
            &opt,
        )?;
        save_run(s.out, s.config, model)?;
        log.write(s.out, s.title)
    };
    let part_names = &s.columns[1..s.columns.len() - 1];
    let session = Instant::now();
    let mut last_save = Instant::now();
    let start_step = step;
    while step < s.steps && s.max_seconds.is_none_or(|m| seconds < m) {
        let t0 = Instant::now();
        let StepGrads {
            grads,
            total,
            parts,
        } = step_grads(&model, step)?;
        model = optim.step(s.lr.at(step), model, grads);
        step += 1;
        let dt = t0.elapsed().as_secs_f64();
        seconds += dt;
        let mut row = vec![total];
        row.extend(&parts);
        row.push(dt);
        log.push(step, row);
        if !total.is_finite() {
            return Err(ModelError::Diverged(format!(
                "loss became {total} at step {step}; lower the learning rate"
            )));
        }
        on_step(&StepReport {
            step,
            steps: s.steps,
            loss: total,
            parts: part_names
                .iter()
                .map(|n| n.to_string())
                .zip(parts)
                .collect(),
            steps_per_second: (step - start_step) as f64
                / session.elapsed().as_secs_f64().max(1e-9),
        });
        if last_save.elapsed().as_secs_f64() >= s.checkpoint_seconds {
            save(&model, &optim, step, seconds, &log)?;
            last_save = Instant::now();
        }
    }
    save(&model, &optim, step, seconds, &log)?;
    Ok(TrainSummary {
        steps: step,
        seconds,
        final_loss: log.rows.last().map(|r| r.1[0]).unwrap_or(f64::NAN),
    })
}
