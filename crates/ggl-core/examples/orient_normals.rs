//! Estimate and orient the normals of a point cloud as `ggl reconstruct --sampler poisson`
//! does, and write the cloud with them:
//! `cargo run --release -p ggl-core --example orient_normals -- IN.ply OUT.ply [NEIGHBORS] [PENALTY]`
//! (defaults 30 and 1, the off-plane penalty of `ggl_core::surface::normals::orient_normals`).
//!
//! `scripts/orientation_vs_truth.py` uses it to compare the orientation with the true surface's.

use std::path::PathBuf;

use ggl_core::io::{read_point_cloud, write_point_cloud};
use ggl_core::math::Real;
use ggl_core::surface::normals::{check_cloud, estimate_normals, knn_graph, orient_normals};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let usage = "usage: orient_normals IN OUT [NEIGHBORS] [PENALTY]";
    let mut args = std::env::args().skip(1);
    let input = PathBuf::from(args.next().ok_or(usage)?);
    let output = PathBuf::from(args.next().ok_or(usage)?);
    let k: usize = args.next().map(|s| s.parse()).transpose()?.unwrap_or(30);
    let penalty: Real = args.next().map(|s| s.parse()).transpose()?.unwrap_or(1.0);
    let mut cloud = read_point_cloud(&input)?;
    check_cloud(&cloud.points, k + 1).map_err(|e| format!("{}: {e}", input.display()))?;
    let graph = knn_graph(&cloud.points, k)?;
    let mut normals = estimate_normals(&cloud.points, &graph);
    orient_normals(&cloud.points, &mut normals, &graph, penalty);
    cloud.normals = Some(normals);
    write_point_cloud(&output, &cloud)?;
    println!("wrote {} ({} points)", output.display(), cloud.len());
    Ok(())
}
