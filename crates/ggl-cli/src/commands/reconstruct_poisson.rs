//! `ggl reconstruct --sampler poisson`: screened Poisson reconstruction, no learned model.

use std::process::ExitCode;
use std::time::Instant;

use ggl_core::io::{read_point_cloud, write_mesh};
use ggl_core::surface::visibility::VisibilityConfig;
use ggl_core::surface::{PoissonConfig, poisson_reconstruct};

use crate::cli::ReconstructArgs;
use crate::commands::reconstruct::{check_mesh_output, write_fit_report, write_preview};
use crate::output::say;

pub fn run(args: &ReconstructArgs) -> anyhow::Result<ExitCode> {
    let started = Instant::now();
    check_mesh_output(&args.output)?;
    if args.samples != 1 {
        anyhow::bail!("--samples applies to the learned samplers only: Poisson has one answer");
    }
    let config = PoissonConfig {
        depth: args.poisson.poisson_depth,
        screening: args.poisson.poisson_screening,
        neighbors: args.poisson.poisson_neighbors,
        off_plane_penalty: args.poisson.poisson_off_plane_penalty,
        visibility: VisibilityConfig {
            views: args.poisson.poisson_visibility_views,
            ..Default::default()
        },
        boundary: args.poisson.poisson_boundary,
        trim_quantile: args.poisson.poisson_trim,
        use_input_normals: !args.poisson.poisson_estimate_normals,
        ..Default::default()
    };
    config.validate()?;
    let cloud = read_point_cloud(&args.input)?;
    let (mesh, report) = poisson_reconstruct(&cloud, &config)
        .map_err(|e| anyhow::anyhow!("{}: {e}", args.input.display()))?;
    write_mesh(&args.output, &mesh)?;
    if let Some(path) = &args.preview {
        write_preview(path, &cloud, "poisson", &mesh)?;
    }
    let total = started.elapsed().as_secs_f64();
    write_fit_report(args, cloud.len(), &config, &report, &mesh, total)?;
    say!(
        "wrote {} ({} vertices, {} triangles) in {:.2} s by screened Poisson (depth {}, {} normals)",
        args.output.display(),
        mesh.vertices.len(),
        mesh.triangles.len(),
        total,
        config.depth,
        if report.estimated_normals {
            "estimated"
        } else {
            "the input's"
        }
    );
    Ok(ExitCode::SUCCESS)
}
