use std::process::ExitCode;
use std::time::Instant;

use ggl_bench::{BenchConfig, RunLayout, grid_picture, load_shapes, run_bench, summarize};
use ggl_core::io::{write_bytes_atomically, write_json_atomically};
use ggl_core::sampler::{Overrides, SamplerKind};
use ggl_model::reconstruct::ReconstructConfig;
use serde_json::json;

use crate::cli::BenchArgs;
use crate::commands::reconstruct::model;
use crate::output::say;
use crate::progress::bar;

pub fn run(args: &BenchArgs) -> anyhow::Result<ExitCode> {
    let started = Instant::now();
    let input = args.mode;
    let mut methods = Vec::new();
    for &m in &args.samplers {
        if !methods.contains(&m) {
            methods.push(m);
        }
    }
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let mut cfg = BenchConfig {
        input,
        methods,
        overrides: Overrides {
            final_denoise: args.extras.final_denoise,
            smooth: args.extras.smooth,
            ..args.settings.overrides()
        },
        seed: args.seed,
        resolution: args.mesh.resolution,
        metric_points: 30_000,
        clean_points: 4096,
        jobs: args.jobs.unwrap_or(cores).max(1),
        model: String::new(),
    };
    // Settings that no sampler can run with fail here, before any shape.
    ReconstructConfig::new(
        cfg.input.settings(),
        SamplerKind::GgLangevin,
        &cfg.overrides,
    )?;
    let (data_layout, shapes) = load_shapes(&args.data, args.per_category)?;
    if shapes.is_empty() {
        anyhow::bail!("{}: no shapes", args.data.display());
    }
    let model = model(args.model.dir())?;
    cfg.model = model.digest();
    let pb = bar((shapes.len() * cfg.methods.len()) as u64, "cases");
    let results = run_bench(&model, &shapes, &cfg, &args.out, &|done, total, r| {
        pb.set_length(total as u64);
        pb.set_position(done as u64);
        let line = format!(
            "{:<28} {:<12} {}",
            r.id,
            r.method,
            match (&r.error, r.cd_x100, r.ca_deg) {
                (Some(e), _, _) => format!("failed: {e}"),
                (None, Some(cd), ca) => format!(
                    "CD {cd:.3}  CA {}  {:.1} s",
                    ca.map_or("n/a".into(), |a| format!("{a:.1}")),
                    r.seconds
                ),
                _ => String::new(),
            }
        );
        // Without a terminal (a background run) the bar is hidden: log plain lines.
        if pb.is_hidden() {
            eprintln!("[{done}/{total}] {line}");
        } else {
            pb.println(line);
        }
    })?;
    pb.finish_and_clear();
    let summary = summarize(&results, &cfg);
    let layout = RunLayout::new(&args.out, input);
    let table = format!(
        "## {} inputs: {} shapes, {}\n\n{}\n### Averaged over the categories\n\n{}",
        input.name(),
        shapes.len(),
        settings_line(&cfg.overrides),
        summary.table_markdown(),
        summary.average_markdown()
    );
    write_bytes_atomically(&layout.root().join("table.md"), table.as_bytes())?;
    let doc = json!({
        "data": args.data,
        "data_layout": data_layout,
        "model": args.model.describe(),
        "settings": cfg,
        "summary": summary,
        "cases": results,
    });
    write_json_atomically(&layout.root().join("bench.json"), &doc)?;
    if args.pictures > 0 {
        grid_picture(&layout, &shapes, &cfg, args.pictures)?
            .write_png(&layout.root().join("grid.png"))?;
    }
    say!("{table}");
    say!(
        "wrote table.md, bench.json{} to {} in {:.0} s",
        if args.pictures > 0 {
            " and grid.png"
        } else {
            ""
        },
        layout.root().display(),
        started.elapsed().as_secs_f64()
    );
    Ok(ExitCode::SUCCESS)
}

/// The run's preset and how its settings depart from it, for the table's title.
fn settings_line(o: &Overrides) -> String {
    let base = match o.preset {
        ggl_core::sampler::Preset::Paper => "the paper's settings",
        ggl_core::sampler::Preset::Tuned => "the settings tuned for the built-in model",
    };
    let parts: Vec<String> = [
        o.steps.map(|s| format!("{s} steps (DPS: its own)")),
        o.lambda.map(|l| format!("lambda {l}")),
        o.sigma.map(|s| format!("sigma {s}")),
        o.sigma_end.map(|s| format!("sigma end {s}")),
        o.lr.map(|l| format!("lr {l}")),
    ]
    .into_iter()
    .flatten()
    .collect();
    if parts.is_empty() {
        base.into()
    } else {
        format!("{base} except {}", parts.join(", "))
    }
}
