use std::process::ExitCode;
use std::time::Instant;

use ggl_core::io::{write_json_atomically, write_mesh};
use ggl_core::render::{Drawable, Panel, RenderConfig, render_panels};
use ggl_core::sampler::PriorSamplingConfig;
use ggl_model::generate::{GenerateConfig, generate};
use serde_json::json;

use crate::cli::SampleArgs;
use crate::commands::reconstruct::model;
use crate::output::say;
use crate::progress::bar;

pub fn run(args: &SampleArgs) -> anyhow::Result<ExitCode> {
    if !(1..=1024).contains(&args.count) {
        anyhow::bail!("--count must be between 1 and 1024");
    }
    if !(1..=10_000).contains(&args.steps) {
        anyhow::bail!("--steps must be between 1 and 10000");
    }
    if !(args.churn >= 0.0 && args.churn.is_finite()) {
        anyhow::bail!("--churn must be a non-negative number");
    }
    if !(args.sigma_max > 0.002 && args.sigma_max.is_finite()) {
        anyhow::bail!("--sigma-max must be a number above 0.002");
    }
    let started = Instant::now();
    let model = model(args.model.dir())?;
    let config = GenerateConfig {
        diffusion: PriorSamplingConfig {
            steps: args.steps,
            churn: args.churn,
            sigma_max: args.sigma_max,
            ..Default::default()
        },
        resolution: args.mesh.resolution,
        seed: args.seed,
    };
    std::fs::create_dir_all(&args.out)
        .map_err(|e| anyhow::anyhow!("{}: {e}", args.out.display()))?;
    let pb = bar(args.count as u64, "shapes");
    let (mut meshes, mut report) = (Vec::new(), Vec::new());
    for k in 0..args.count {
        let name = format!("sample-{k:03}.ply");
        match generate(&model, &config, k, &mut |_, _| {}) {
            Ok(g) => {
                write_mesh(&args.out.join(&name), &g.mesh)?;
                report.push(json!({
                    "file": name,
                    "vertices": g.mesh.vertices.len(),
                    "triangles": g.mesh.triangles.len(),
                    "diffusion_s": g.diffusion_s,
                    "mesh_s": g.mesh_s,
                }));
                meshes.push((name, Some(g.mesh)));
            }
            Err(e) => {
                // A draw whose field has no surface is reported, not fatal.
                report.push(json!({ "file": null, "error": e.to_string() }));
                meshes.push((format!("{k}: no surface"), None));
            }
        }
        pb.inc(1);
    }
    pb.finish_and_clear();
    let panels: Vec<Panel> = meshes
        .iter()
        .map(|(name, m)| Panel {
            label: name.trim_end_matches(".ply").to_string(),
            items: m
                .iter()
                .map(|m| Drawable::Mesh(m, [150, 175, 210]))
                .collect(),
        })
        .collect();
    let columns = (args.count as f64).sqrt().ceil() as usize;
    render_panels(
        &panels,
        &RenderConfig {
            size: 240,
            columns: columns.max(1),
            shared_frame: true,
            ..Default::default()
        },
    )
    .write_png(&args.out.join("grid.png"))?;
    let ok = meshes.iter().filter(|(_, m)| m.is_some()).count();
    let doc = json!({
        "model": args.model.describe(),
        "settings": config,
        "shapes": report,
        "total_seconds": started.elapsed().as_secs_f64(),
    });
    write_json_atomically(&args.out.join("report.json"), &doc)?;
    say!(
        "wrote {ok} of {} shapes, grid.png and report.json to {} in {:.1} s",
        args.count,
        args.out.display(),
        started.elapsed().as_secs_f64()
    );
    Ok(ExitCode::SUCCESS)
}
