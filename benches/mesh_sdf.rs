//! Signed-distance queries against a mesh of about 50k triangles.

mod common;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use ggl_core::bounding_volume::Aabb;
use ggl_core::math::Point3;
use ggl_core::query::{MeshSdf, SignMode};
use ggl_core::rng::seeded;
use ggl_core::sampling::{SurfaceSampler, sample_near_surface, sample_uniform_box};

fn bench(c: &mut Criterion) {
    let mesh = common::torus_mesh(128);
    let sdf = MeshSdf::new(&mesh).unwrap();
    let box_ = Aabb::new(Point3::new(-1.0, -1.0, -1.0), Point3::new(1.0, 1.0, 1.0));
    let uniform = sample_uniform_box(&box_, 100_000, &mut seeded(1));
    let sampler = SurfaceSampler::new(&mesh).unwrap();
    let near = sample_near_surface(&sampler, 100_000, 0.01, &mut seeded(2)).unwrap();
    let mut g = c.benchmark_group(format!(
        "mesh_sdf_{}k_triangles",
        mesh.triangles.len() / 1000
    ));
    g.throughput(Throughput::Elements(100_000));
    g.sample_size(20);
    g.bench_function("signed_distance_uniform_100k", |b| {
        b.iter(|| sdf.signed_distances(&uniform))
    });
    g.bench_function("signed_distance_near_surface_100k", |b| {
        b.iter(|| sdf.signed_distances(&near))
    });
    let wn = sdf.clone().with_sign_mode(SignMode::WindingNumber);
    g.bench_function("signed_distance_winding_number_uniform_100k", |b| {
        b.iter(|| wn.signed_distances(&uniform))
    });
    g.finish();
    let mut g = c.benchmark_group("mesh_sdf_build");
    g.sample_size(20);
    g.bench_function(
        format!("build_{}k_triangles", mesh.triangles.len() / 1000),
        |b| b.iter(|| MeshSdf::new(&mesh).unwrap()),
    );
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
