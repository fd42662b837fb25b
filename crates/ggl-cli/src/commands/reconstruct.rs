use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use ggl_core::io::{
    read_point_cloud, write_bytes_atomically, write_mesh, write_mesh_ply_with_quality,
};
use ggl_core::render::{Drawable, Panel, RenderConfig, render_panels};
use ggl_core::sampler::{
    DapsConfig, DpsConfig, GgLangevinConfig, IgrConfig, MapConfig, SigmaSchedule,
};
use ggl_model::device::autodiff_device;
use ggl_model::reconstruct::{
    InputFrame, ReconstructConfig, Sampler, input_frame, load_model, reconstruct, vertex_spread,
};
use indicatif::{ProgressBar, ProgressStyle};
use serde_json::json;

use crate::cli::ReconstructArgs;

/// The paper's settings for the schedule, with the user's overrides.
fn config(args: &ReconstructArgs) -> anyhow::Result<ReconstructConfig> {
    let cosine = args.schedule == "cosine";
    let base = if cosine {
        GgLangevinConfig::incomplete()
    } else {
        GgLangevinConfig::sparse()
    };
    let steps = args.steps.unwrap_or(base.steps);
    if steps == 0 {
        anyhow::bail!("--steps must be at least 1");
    }
    let lr = args.lr.unwrap_or(base.lr);
    let lambda = args.lambda.unwrap_or(if cosine { 0.01 } else { 0.1 });
    for (name, v) in [("--lr", lr), ("--lambda", lambda), ("--mu", args.mu)] {
        if !(v >= 0.0 && v.is_finite()) {
            anyhow::bail!("{name} must be a non-negative number");
        }
    }
    let schedule = if cosine {
        // Keep the paper's proportion: decay over 4/5 of the steps, then hold.
        SigmaSchedule::Cosine {
            start: args.sigma.unwrap_or(0.2),
            end: 0.02,
            length: steps * 4 / 5,
        }
    } else {
        SigmaSchedule::Constant {
            sigma: args.sigma.unwrap_or(0.05),
        }
    };
    if let Some(s) = args.sigma {
        if !(s > 0.0 && s.is_finite()) {
            anyhow::bail!("--sigma must be positive");
        }
    }
    let sampler = match args.sampler.as_str() {
        "gg-langevin" => Sampler::GgLangevin(GgLangevinConfig {
            steps,
            schedule,
            lr,
            ..base
        }),
        "map" => Sampler::Map(MapConfig {
            steps,
            lr,
            xi: 1e-3,
        }),
        "dps" => Sampler::Dps(DpsConfig {
            steps: args.steps.unwrap_or(500),
            lr: args.lr.unwrap_or(0.05),
            ..Default::default()
        }),
        "daps" => {
            let levels = if cosine { 20 } else { 8 };
            let inner = args.steps.map_or(250, |s| (s / levels).max(1));
            Sampler::Daps(DapsConfig {
                levels,
                inner_steps: inner,
                lr,
                ..Default::default()
            })
        }
        _ => Sampler::Encoder,
    };
    if !(1..=64).contains(&args.samples) {
        anyhow::bail!("--samples must be between 1 and 64");
    }
    Ok(ReconstructConfig {
        sampler,
        igr: IgrConfig {
            lambda,
            mu: args.mu,
            ..Default::default()
        },
        seed: args.seed,
        samples: args.samples,
        resolution: args.resolution,
        encoder_points: 2048,
        frame: match args.frame.as_str() {
            "max-norm" => InputFrame::MaxNorm,
            "unit-sphere" => InputFrame::UnitSphere,
            _ => InputFrame::Auto,
        },
    })
}

fn with_suffix(path: &Path, suffix: &str) -> PathBuf {
    let stem = path.file_stem().and_then(|s| s.to_str()).unwrap_or("mesh");
    let ext = path.extension().and_then(|s| s.to_str()).unwrap_or("ply");
    path.with_file_name(format!("{stem}{suffix}.{ext}"))
}

