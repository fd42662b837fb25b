use crate::error::{Error, Result};
use crate::math::{Point3, Real};

/// Indices of `m` points of `points` chosen by farthest-point sampling, starting from
/// `points[start]`: each next point is the one farthest from all chosen so far.
pub fn farthest_point_sampling(points: &[Point3], m: usize, start: usize) -> Result<Vec<usize>> {
    if m > points.len() {
        return Err(Error::InvalidGeometry(format!(
            "farthest-point sampling asked for {m} points out of only {}",
            points.len()
        )));
    }
    if m == 0 {
        return Ok(Vec::new());
    }
    if start >= points.len() {
        return Err(Error::InvalidArgument(format!(
            "start index {start} out of range for {} points",
            points.len()
        )));
    }
    let mut chosen = Vec::with_capacity(m);
    let mut dist = vec![Real::MAX; points.len()];
    let mut current = start;
    for _ in 0..m {
        chosen.push(current);
        let c = points[current];
        let mut best = (0usize, -1.0);
        for (i, (p, d)) in points.iter().zip(dist.iter_mut()).enumerate() {
            let d2 = (p - c).norm_squared();
            if d2 < *d {
                *d = d2;
            }
            if *d > best.1 {
                best = (i, *d);
            }
        }
        current = best.0;
    }
    Ok(chosen)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn picks_spread_out_points() {
        let pts: Vec<Point3> = (0..101)
            .map(|i| Point3::new(i as f32 / 100.0, 0.0, 0.0))
            .collect();
        let idx = farthest_point_sampling(&pts, 3, 0).unwrap();
        assert_eq!(idx, vec![0, 100, 50]);
        assert!(farthest_point_sampling(&pts, 200, 0).is_err());
    }
}
