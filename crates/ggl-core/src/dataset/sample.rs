use std::path::Path;

use crate::error::{Error, Result};
use crate::io::{Npz, NpzArray, write_npz};
use crate::math::{Point3, Real, Vector3};
use crate::shape::Normalization;

/// One shape's training data, all in its unit-sphere frame.
#[derive(Clone, Debug, PartialEq)]
pub struct TrainingSample {
    /// Area-weighted surface points.
    pub surface_points: Vec<Point3>,
    /// Their face normals.
    pub surface_normals: Vec<Vector3>,
    /// Uniform points in `[-1, 1]^3`.
    pub volume_points: Vec<Point3>,
    /// Signed distance at each volume point.
    pub volume_sdf: Vec<Real>,
    /// Surface points with Gaussian offsets.
    pub near_points: Vec<Point3>,
    /// Signed distance at each near-surface point.
    pub near_sdf: Vec<Real>,
    /// Points in the narrow gaps between the shape's parts, just outside its surface
    /// ([`crate::sampling::sample_narrow_near_surface`]); empty when none were made.
    pub gap_points: Vec<Point3>,
    /// Signed distance at each gap point.
    pub gap_sdf: Vec<Real>,
    /// Points in the shape's thin parts, just inside its surface; empty when none were made.
    pub thin_points: Vec<Point3>,
    /// Signed distance at each thin-part point.
    pub thin_sdf: Vec<Real>,
    /// The transform from the mesh's frame into the unit-sphere frame.
    pub normalization: Normalization,
}

fn flatten3<T: std::ops::Index<usize, Output = Real>>(v: &[T]) -> Vec<Real> {
    v.iter().flat_map(|p| [p[0], p[1], p[2]]).collect()
}

/// The array `name` of `npz`, which must be there.
fn array(npz: &mut Npz<'_>, path: &Path, name: &str) -> Result<(Vec<u64>, Vec<Real>)> {
    npz.array(name)?
        .ok_or_else(|| Error::format(path, format!("archive has no '{name}' array")))
}

fn rows3(npz: &mut Npz<'_>, path: &Path, name: &str) -> Result<Vec<[Real; 3]>> {
    let (shape, data) = array(npz, path, name)?;
    as_rows3(path, name, &shape, &data)
}

/// The N×3 array `name` (read from `path`) as rows.
fn as_rows3(path: &Path, name: &str, shape: &[u64], data: &[Real]) -> Result<Vec<[Real; 3]>> {
    if shape.len() != 2 || shape[1] != 3 {
        return Err(Error::format(
            path,
            format!("{name}: expected N×3, found {shape:?}"),
        ));
    }
    Ok(data.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect())
}

