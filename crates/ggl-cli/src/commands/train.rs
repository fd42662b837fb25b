use std::path::Path;
use std::process::ExitCode;

use anyhow::Context;
use ggl_core::io::write_json_atomically;
use ggl_model::denoiser::DenoiserConfig;
use ggl_model::device::autodiff_device;
use ggl_model::train::{
    SigmaLossConfig, StepReport, TrainPriorConfig, TrainVaeConfig, prior_sigma_losses, train_prior,
    train_vae,
};
use ggl_model::vae::VaeConfig;
use indicatif::{ProgressBar, ProgressStyle};
use serde::Deserialize;
use serde::de::DeserializeOwned;

use crate::cli::{TrainPriorArgs, TrainVaeArgs};

/// A `--config` file: both sections optional.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ConfigFile<M, T> {
    #[serde(default)]
    model: Option<M>,
    #[serde(default)]
    train: Option<T>,
}

fn read<M: DeserializeOwned + Default, T: DeserializeOwned + Default>(
    path: Option<&Path>,
) -> anyhow::Result<(M, T)> {
    let Some(path) = path else {
        return Ok((M::default(), T::default()));
    };
    let text = std::fs::read_to_string(path).with_context(|| format!("{}", path.display()))?;
    let c: ConfigFile<M, T> = serde_json::from_str(&text)
        .with_context(|| format!("{}: invalid config", path.display()))?;
    Ok((c.model.unwrap_or_default(), c.train.unwrap_or_default()))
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

pub fn vae(args: &TrainVaeArgs) -> anyhow::Result<ExitCode> {
    let (model, mut train): (VaeConfig, TrainVaeConfig) = read(args.config.as_deref())?;
    if let Some(s) = args.steps {
        train.steps = s;
    }
    if let Some(b) = args.batch {
        train.batch = b;
    }
    if let Some(s) = args.shards {
        if s == 0 {
            anyhow::bail!("--shards must be at least 1");
        }
        train.shards = s;
    }
    let pb = bar(train.steps);
    let summary = train_vae(
        &args.data,
        &args.out,
        &model,
        &train,
        args.resume,
        &autodiff_device(),
        &mut report(&pb),
    )?;
    pb.finish_and_clear();
    println!(
        "trained the VAE for {} steps ({:.0} s of training); final loss {:.4}; run folder {}",
        summary.steps,
        summary.seconds,
        summary.final_loss,
        args.out.display()
    );
    Ok(ExitCode::SUCCESS)
}

pub fn prior(args: &TrainPriorArgs) -> anyhow::Result<ExitCode> {
    let (model, mut train): (DenoiserConfig, TrainPriorConfig) = read(args.config.as_deref())?;
    if let Some(s) = args.steps {
        train.steps = s;
    }
    if let Some(b) = args.batch {
        train.batch = b;
    }
    let pb = bar(train.steps);
    let summary = train_prior(
        &args.vae,
        &args.data,
        &args.out,
        &model,
        &train,
        args.resume,
        &autodiff_device(),
        &mut report(&pb),
    )?;
    pb.finish_and_clear();
    println!(
        "trained the prior for {} steps ({:.0} s of training); final loss {:.4}; run folder {}",
        summary.steps,
        summary.seconds,
        summary.final_loss,
        args.out.display()
    );
    if let Some(held_out) = &args.held_out {
        sigma_losses(args, held_out, train.input_points)?;
    }
    Ok(ExitCode::SUCCESS)
}

/// The loss per noise level on the held-out and the training shapes, into OUT/sigma_loss.json.
fn sigma_losses(args: &TrainPriorArgs, held_out: &Path, input_points: usize) -> anyhow::Result<()> {
    let config = SigmaLossConfig {
        sigmas: args.sigmas.clone(),
        input_points,
        ..Default::default()
    };
    let device = autodiff_device();
    let measure = |data: &Path| prior_sigma_losses(&args.vae, &args.out, data, &config, &device);
    let held = measure(held_out)?;
    let train = measure(&args.data)?;
    println!("sigma     held-out loss   training loss   held-out eps MSE (untrained)");
    for (h, t) in held.iter().zip(&train) {
        println!(
            "{:<8}  {:>13.4}   {:>13.4}   {:.4} ({:.4})",
            h.sigma, h.weighted, t.weighted, h.eps_mse, h.untrained_eps_mse
        );
    }
    let report = serde_json::json!({
        "held_out": held_out,
        "data": args.data,
        "config": config,
        "held_out_losses": held,
        "training_losses": train,
    });
    write_json_atomically(&args.out.join("sigma_loss.json"), &report)?;
    Ok(())
}
