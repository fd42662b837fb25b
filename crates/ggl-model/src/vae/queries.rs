//! The query tokens of the VAE's encoder: farthest points of the input cloud.

use ggl_core::math::Point3;
use ggl_core::sampling::farthest_point_sampling;

use crate::Result;

/// Farthest-point query tokens of an input cloud, flat (none for `tokens` 0). The walk starts at the point farthest
/// from the centroid, so the queries (and the encoding) do not depend on the points' order.
pub fn fps_queries(input: &[Point3], tokens: usize) -> Result<Vec<f32>> {
    if tokens == 0 {
        return Ok(Vec::new());
    }
    let n = input.len().max(1) as f32;
    let centroid = input
        .iter()
        .fold(Point3::origin().coords, |a, p| a + p.coords)
        / n;
    let start = input
        .iter()
        .enumerate()
        .max_by(|a, b| {
            (a.1.coords - centroid)
                .norm_squared()
                .total_cmp(&(b.1.coords - centroid).norm_squared())
        })
        .map_or(0, |(i, _)| i);
    let idx = farthest_point_sampling(input, tokens, start)?;
    Ok(idx
        .into_iter()
        .flat_map(|i| [input[i].x, input[i].y, input[i].z])
        .collect())
}
