//! Marching cubes at 256^3: dense extraction from a grid of values, and hierarchical
//! extraction from an oracle (whose evaluated-point count is printed).

mod common;

use criterion::{Criterion, criterion_group, criterion_main};
use ggl_core::marching_cubes::{
    GridSpec, HierarchicalConfig, extract_dense, extract_hierarchical, polygonize_grid,
};

fn bench(c: &mut Criterion) {
    let grid = GridSpec::cube(256);
    let n = grid.points_per_axis();
    let mut values = vec![0.0; grid.point_count()];
    for k in 0..n {
        for j in 0..n {
            for i in 0..n {
                values[grid.index(i, j, k)] = common::torus_sdf(&grid.point(i, j, k));
            }
        }
    }
    let (_, hs) =
        extract_hierarchical(&grid, &common::torus_oracle, &HierarchicalConfig::default()).unwrap();
    eprintln!(
        "hierarchical 256^3: {} of {} points evaluated ({:.2}%), {} levels",
        hs.evaluated_points,
        hs.dense_points,
        100.0 * hs.evaluated_fraction(),
        hs.levels
    );
    let mut g = c.benchmark_group("marching_cubes_256");
    g.sample_size(10);
    g.bench_function("polygonize_dense_grid", |b| {
        b.iter(|| polygonize_grid(&grid, &values))
    });
    g.bench_function("dense_from_oracle", |b| {
        b.iter(|| extract_dense(&grid, &common::torus_oracle).unwrap())
    });
    g.bench_function("hierarchical_from_oracle", |b| {
        b.iter(|| {
            extract_hierarchical(&grid, &common::torus_oracle, &HierarchicalConfig::default())
                .unwrap()
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
