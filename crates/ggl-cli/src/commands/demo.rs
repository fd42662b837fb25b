use std::process::ExitCode;
use std::time::Instant;

use ggl_core::io::{Shape, write_json_atomically, write_mesh, write_point_cloud};
use ggl_core::metrics::{MetricsConfig, evaluate_shapes};
use ggl_core::render::{Drawable, Panel};
use ggl_core::rng::derive_seed;
use ggl_core::sampler::SamplerKind;
use ggl_core::scan::{ScanConfig, scan_mesh};
use ggl_core::synth::{ShapeKey, Split, SynthConfig, synthesize};
use ggl_model::reconstruct::{ReconstructConfig, reconstruct};
use serde_json::json;

use crate::cli::DemoArgs;
use crate::commands::reconstruct::{model, write_panels};
use crate::output::say;
use crate::progress::{show_step, steps_bar};

pub fn run(args: &DemoArgs) -> anyhow::Result<ExitCode> {
    let started = Instant::now();
    let (category, mode) = (args.category, args.mode);
    let mut cfg =
        ReconstructConfig::new(mode, SamplerKind::GgLangevin, &args.settings.overrides())?;
    cfg.seed = args.seed;
    cfg.resolution = args.mesh.resolution;
    let model = model(args.model.dir())?;
    std::fs::create_dir_all(&args.out)
        .map_err(|e| anyhow::anyhow!("{}: {e}", args.out.display()))?;

    // A shape the model never saw: the test split.
    let key = ShapeKey {
        category,
        split: Split::Test,
        seed: 0,
        index: args.index,
    };
    let t = Instant::now();
    let shape = synthesize(&key, &SynthConfig::default())?;
    let synth_s = t.elapsed().as_secs_f64();
    let (scan, record) = scan_mesh(
        &shape.mesh,
        &ScanConfig {
            mode,
            ..Default::default()
        },
        derive_seed(args.seed, &format!("demo-scan/{}", key.id())),
    )?;
    say!(
        "{}: {} scan, {} points{}",
        key.id(),
        args.mode,
        scan.len(),
        record.plane.map_or(String::new(), |p| format!(
            ", {:.0}% of the surface cut away",
            100.0 * p.surface_fraction_beyond
        ))
    );

    let pb = steps_bar("GG-Langevin");
    let r = reconstruct(&model, &scan, &cfg, 0, &mut |s| show_step(&pb, s))?;
    pb.finish_and_clear();

    let metrics = MetricsConfig::default();
    let m = evaluate_shapes(
        &Shape::Mesh(r.mesh.clone()),
        &Shape::Mesh(shape.mesh.clone()),
        &metrics,
    )?;
    let o = |name: &str| args.out.join(name);
    write_point_cloud(&o("scan.ply"), &scan)?;
    write_mesh(&o("mesh.ply"), &r.mesh)?;
    write_mesh(&o("ground_truth.ply"), &shape.mesh)?;
    let panels = vec![
        Panel {
            label: format!("{} scan", args.mode),
            items: vec![Drawable::Points(&scan, [230, 120, 40])],
        },
        Panel {
            label: "GG-Langevin".into(),
            items: vec![Drawable::Mesh(&r.mesh, [150, 175, 210])],
        },
        Panel {
            label: "ground truth".into(),
            items: vec![Drawable::Mesh(&shape.mesh, [140, 190, 140])],
        },
    ];
    write_panels(&o("demo.png"), &panels)?;
    let total = started.elapsed().as_secs_f64();
    let report = json!({
        "shape": key.id(),
        "model": args.model.describe(),
        "scan": record,
        "preset": args.settings.preset,
        "settings": cfg,
        "seed": args.seed,
        "metrics": {
            "cd_x100": m.cd_x100,
            "ca_deg": m.ca_deg,
            "fscore": m.fscore,
            "samples": metrics.samples,
        },
        "mesh": { "vertices": r.mesh.vertices.len(), "triangles": r.mesh.triangles.len() },
        "meshing": r.meshing,
        "timings": { "synth_s": synth_s, "stages": r.timings, "total_s": total },
        "loss_trace": r.trace,
    });
    write_json_atomically(&o("report.json"), &report)?;
    say!(
        "CD x100 {:.3}  CA {} deg  F@0.02 {:.3}",
        m.cd_x100,
        m.ca_deg.map_or("n/a".into(), |a| format!("{a:.2}")),
        m.fscore
    );
    say!(
        "wrote scan.ply, mesh.ply, ground_truth.ply, report.json and demo.png to {} in {:.0} s \
         (sampling {:.0} s at {:.3} s/step, meshing {:.1} s)",
        args.out.display(),
        total,
        r.timings.sample_s,
        r.timings.per_step_s,
        r.timings.mesh_s
    );
    Ok(ExitCode::SUCCESS)
}
