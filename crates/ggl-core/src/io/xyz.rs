//! XYZ text point clouds: `x y z [nx ny nz]` per line; `#` starts a comment.

use std::io::Write;
use std::path::Path;

use crate::error::{Error, Result};
use crate::io::atomic::write_atomically;
use crate::math::{Point3, Vector3};
use crate::shape::PointCloud;

/// Parse XYZ text held in `bytes` (`path` names it in errors).
pub(crate) fn read_xyz(path: &Path, bytes: &[u8]) -> Result<(Vec<Point3>, Option<Vec<Vector3>>)> {
    let text = std::str::from_utf8(bytes).map_err(|e| {
        Error::format(
            path,
            format!(
                "not a text file (invalid UTF-8 at byte {})",
                e.valid_up_to()
            ),
        )
    })?;
    let mut points = Vec::new();
    let mut normals = Vec::new();
    let mut columns = None;
    for (lineno, line) in text.lines().enumerate() {
        let line = line.split('#').next().unwrap_or("").trim();
        if line.is_empty() {
            continue;
        }
        let values: Vec<f32> = line
            .split(|c: char| c.is_whitespace() || c == ',')
            .filter(|s| !s.is_empty())
            .map(|s| s.parse::<f32>())
            .collect::<std::result::Result<_, _>>()
            .map_err(|e| Error::format(path, format!("line {}: {e}", lineno + 1)))?;
        if values.len() != 3 && values.len() != 6 {
            return Err(Error::format(
                path,
                format!(
                    "line {}: expected 3 (x y z) or 6 (x y z nx ny nz) numbers, found {}",
                    lineno + 1,
                    values.len()
                ),
            ));
        }
        match columns {
            None => columns = Some(values.len()),
            Some(c) if c != values.len() => {
                return Err(Error::format(
                    path,
                    format!(
                        "line {}: {} numbers where earlier lines have {c}",
                        lineno + 1,
                        values.len()
                    ),
                ));
            }
            _ => {}
        }
        points.push(Point3::new(values[0], values[1], values[2]));
        if values.len() == 6 {
            normals.push(Vector3::new(values[3], values[4], values[5]));
        }
    }
    if points.is_empty() {
        return Err(Error::format(path, "file holds no points"));
    }
    Ok((points, (columns == Some(6)).then_some(normals)))
}

/// Write a point cloud as XYZ text (with normals when it has them).
pub fn write_point_cloud_xyz(path: &Path, cloud: &PointCloud) -> Result<()> {
    write_atomically(path, |w| {
        for (i, p) in cloud.points.iter().enumerate() {
            match &cloud.normals {
                Some(n) => writeln!(
                    w,
                    "{} {} {} {} {} {}",
                    p.x, p.y, p.z, n[i].x, n[i].y, n[i].z
                )?,
                None => writeln!(w, "{} {} {}", p.x, p.y, p.z)?,
            }
        }
        w.flush()
    })
}
