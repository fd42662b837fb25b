use std::path::Path;
use std::process::ExitCode;

use anyhow::Context;
use ggl_core::io::write_json_atomically;
use ggl_model::denoiser::DenoiserConfig;
use ggl_model::device::autodiff_device;
use ggl_model::train::{
    SigmaLossConfig, StepReport, TrainPriorConfig, TrainSummary, TrainVaeConfig,
    prior_sigma_losses, train_prior, train_vae,
};
use ggl_model::vae::VaeConfig;
use indicatif::{ProgressBar, ProgressStyle};
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

use crate::cli::{TrainPriorArgs, TrainRunArgs, TrainVaeArgs};
use crate::output::say;

/// A `--config` file: both sections optional, each naming only what differs from the
/// defaults.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ConfigFile {
    #[serde(default)]
    model: Option<serde_json::Value>,
    #[serde(default)]
    train: Option<serde_json::Value>,
}

/// `section` laid over the defaults of `T`: a field the file leaves out takes the default of a
/// new run (for the prior's `noise_scale`, 1; a model folder's config without it is an older
/// model, and loads with that model's factor instead).
fn over_defaults<T: DeserializeOwned + Default + Serialize>(
    section: Option<serde_json::Value>,
    path: &Path,
    name: &str,
) -> anyhow::Result<T> {
    let Some(section) = section else {
        return Ok(T::default());
    };
    let serde_json::Value::Object(fields) = section else {
        anyhow::bail!(
            "{}: invalid config: \"{name}\" must be an object",
            path.display()
        );
    };
    let mut merged = serde_json::to_value(T::default()).expect("serialisable");
    let object = merged.as_object_mut().expect("a config is an object");
    // Unknown names stay in, for the struct's parser to refuse.
    object.extend(fields);
    serde_json::from_value(merged)
        .with_context(|| format!("{}: invalid config (\"{name}\")", path.display()))
}

fn read<M, T>(path: Option<&Path>) -> anyhow::Result<(M, T)>
where
    M: DeserializeOwned + Default + Serialize,
    T: DeserializeOwned + Default + Serialize,
{
    let Some(path) = path else {
        return Ok((M::default(), T::default()));
    };
    let text = std::fs::read_to_string(path).with_context(|| format!("{}", path.display()))?;
    let c: ConfigFile = serde_json::from_str(&text)
        .with_context(|| format!("{}: invalid config", path.display()))?;
    Ok((
        over_defaults(c.model, path, "model")?,
        over_defaults(c.train, path, "train")?,
    ))
}

fn bar(steps: usize) -> ProgressBar {
    let pb = ProgressBar::new(steps as u64);
    pb.set_style(
        ProgressStyle::with_template("{msg} [{bar:30}] {pos}/{len} {elapsed_precise} (eta {eta})")
            .expect("valid template")
            .progress_chars("=> "),
    );
    pb
}

fn report(pb: &ProgressBar) -> impl FnMut(&StepReport) + '_ {
    move |r: &StepReport| {
        pb.set_length(r.steps as u64);
        pb.set_position(r.step as u64);
        pb.set_message(format!(
            "loss {:.4} | {:.2} steps/s",
            r.loss, r.steps_per_second
        ));
    }
}

/// The config of `run`'s `--config` with its `--steps` and `--batch` applied.
fn configs<M, T>(
    run: &TrainRunArgs,
    steps_batch: impl Fn(&mut T) -> (&mut usize, &mut usize),
) -> anyhow::Result<(M, T)>
where
    M: DeserializeOwned + Default + Serialize,
    T: DeserializeOwned + Default + Serialize,
{
    let (model, mut train): (M, T) = read(run.config.as_deref())?;
    let (steps, batch) = steps_batch(&mut train);
    if let Some(s) = run.steps {
        *steps = s;
    }
    if let Some(b) = run.batch {
        *batch = b;
    }
    Ok((model, train))
}

/// Train with a progress bar, then say what was trained.
fn with_progress(
    what: &str,
    run: &TrainRunArgs,
    steps: usize,
    train: impl FnOnce(&mut dyn FnMut(&StepReport)) -> ggl_model::Result<TrainSummary>,
) -> anyhow::Result<()> {
    let pb = bar(steps);
    let summary = train(&mut report(&pb))?;
    pb.finish_and_clear();
    say!(
        "trained {what} for {} steps ({:.0} s of training); final loss {:.4}; run folder {}",
        summary.steps,
        summary.seconds,
        summary.final_loss,
        run.out.display()
    );
    Ok(())
}

pub fn vae(args: &TrainVaeArgs) -> anyhow::Result<ExitCode> {
    let run = &args.run;
    let (model, mut train): (VaeConfig, TrainVaeConfig) =
        configs(run, |t: &mut TrainVaeConfig| (&mut t.steps, &mut t.batch))?;
    if let Some(s) = args.shards {
        if s == 0 {
            anyhow::bail!("--shards must be at least 1");
        }
        train.shards = s;
    }
    if let Some(dir) = &args.init {
        train.init = Some(dir.clone());
    }
    if args.freeze_encoder {
        train.freeze_encoder = true;
    }
    let dev = autodiff_device();
    with_progress("the VAE", run, train.steps, |on| {
        train_vae(&run.data, &run.out, &model, &train, run.resume, &dev, on)
    })?;
    Ok(ExitCode::SUCCESS)
}

pub fn prior(args: &TrainPriorArgs) -> anyhow::Result<ExitCode> {
    let run = &args.run;
    let (model, train): (DenoiserConfig, TrainPriorConfig) =
        configs(run, |t: &mut TrainPriorConfig| (&mut t.steps, &mut t.batch))?;
    let (vae, dev) = (&args.vae, autodiff_device());
    with_progress("the prior", run, train.steps, |on| {
        train_prior(
            vae, &run.data, &run.out, &model, &train, run.resume, &dev, on,
        )
    })?;
    if let Some(held_out) = &args.held_out {
        sigma_losses(args, held_out, &train)?;
    }
    Ok(ExitCode::SUCCESS)
}

/// The loss per noise level on the held-out and the training shapes, into OUT/sigma_loss.json.
/// Measured on latents of the kind the prior trains on (posterior samples or means).
fn sigma_losses(
    args: &TrainPriorArgs,
    held_out: &Path,
    train: &TrainPriorConfig,
) -> anyhow::Result<()> {
    let config = SigmaLossConfig {
        sigmas: args.sigmas.clone(),
        input_points: train.input_points,
        posterior_means: train.posterior_means,
        ..Default::default()
    };
    let device = autodiff_device();
    let measure =
        |data: &Path| prior_sigma_losses(&args.vae, &args.run.out, data, &config, &device);
    let held = measure(held_out)?;
    let train = measure(&args.run.data)?;
    say!("sigma     held-out loss   training loss   held-out eps MSE (untrained)");
    for (h, t) in held.iter().zip(&train) {
        say!(
            "{:<8}  {:>13.4}   {:>13.4}   {:.4} ({:.4})",
            h.sigma,
            h.weighted,
            t.weighted,
            h.eps_mse,
            h.untrained_eps_mse
        );
    }
    let report = serde_json::json!({
        "held_out": held_out,
        "data": args.run.data,
        "config": config,
        "held_out_losses": held,
        "training_losses": train,
    });
    write_json_atomically(&args.run.out.join("sigma_loss.json"), &report)?;
    Ok(())
}
