//! What the VAE and prior training loops share: opening a run folder (fresh or resumed), and
//! the step loop with its loss log, checkpoints and progress reports.

use std::path::Path;
use std::time::Instant;

use burn::module::Module;
use burn::optim::{GradientsParams, ModuleOptimizer};
use burn::tensor::Tensor;
use serde::Serialize;
use serde::de::DeserializeOwned;

use crate::run::{module_from_bytes, module_to_bytes, read_config, save_run};
use crate::train::checkpoint::{self, Checkpoint, CheckpointState};
use crate::train::log::LossLog;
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
            ModelError::Invalid(format!("{}: no checkpoint to resume from", out.display()))
        })?;
        let c: C = read_config(&out.join("config.json"))?;
        let mut t: T = read_config(&out.join("train.json"))?;
        set_steps(&mut t, train);
        Ok((c, t, Some(ckpt)))
    } else {
        if checkpoint::load(out)?.is_some() {
            return Err(ModelError::Invalid(format!(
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
    /// Learning rate.
    pub lr: f64,
    /// Seconds between checkpoints.
    pub checkpoint_seconds: f64,
}

/// Run optimiser steps from the checkpoint (if any) to `settings.steps`. `loss(model, step)`
/// gives the step's loss and the values of its parts; the loop backpropagates, steps the
/// optimiser, logs, reports, and checkpoints every `checkpoint_seconds` and at the end.
pub(crate) fn run_steps<M: Module, C: Serialize>(
    settings: &LoopSettings<'_, C>,
    mut model: M,
    mut optim: ModuleOptimizer,
    ckpt: Option<Checkpoint>,
    mut loss: impl FnMut(&M, usize) -> Result<(Tensor<1>, Vec<f64>)>,
    on_step: &mut dyn FnMut(&StepReport),
) -> Result<TrainSummary> {
    let s = settings;
    let (mut step, mut seconds) = (0, 0.0);
    let mut log = LossLog::new(s.columns);
    if let Some(c) = ckpt {
        model = module_from_bytes(model, &c.model, "checkpoint")?;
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
            .map_err(|e| ModelError::Invalid(format!("cannot serialise the optimizer: {e}")))?;
        checkpoint::save(
            s.out,
            &CheckpointState { step, seconds },
            &module_to_bytes(model)?,
            &opt,
        )?;
        save_run(s.out, s.config, model)?;
        log.write(s.out, s.title)
    };
    let part_names = &s.columns[1..s.columns.len() - 1];
    let session = Instant::now();
    let mut last_save = Instant::now();
    let start_step = step;
    while step < s.steps {
        let t0 = Instant::now();
        let (total_t, parts) = loss(&model, step)?;
        let grads = GradientsParams::from_grads(total_t.backward(), &model);
        let total = total_t
            .into_data()
            .try_to_vec::<f32>()
            .map(|v| v[0] as f64)
            .unwrap_or(f64::NAN);
        model = optim.step(s.lr, model, grads);
        step += 1;
        let dt = t0.elapsed().as_secs_f64();
        seconds += dt;
        let mut row = vec![total];
        row.extend(&parts);
        row.push(dt);
        log.push(step, row);
        if !total.is_finite() {
            return Err(ModelError::Invalid(format!(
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
