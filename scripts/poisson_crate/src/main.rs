//! Reconstruct a cloud that carries normals (`ggl normals` writes one) with the
//! `poisson_reconstruction` crate at `DEPTH` (default 8; its density estimation 2 levels
//! coarser, screening 4, 10 relaxation iterations), and write the mesh. Prints the seconds of
//! the reconstruction and of the meshing, and whether the welded mesh is closed.

use std::time::Instant;

use ggl_core::TriMesh;
use ggl_core::io::{read_point_cloud, write_mesh};
use ggl_core::math::Point3;
use nalgebra33::{Point3 as P, Vector3 as V};
use poisson_reconstruction::PoissonReconstruction;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    if args.len() < 3 {
        return Err("usage: poisson-crate-compare IN.ply OUT.ply [DEPTH]".into());
    }
    let depth: usize = args.get(3).map(|s| s.parse()).transpose()?.unwrap_or(8);
    let cloud = read_point_cloud(args[1].as_ref())?;
    let normals = cloud.normals.as_ref().ok_or("the cloud has no normals")?;
    let points: Vec<P<f64>> = cloud
        .points
        .iter()
        .map(|p| P::new(p.x as f64, p.y as f64, p.z as f64))
        .collect();
    let normals: Vec<V<f64>> = normals
        .iter()
        .map(|n| V::new(n.x as f64, n.y as f64, n.z as f64))
        .collect();
    let t = Instant::now();
    let poisson = PoissonReconstruction::from_points_and_normals(
        &points,
        &normals,
        4.0,
        depth - 2,
        depth,
        10,
    );
    let solve = t.elapsed().as_secs_f64();
    let t = Instant::now();
    let buffers = poisson.reconstruct_mesh_buffers();
    let mesh_s = t.elapsed().as_secs_f64();
    let vertices: Vec<Point3> = buffers
        .vertices()
        .iter()
        .map(|v| Point3::new(v.x as f32, v.y as f32, v.z as f32))
        .collect();
    let triangles: Vec<[u32; 3]> = buffers
        .indices()
        .chunks(3)
        .map(|t| [t[0], t[1], t[2]])
        .collect();
    let mesh = TriMesh::new(vertices, triangles)?;
    let closed = mesh.welded().edge_report().is_closed();
    write_mesh(args[2].as_ref(), &mesh)?;
    println!(
        "{} points: solve {solve:.2} s, mesh {mesh_s:.2} s, {} triangles, closed {closed}",
        cloud.len(),
        mesh.triangles.len()
    );
    Ok(())
}
