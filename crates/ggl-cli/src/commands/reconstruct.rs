use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use ggl_core::io::{
    read_point_cloud, write_json_atomically, write_mesh, write_mesh_ply_with_quality,
};
use ggl_core::render::{Drawable, Panel, RenderConfig, ramp_colors, render_panels};
use ggl_core::sampler::{Method, Overrides, SamplerKind};
use ggl_core::{PointCloud, TriMesh};
use ggl_model::default_model;
use ggl_model::device::autodiff_device;
use ggl_model::latent::LatentModel;
use ggl_model::reconstruct::{
    ReconstructConfig, input_frame, load_model, reconstruct, spread_summary, vertex_spread,
};
use serde_json::json;

use crate::cli::ReconstructArgs;
use crate::output::say;
use crate::progress::{show_step, steps_bar};

/// The preset's settings of `kind` for the scan's kind, with the user's overrides.
fn config(args: &ReconstructArgs, kind: SamplerKind) -> anyhow::Result<ReconstructConfig> {
    let overrides = Overrides {
        mu: Some(args.mu),
        final_denoise: args.extras.final_denoise,
        smooth: args.extras.smooth,
        ..args.settings.overrides()
    };
    if args.extras.final_denoise && kind != SamplerKind::GgLangevin {
        anyhow::bail!("--final-denoise applies to the gg-langevin sampler only");
    }
    let mut cfg = ReconstructConfig::new(args.mode, kind, &overrides)?;
    if !(1..=64).contains(&args.samples) {
        anyhow::bail!("--samples must be between 1 and 64");
    }
    cfg.seed = args.seed;
    cfg.samples = args.samples;
    cfg.resolution = args.mesh.resolution;
    cfg.frame = args.frame.into();
    Ok(cfg)
}

/// The model of `--model DIR`, or the embedded default.
pub fn model(dir: Option<&Path>) -> anyhow::Result<LatentModel> {
    let device = autodiff_device();
    Ok(match dir {
        Some(d) => load_model(d, &device)?,
        None => default_model(&device)?,
    })
}

/// The picture of `--preview`: the input cloud and the reconstruction, two views each.
pub(crate) fn write_preview(
    path: &Path,
    cloud: &PointCloud,
    label: &str,
    mesh: &TriMesh,
) -> anyhow::Result<()> {
    write_panels(path, &preview_panels(cloud, label, mesh))
}

fn preview_panels<'a>(cloud: &'a PointCloud, label: &str, mesh: &'a TriMesh) -> Vec<Panel<'a>> {
    vec![
        Panel {
            label: "input".into(),
            items: vec![Drawable::Points(cloud, [230, 120, 40])],
        },
        Panel {
            label: label.into(),
            items: vec![Drawable::Mesh(mesh, [150, 175, 210])],
        },
    ]
}

/// Where the spread of `--samples` turns red: a tenth of the input's radius (its frame's
/// scale), so that pictures of different scans compare.
const SPREAD_TOP: f32 = 0.1;

/// A vertex of the reconstruction counts as covered by the input when an input point lies
/// within this fraction of the input's radius.
const SPREAD_COVERED: f32 = 0.03;

/// Panels side by side, two views each, 320 pixels a view, into the PNG at `path`: the
/// pictures of `--preview` and of `ggl demo`.
pub(crate) fn write_panels(path: &Path, panels: &[Panel]) -> anyhow::Result<()> {
    render_panels(
        panels,
        &RenderConfig {
            size: 320,
            views: 2,
            ..Default::default()
        },
    )
    .write_png(path)?;
    Ok(())
}

/// Refuse an output that is not a mesh file, before any work.
pub(crate) fn check_mesh_output(path: &Path) -> anyhow::Result<()> {
    if !ggl_core::io::is_mesh_file(path) {
        anyhow::bail!("{}: the output must be a .ply or .obj mesh", path.display());
    }
    Ok(())
}

/// The `--json` report of a method without a model (`poisson`, `igr`): its settings and what
/// it did.
pub(crate) fn write_fit_report(
    args: &ReconstructArgs,
    points: usize,
    settings: &impl serde::Serialize,
    report: &impl serde::Serialize,
    mesh: &TriMesh,
    total_seconds: f64,
) -> anyhow::Result<()> {
    let Some(path) = &args.json else {
        return Ok(());
    };
    let out = json!({
        "input": args.input,
        "output": args.output,
        "sampler": args.sampler,
        "points": points,
        "settings": settings,
        "report": report,
        "vertices": mesh.vertices.len(),
        "triangles": mesh.triangles.len(),
        "total_seconds": total_seconds,
    });
    write_json_atomically(path, &out)?;
    Ok(())
}

