//! `ggl normals`: a cloud's normals estimated and oriented, no model.

use std::process::ExitCode;
use std::time::Instant;

use ggl_core::io::{read_point_cloud, write_point_cloud};
use ggl_core::surface::normals::oriented_normals;
use ggl_core::surface::visibility::VisibilityConfig;

use crate::cli::NormalsArgs;
use crate::output::say;

pub fn run(args: &NormalsArgs) -> anyhow::Result<ExitCode> {
    if args.neighbors < 3 {
        anyhow::bail!("--neighbors must be at least 3");
    }
    if !(args.off_plane_penalty >= 0.0 && args.off_plane_penalty.is_finite()) {
        anyhow::bail!("--off-plane-penalty must be >= 0");
    }
    let started = Instant::now();
    let mut cloud = read_point_cloud(&args.input)?;
    let visibility = VisibilityConfig {
        views: args.visibility_views,
        min_seen: args.visibility_min_seen,
        ..Default::default()
    };
    let normals = oriented_normals(
        &cloud.points,
        args.neighbors,
        args.off_plane_penalty,
        &visibility,
    )
    .map_err(|e| anyhow::anyhow!("{}: {e}", args.input.display()))?;
    cloud.normals = Some(normals);
    write_point_cloud(&args.output, &cloud)?;
    say!(
        "wrote {} ({} points with oriented normals) in {:.2} s",
        args.output.display(),
        cloud.len(),
        started.elapsed().as_secs_f64()
    );
    Ok(ExitCode::SUCCESS)
}