pub fn run(args: &ReconstructArgs) -> anyhow::Result<ExitCode> {
    let started = Instant::now();
    let cfg = config(args)?;
    if !ggl_core::io::is_mesh_file(&args.output) {
        anyhow::bail!(
            "{}: the output must be a .ply or .obj mesh",
            args.output.display()
        );
    }
    let cloud = read_point_cloud(&args.input)?;
    let Some(model_dir) = &args.model else {
        anyhow::bail!("no model: pass --model DIR (a folder with vae/ and prior/ run folders)");
    };
    let model = load_model(model_dir, &autodiff_device())?;
    let frame = input_frame(&cloud.points, cfg.frame)
        .map_err(|e| anyhow::anyhow!("{}: {e}", args.input.display()))?;
    let mut results = Vec::new();
    for k in 0..cfg.samples {
        let pb = ProgressBar::new(0);
        pb.set_style(
            ProgressStyle::with_template(
                "{prefix} [{bar:30}] {pos}/{len} {msg} ({elapsed_precise}, eta {eta})",
            )?
            .progress_chars("=> "),
        );
        pb.set_prefix(if cfg.samples > 1 {
            format!("sample {}/{}", k + 1, cfg.samples)
        } else {
            "sampling".into()
        });
        let r = reconstruct(&model, &cloud, &cfg, k, &mut |s| {
            if s.step % 5 == 0 || s.step == s.steps {
                pb.set_length(s.steps as u64);
                pb.set_position(s.step as u64);
                pb.set_message(format!("loss {:.4} sigma {:.3}", s.loss, s.sigma));
            }
        })
        .map_err(|e| anyhow::anyhow!("{}: {e}", args.input.display()))?;
        pb.finish_and_clear();
        results.push(r);
    }
    write_mesh(&args.output, &results[0].mesh)?;
    let mut extra = Vec::new();
    if results.len() > 1 {
        let others: Vec<_> = results[1..].iter().map(|r| r.mesh.clone()).collect();
        let spread = vertex_spread(&results[0].mesh, &others)?;
        let spread_path = with_suffix(&args.output, "-spread").with_extension("ply");
        write_mesh_ply_with_quality(&spread_path, &results[0].mesh, &spread)?;
        extra.push(spread_path);
        for (k, r) in results.iter().enumerate().skip(1) {
            let p = with_suffix(&args.output, &format!("-sample{k}"));
            write_mesh(&p, &r.mesh)?;
            extra.push(p);
        }
    }
    if let Some(path) = &args.preview {
        let panels = vec![
            Panel {
                label: "input".into(),
                items: vec![Drawable::Points(&cloud, [230, 120, 40])],
            },
            Panel {
                label: args.sampler.clone(),
                items: vec![Drawable::Mesh(&results[0].mesh, [150, 175, 210])],
            },
        ];
        render_panels(
            &panels,
            &RenderConfig {
                size: 320,
                views: 2,
                ..Default::default()
            },
        )
        .write_png(path)?;
    }
    let total = started.elapsed().as_secs_f64();
    if let Some(path) = &args.json {
        let samples: Vec<_> = results
            .iter()
            .map(|r| {
                json!({
                    "vertices": r.mesh.vertices.len(),
                    "triangles": r.mesh.triangles.len(),
                    "timings": r.timings,
                    "meshing": r.meshing,
                    "loss_trace": r.trace,
                })
            })
            .collect();
        let report = json!({
            "input": args.input,
            "output": args.output,
            "extra_outputs": extra,
            "model": model_dir,
            "points": cloud.len(),
            "settings": cfg,
            "seed": cfg.seed,
            "frame": { "center": frame.center, "scale": frame.scale },
            "samples": samples,
            "total_seconds": total,
        });
        write_bytes_atomically(
            path,
            (serde_json::to_string_pretty(&report)? + "\n").as_bytes(),
        )?;
    }
    let r = &results[0];
    println!(
        "wrote {} ({} vertices, {} triangles) in {:.1} s: sampling {:.1} s ({:.3} s/step), meshing {:.1} s",
        args.output.display(),
        r.mesh.vertices.len(),
        r.mesh.triangles.len(),
        total,
        r.timings.sample_s,
        r.timings.per_step_s,
        r.timings.mesh_s
    );
    Ok(ExitCode::SUCCESS)
}