impl TrainingSample {
    /// Write as `.npz` with the arrays `surface_points`, `surface_normals`, `volume_points`,
    /// `volume_sdf`, `near_points`, `near_sdf` (f32), `center` (3), `scale` (1), and
    /// `gap_points`, `gap_sdf`, `thin_points`, `thin_sdf` when there are such points.
    pub fn write_npz(&self, path: &Path) -> Result<()> {
        let sp = flatten3(
            &self
                .surface_points
                .iter()
                .map(|p| p.coords)
                .collect::<Vec<_>>(),
        );
        let sn = flatten3(&self.surface_normals);
        let vp = flatten3(
            &self
                .volume_points
                .iter()
                .map(|p| p.coords)
                .collect::<Vec<_>>(),
        );
        let np = flatten3(
            &self
                .near_points
                .iter()
                .map(|p| p.coords)
                .collect::<Vec<_>>(),
        );
        let gp = flatten3(&self.gap_points.iter().map(|p| p.coords).collect::<Vec<_>>());
        let tp = flatten3(
            &self
                .thin_points
                .iter()
                .map(|p| p.coords)
                .collect::<Vec<_>>(),
        );
        let c = [
            self.normalization.center.x,
            self.normalization.center.y,
            self.normalization.center.z,
        ];
        let s = [self.normalization.scale];
        let rows = |v: &[Real]| vec![(v.len() / 3) as u64, 3];
        let mut arrays = vec![
            NpzArray {
                name: "surface_points",
                shape: rows(&sp),
                data: &sp,
            },
            NpzArray {
                name: "surface_normals",
                shape: rows(&sn),
                data: &sn,
            },
            NpzArray {
                name: "volume_points",
                shape: rows(&vp),
                data: &vp,
            },
            NpzArray {
                name: "volume_sdf",
                shape: vec![self.volume_sdf.len() as u64],
                data: &self.volume_sdf,
            },
            NpzArray {
                name: "near_points",
                shape: rows(&np),
                data: &np,
            },
            NpzArray {
                name: "near_sdf",
                shape: vec![self.near_sdf.len() as u64],
                data: &self.near_sdf,
            },
            NpzArray {
                name: "center",
                shape: vec![3],
                data: &c,
            },
            NpzArray {
                name: "scale",
                shape: vec![1],
                data: &s,
            },
        ];
        let optional = [
            ("gap_points", "gap_sdf", &gp, &self.gap_sdf),
            ("thin_points", "thin_sdf", &tp, &self.thin_sdf),
        ];
        for (points, sdf, p, d) in optional {
            if !d.is_empty() {
                arrays.push(NpzArray {
                    name: points,
                    shape: rows(p),
                    data: p,
                });
                arrays.push(NpzArray {
                    name: sdf,
                    shape: vec![d.len() as u64],
                    data: d,
                });
            }
        }
        write_npz(path, &arrays)
    }

    /// Read what [`TrainingSample::write_npz`] wrote.
    pub fn read_npz(path: &Path) -> Result<Self> {
        let mut npz = Npz::open(path)?;
        let npz = &mut npz;
        let pts = |npz: &mut Npz<'_>, name| -> Result<Vec<Point3>> {
            Ok(rows3(npz, path, name)?
                .into_iter()
                .map(Point3::from)
                .collect())
        };
        let (_, volume_sdf) = array(npz, path, "volume_sdf")?;
        let (_, near_sdf) = array(npz, path, "near_sdf")?;
        let (_, c) = array(npz, path, "center")?;
        let (_, s) = array(npz, path, "scale")?;
        // The gap and thin-part points are optional: files prepared without them read as none.
        let mut optional = |points: &str, sdf: &str| -> Result<(Vec<Point3>, Vec<Real>)> {
            let p = match npz.array(points)? {
                Some((shape, data)) => as_rows3(path, points, &shape, &data)?
                    .into_iter()
                    .map(Point3::from)
                    .collect(),
                None => Vec::new(),
            };
            let d = npz.array(sdf)?.map(|(_, v)| v).unwrap_or_default();
            Ok((p, d))
        };
        let (gap_points, gap_sdf) = optional("gap_points", "gap_sdf")?;
        let (thin_points, thin_sdf) = optional("thin_points", "thin_sdf")?;
        if c.len() != 3 || s.len() != 1 {
            return Err(Error::format(path, "center must have 3 values and scale 1"));
        }
        let sample = TrainingSample {
            surface_points: pts(npz, "surface_points")?,
            surface_normals: rows3(npz, path, "surface_normals")?
                .into_iter()
                .map(Vector3::from)
                .collect(),
            volume_points: pts(npz, "volume_points")?,
            volume_sdf,
            near_points: pts(npz, "near_points")?,
            near_sdf,
            gap_points,
            gap_sdf,
            thin_points,
            thin_sdf,
            normalization: Normalization {
                center: Vector3::new(c[0], c[1], c[2]),
                scale: s[0],
            },
        };
        if sample.surface_points.len() != sample.surface_normals.len()
            || sample.volume_points.len() != sample.volume_sdf.len()
            || sample.near_points.len() != sample.near_sdf.len()
            || sample.gap_points.len() != sample.gap_sdf.len()
            || sample.thin_points.len() != sample.thin_sdf.len()
        {
            return Err(Error::format(path, "array lengths do not match"));
        }
        Ok(sample)
    }
}
