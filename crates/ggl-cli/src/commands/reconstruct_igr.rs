//! `ggl reconstruct --sampler igr|diffcd`: a neural signed distance fitted to the cloud alone,
//! with IGR's loss or DiffCD's.

use std::process::ExitCode;
use std::time::Instant;

use ggl_core::io::{read_point_cloud, write_mesh};
use ggl_core::sampler::Method;
use ggl_core::surface::visibility::VisibilityConfig;
use ggl_model::fit::{IgrFitConfig, SdfNetConfig, reconstruct_igr};

use crate::cli::ReconstructArgs;
use crate::commands::reconstruct::{check_mesh_output, write_fit_report, write_preview};
use crate::output::say;
use crate::progress::bar;

/// The fit's settings: IGR's or DiffCD's defaults with the user's overrides.
pub fn config(args: &ReconstructArgs) -> IgrFitConfig {
    let fit = &args.fit;
    let d = if args.sampler == Method::DiffCd {
        IgrFitConfig {
            surface_to_scan: fit.diffcd_weight,
            ..IgrFitConfig::diffcd()
        }
    } else {
        IgrFitConfig::default()
    };
    IgrFitConfig {
        net: SdfNetConfig {
            layers: fit.igr_layers,
            width: fit.igr_width,
            // The point enters again at the middle, as in IGR.
            skip: fit.igr_layers / 2,
            seed: args.seed,
            radius: fit.igr_radius,
            ..Default::default()
        },
        steps: args.settings.steps.unwrap_or(d.steps),
        lr: args.settings.lr.map_or(d.lr, f64::from),
        lambda: args.settings.lambda.unwrap_or(d.lambda),
        points: fit.igr_points,
        lr_half_life: fit.igr_half_life.unwrap_or(d.lr_half_life),
        mu: args.mu,
        normals: fit.igr_normals.unwrap_or(d.normals),
        visibility: VisibilityConfig {
            views: fit.igr_visibility_views,
            ..d.visibility
        },
        tau: fit.igr_tau,
        seed: args.seed,
        ..d
    }
}

pub fn run(args: &ReconstructArgs) -> anyhow::Result<ExitCode> {
    let started = Instant::now();
    check_mesh_output(&args.output)?;
    if args.samples != 1 {
        anyhow::bail!("--samples applies to the learned samplers only");
    }
    let cfg = config(args);
    cfg.validate()?;
    let cloud = read_point_cloud(&args.input)?;
    let name = if cfg.surface_to_scan > 0.0 {
        "DiffCD"
    } else {
        "IGR"
    };
    let pb = bar(cfg.steps as u64, &format!("{name} fit"));
    let (mesh, report) = reconstruct_igr(&cloud, &cfg, args.mesh.resolution, &mut |step, loss| {
        pb.set_position(step as u64 + 1);
        pb.set_message(format!("loss {loss:.4}"));
    })
    .map_err(|e| anyhow::anyhow!("{}: {e}", args.input.display()))?;
    pb.finish_and_clear();
    write_mesh(&args.output, &mesh)?;
    if let Some(path) = &args.preview {
        write_preview(path, &cloud, args.sampler.name(), &mesh)?;
    }
    let total = started.elapsed().as_secs_f64();
    write_fit_report(args, cloud.len(), &cfg, &report, &mesh, total)?;
    say!(
        "wrote {} ({} vertices, {} triangles) in {:.1} s: {name} fit {:.1} s ({} steps, normals: {}), meshing {:.1} s",
        args.output.display(),
        mesh.vertices.len(),
        mesh.triangles.len(),
        total,
        report.fit_s,
        report.steps,
        report.normals,
        report.mesh_s
    );
    Ok(ExitCode::SUCCESS)
}
