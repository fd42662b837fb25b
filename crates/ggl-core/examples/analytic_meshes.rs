//! Mesh a few analytic signed distance functions with hierarchical marching cubes and write
//! them as PLY: `cargo run --release -p ggl-core --example analytic_meshes -- OUT_DIR [RES]`.
//!
//! The small meshes under `assets/meshes/` were made by this example at resolution 64.

use std::path::PathBuf;

use ggl_core::io::write_mesh;
use ggl_core::marching_cubes::{GridSpec, HierarchicalConfig, extract_hierarchical};
use ggl_core::math::{Point3, Real, Vector3};

fn torus(p: &Point3) -> Real {
    let q = ((p.x * p.x + p.z * p.z).sqrt() - 0.6, p.y);
    (q.0 * q.0 + q.1 * q.1).sqrt() - 0.25
}

fn rounded_box(p: &Point3) -> Real {
    let q = p.coords.abs() - Vector3::new(0.6, 0.35, 0.45);
    q.sup(&Vector3::zeros()).norm() + q.max().min(0.0) - 0.1
}

/// A signed distance function.
type Field = fn(&Point3) -> Real;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let out = PathBuf::from(args.next().ok_or("usage: analytic_meshes OUT_DIR [RES]")?);
    let res: usize = args.next().map(|s| s.parse()).transpose()?.unwrap_or(64);
    std::fs::create_dir_all(&out)?;
    let shapes: [(&str, Field); 2] = [("torus", torus), ("rounded_box", rounded_box)];
    for (name, f) in shapes {
        let oracle = move |pts: &[Point3]| -> Vec<Real> { pts.iter().map(f).collect() };
        let config = HierarchicalConfig {
            coarse_resolution: 16,
            ..Default::default()
        };
        let (mesh, stats) = extract_hierarchical(&GridSpec::cube(res), &oracle, &config)?;
        let path = out.join(format!("{name}.ply"));
        write_mesh(&path, &mesh)?;
        println!(
            "{}: {} vertices, {} triangles, {:.1}% of the dense grid evaluated",
            path.display(),
            mesh.vertices.len(),
            mesh.triangles.len(),
            100.0 * stats.evaluated_fraction()
        );
    }
    Ok(())
}
