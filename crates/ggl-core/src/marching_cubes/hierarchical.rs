use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::marching_cubes::oracle::evaluate_all;
use crate::marching_cubes::{GridSpec, MeshingStats, SdfOracle, extract_dense, polygonize_grid};
use crate::math::{Point3, Real};
use crate::shape::TriMesh;

/// Settings of hierarchical (narrow-band) meshing.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct HierarchicalConfig {
    /// Cells per axis of the first, dense level (the final resolution must be this times a
    /// power of two; otherwise the largest such coarse level at or below it is used).
    /// Default 32.
    pub coarse_resolution: usize,
    /// A cell is refined when its corners change sign or when some corner's |value| is below
    /// `band` cell diagonals. 1.0 is exact for true signed distances (which change by at most
    /// one unit per unit length); raise it for fields that are only roughly distances.
    /// Default 1.0.
    pub band: Real,
    /// Cells added around the refined ones at every level, to catch thin parts the coarse
    /// level under-samples. Default 1.
    pub dilation: usize,
}

impl Default for HierarchicalConfig {
    fn default() -> Self {
        HierarchicalConfig {
            coarse_resolution: 32,
            band: 1.0,
            dilation: 1,
        }
    }
}

/// Values of one level: NaN where not evaluated.
struct Level {
    grid: GridSpec,
    values: Vec<Real>,
}

/// Extract the zero level set of `oracle` on `grid`, evaluating a coarse grid first and then,
/// level by level, only the cells that can hold the surface. Gives the mesh of
/// [`extract_dense`] (up to interpolation error) from far fewer evaluations; the returned
/// stats say how many.
pub fn extract_hierarchical(
    grid: &GridSpec,
    oracle: &dyn SdfOracle,
    config: &HierarchicalConfig,
) -> Result<(TriMesh, MeshingStats)> {
    grid.validate()?;
    if config.band.is_nan() || config.band < 0.0 || config.coarse_resolution < 2 {
        return Err(Error::InvalidArgument(
            "hierarchical meshing needs band >= 0 and a coarse resolution of at least 2".into(),
        ));
    }
    // Coarsest level: halve while even and above the requested coarse resolution.
    let mut coarse = grid.resolution;
    let mut levels = 1;
    while coarse.is_multiple_of(2) && coarse / 2 >= config.coarse_resolution {
        coarse /= 2;
        levels += 1;
    }
    if levels == 1 {
        return extract_dense(grid, oracle);
    }
    let dense_points = grid.point_count();
    let first = grid.with_resolution(coarse);
    let mut stats = MeshingStats::default();
    let values = evaluate_all(oracle, &crate::marching_cubes::dense::grid_points(&first))?;
    stats.evaluated_points = values.len();
    let mut level = Level {
        grid: first,
        values,
    };
    for _ in 1..levels {
        let active = active_cells(&level, config);
        let fine = level.grid.with_resolution(level.grid.resolution * 2);
        let nf = fine.points_per_axis();
        let nc = level.grid.points_per_axis();
        let mut values = vec![Real::NAN; nf * nf * nf];
        // Known values carry over to the even points of the finer grid.
        for k in 0..nc {
            for j in 0..nc {
                for i in 0..nc {
                    let v = level.values[(k * nc + j) * nc + i];
                    if !v.is_nan() {
                        values[((2 * k) * nf + 2 * j) * nf + 2 * i] = v;
                    }
                }
            }
        }
        // Points of the children of active cells still to evaluate.
        let cells = level.grid.resolution;
        let mut wanted = vec![false; nf * nf * nf];
        let mut todo: Vec<usize> = Vec::new();
        for k in 0..cells {
            for j in 0..cells {
                for i in 0..cells {
                    if !active[(k * cells + j) * cells + i] {
                        continue;
                    }
                    for dz in 0..3 {
                        for dy in 0..3 {
                            for dx in 0..3 {
                                let idx = ((2 * k + dz) * nf + 2 * j + dy) * nf + 2 * i + dx;
                                if values[idx].is_nan() && !wanted[idx] {
                                    wanted[idx] = true;
                                    todo.push(idx);
                                }
                            }
                        }
                    }
                }
            }
        }
        todo.sort_unstable();
        let points: Vec<Point3> = todo
            .iter()
            .map(|&idx| {
                let i = idx % nf;
                let j = (idx / nf) % nf;
                let k = idx / (nf * nf);
                fine.point(i, j, k)
            })
            .collect();
        let new_values = evaluate_all(oracle, &points)?;
        stats.evaluated_points += new_values.len();
        for (&idx, v) in todo.iter().zip(new_values) {
            values[idx] = v;
        }
        level = Level { grid: fine, values };
    }
    let mesh = polygonize_grid(&level.grid, &level.values);
    stats.resolution = grid.resolution;
    stats.dense_points = dense_points;
    stats.levels = levels;
    Ok((mesh, stats))
}

/// Cells of `level` to refine: fully evaluated, and with a sign change or a corner within the
/// band, or on the grid's border with a corner inside (meshing caps the surface there); then
/// dilated.
fn active_cells(level: &Level, config: &HierarchicalConfig) -> Vec<bool> {
    let r = level.grid.resolution;
    let n = level.grid.points_per_axis();
    let [hx, hy, hz] = level.grid.cell_size();
    let threshold = config.band * (hx * hx + hy * hy + hz * hz).sqrt();
    let mut active = vec![false; r * r * r];
    for k in 0..r {
        for j in 0..r {
            for i in 0..r {
                let mut neg = 0;
                let mut min_abs = Real::MAX;
                let mut known = true;
                for c in 0..8 {
                    let v =
                        level.values[((k + (c >> 2 & 1)) * n + j + (c >> 1 & 1)) * n + i + (c & 1)];
                    known &= !v.is_nan();
                    neg += (v < 0.0) as u32;
                    min_abs = min_abs.min(v.abs());
                }
                let border = i == 0 || j == 0 || k == 0 || i + 1 == r || j + 1 == r || k + 1 == r;
                if known && ((neg > 0 && (neg < 8 || border)) || min_abs < threshold) {
                    active[(k * r + j) * r + i] = true;
                }
            }
        }
    }
    if config.dilation == 0 {
        return active;
    }
    let d = config.dilation as isize;
    let mut dilated = active.clone();
    for k in 0..r {
        for j in 0..r {
            for i in 0..r {
                if !active[(k * r + j) * r + i] {
                    continue;
                }
                for dz in -d..=d {
                    for dy in -d..=d {
                        for dx in -d..=d {
                            let (x, y, z) = (i as isize + dx, j as isize + dy, k as isize + dz);
                            if x < 0
                                || y < 0
                                || z < 0
                                || x >= r as isize
                                || y >= r as isize
                                || z >= r as isize
                            {
                                continue;
                            }
                            dilated[(z as usize * r + y as usize) * r + x as usize] = true;
                        }
                    }
                }
            }
        }
    }
    dilated
}
