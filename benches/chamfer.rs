//! Chamfer distance, Chamfer angle and F-score on 30k vs 30k points.

mod common;

use criterion::{Criterion, criterion_group, criterion_main};
use ggl_core::metrics::chamfer;
use ggl_core::rng::seeded;
use ggl_core::sampling::sample_surface;

fn bench(c: &mut Criterion) {
    let mesh = common::torus_mesh(96);
    let a = sample_surface(&mesh, 30_000, &mut seeded(1)).unwrap();
    let b = sample_surface(&mesh, 30_000, &mut seeded(2)).unwrap();
    let mut g = c.benchmark_group("metrics");
    g.sample_size(20);
    g.bench_function("chamfer_30k_vs_30k", |bch| {
        bch.iter(|| chamfer(&a, &b, 0.02).unwrap())
    });
    g.bench_function("sample_surface_30k", |bch| {
        bch.iter(|| sample_surface(&mesh, 30_000, &mut seeded(3)).unwrap())
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