fn with_suffix(path: &Path, suffix: &str) -> PathBuf {
    let stem = path.file_stem().and_then(|s| s.to_str()).unwrap_or("mesh");
    let ext = path.extension().and_then(|s| s.to_str()).unwrap_or("ply");
    path.with_file_name(format!("{stem}{suffix}.{ext}"))
}

pub fn run(args: &ReconstructArgs) -> anyhow::Result<ExitCode> {
    let kind = match args.sampler {
        Method::Sampler(kind) => kind,
        Method::Poisson => return crate::commands::reconstruct_poisson::run(args),
        Method::Igr | Method::DiffCd => return crate::commands::reconstruct_igr::run(args),
        Method::Sphere => anyhow::bail!("sphere is the benchmark's reference, not a method"),
    };
    let started = Instant::now();
    let cfg = config(args, kind)?;
    check_mesh_output(&args.output)?;
    let cloud = read_point_cloud(&args.input)?;
    let model = model(args.model.dir())?;
    let frame = input_frame(&cloud.points, cfg.frame, cfg.partial)
        .map_err(|e| anyhow::anyhow!("{}: {e}", args.input.display()))?;
    let mut results = Vec::new();
    for k in 0..cfg.samples {
        let pb = steps_bar(&if cfg.samples > 1 {
            format!("sample {}/{}", k + 1, cfg.samples)
        } else {
            "sampling".into()
        });
        let r = reconstruct(&model, &cloud, &cfg, k, &mut |s| show_step(&pb, s))
            .map_err(|e| anyhow::anyhow!("{}: {e}", args.input.display()))?;
        pb.finish_and_clear();
        results.push(r);
    }
    write_mesh(&args.output, &results[0].mesh)?;
    let mut extra = Vec::new();
    let mut spread = None;
    let mut spread_stats = None;
    if results.len() > 1 {
        let others: Vec<_> = results[1..].iter().map(|r| r.mesh.clone()).collect();
        let per_vertex = vertex_spread(&results[0].mesh, &others)?;
        let spread_path = with_suffix(&args.output, "-spread").with_extension("ply");
        write_mesh_ply_with_quality(&spread_path, &results[0].mesh, &per_vertex)?;
        let summary = spread_summary(
            &results[0].mesh,
            &per_vertex,
            &cloud.points,
            SPREAD_COVERED * frame.scale,
        )?;
        say!(
            "spread of {} samples: {:.4} on average where the input has points, {:.4} elsewhere \
             ({} and {} vertices)",
            results.len(),
            summary.covered,
            summary.uncovered,
            summary.covered_vertices,
            summary.uncovered_vertices
        );
        spread_stats = Some(summary);
        spread = Some(per_vertex);
        extra.push(spread_path);
        for (k, r) in results.iter().enumerate().skip(1) {
            let p = with_suffix(&args.output, &format!("-sample{k}"));
            write_mesh(&p, &r.mesh)?;
            extra.push(p);
        }
    }
    if let Some(path) = &args.preview {
        let mut panels = preview_panels(&cloud, args.sampler.name(), &results[0].mesh);
        // With several samples, a third panel: the first sample coloured by its spread.
        let colors = spread
            .as_ref()
            .map(|s| ramp_colors(s, SPREAD_TOP * frame.scale));
        if let Some(colors) = &colors {
            panels.push(Panel {
                label: format!(
                    "spread of {}, red >= {:.2}",
                    results.len(),
                    SPREAD_TOP * frame.scale
                ),
                items: vec![Drawable::ColoredMesh(&results[0].mesh, colors)],
            });
        }
        write_panels(path, &panels)?;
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
            "model": args.model.describe(),
            "points": cloud.len(),
            "preset": args.settings.preset,
            "settings": cfg,
            "seed": cfg.seed,
            "frame": { "center": frame.center, "scale": frame.scale },
            "samples": samples,
            "spread": spread_stats,
            "total_seconds": total,
        });
        write_json_atomically(path, &report)?;
    }
    let r = &results[0];
    say!(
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
