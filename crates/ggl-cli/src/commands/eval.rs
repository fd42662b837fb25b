use std::io::Write;
use std::process::ExitCode;

use ggl_core::io::{read_shape, write_json_atomically};
use ggl_core::metrics::{MetricsConfig, chamfer, sample_for_metrics};
use ggl_core::rng::derive_seed;
use serde_json::json;

use crate::cli::EvalArgs;

pub fn run(args: &EvalArgs) -> anyhow::Result<ExitCode> {
    if args.samples == 0 {
        anyhow::bail!("--samples must be at least 1");
    }
    if args.fscore_threshold.is_nan() || args.fscore_threshold <= 0.0 {
        anyhow::bail!("--fscore-threshold must be positive");
    }
    let pred = read_shape(&args.pred)?;
    let gt = read_shape(&args.gt)?;
    let config = MetricsConfig {
        samples: args.samples,
        seed: args.seed,
        fscore_threshold: args.fscore_threshold,
    };
    // Sample each side separately so that an error names the file it comes from.
    let p = sample_for_metrics(&pred, config.samples, derive_seed(config.seed, "pred"))
        .map_err(|e| e.in_file(&args.pred))?;
    let g = sample_for_metrics(&gt, config.samples, derive_seed(config.seed, "gt"))
        .map_err(|e| e.in_file(&args.gt))?;
    let m = chamfer(&p, &g, config.fscore_threshold)?;
    let ca = m
        .ca_deg
        .map_or("n/a (no normals)".to_string(), |a| format!("{a:.3}"));
    let mut out = std::io::stdout().lock();
    writeln!(out, "CD x100   {:.4}", m.cd_x100)?;
    writeln!(out, "CA deg    {ca}")?;
    writeln!(out, "F@{:<6}  {:.4}", args.fscore_threshold, m.fscore)?;
    if let Some(path) = &args.json {
        let report = json!({
            "cd_x100": m.cd_x100,
            "ca_deg": m.ca_deg,
            "fscore": m.fscore,
            // Through its shortest decimal form, so 0.02 stays 0.02 in f64.
            "fscore_threshold": args.fscore_threshold.to_string().parse::<f64>()?,
            "precision": m.precision,
            "recall": m.recall,
            "cd_squared": m.cd_squared,
            "hausdorff": m.hausdorff,
            "samples": args.samples,
            "seed": args.seed,
            "pred": args.pred,
            "gt": args.gt,
        });
        write_json_atomically(path, &report)?;
    }
    Ok(ExitCode::SUCCESS)
}
