//! NumPy files: `.npy` point clouds (N×3, or N×6 with normals; f32 or f64) and `.npz`
//! archives of named f32 arrays.

use std::borrow::Cow;
use std::io::{Cursor, Read};
use std::path::{Path, PathBuf};

use npyz::WriterBuilder;
use npyz::npz::NpzWriter;
use npyz::{DType, NpyFile, TypeChar};

use crate::error::{Error, Result};
use crate::io::atomic::write_atomically;
use crate::math::{Point3, Real, Vector3};
use crate::shape::PointCloud;

/// Read any float array (f32 or f64) as f32, with its shape.
fn read_float_array<R: Read>(
    path: &Path,
    what: &str,
    npy: NpyFile<R>,
) -> Result<(Vec<u64>, Vec<Real>)> {
    let shape = npy.shape().to_vec();
    let data = match npy.dtype() {
        DType::Plain(ts) if ts.type_char() == TypeChar::Float && ts.size_field() == 4 => npy
            .into_vec::<f32>()
            .map_err(|e| Error::format(path, format!("{what}: {e}")))?,
        DType::Plain(ts) if ts.type_char() == TypeChar::Float && ts.size_field() == 8 => npy
            .into_vec::<f64>()
            .map_err(|e| Error::format(path, format!("{what}: {e}")))?
            .into_iter()
            .map(|v| v as Real)
            .collect(),
        other => {
            return Err(Error::format(
                path,
                format!(
                    "{what}: expected a float32 or float64 array, found dtype {}",
                    other.descr()
                ),
            ));
        }
    };
    let expected: u64 = shape.iter().product();
    if data.len() as u64 != expected {
        return Err(Error::format(
            path,
            format!(
                "{what}: {} values for shape {shape:?} (truncated?)",
                data.len()
            ),
        ));
    }
    Ok((shape, data))
}

fn rows_of_three(path: &Path, what: &str, shape: &[u64], data: &[Real]) -> Result<Vec<[Real; 3]>> {
    if shape.len() != 2 || shape[1] != 3 {
        return Err(Error::format(
            path,
            format!("{what}: expected an N×3 array, found shape {shape:?}"),
        ));
    }
    Ok(data.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect())
}

/// The `.npy` header-length field says how many header bytes follow; npyz allocates that many
/// before reading them, so check the claim against the bytes that are really there.
fn check_npy_prefix(path: &Path, what: &str, bytes: &[u8]) -> Result<()> {
    const MAGIC: &[u8] = b"\x93NUMPY";
    if bytes.len() < 10 || &bytes[..6] != MAGIC {
        return Err(Error::format(
            path,
            format!("{what}: not a valid .npy array (no \\x93NUMPY magic)"),
        ));
    }
    let (prefix, header) = match bytes[6] {
        1 => (10, u16::from_le_bytes([bytes[8], bytes[9]]) as usize),
        2 | 3 if bytes.len() >= 12 => (
            12,
            u32::from_le_bytes([bytes[8], bytes[9], bytes[10], bytes[11]]) as usize,
        ),
        v => {
            return Err(Error::format(
                path,
                format!("{what}: not a valid .npy array (unsupported version {v})"),
            ));
        }
    };
    if header > bytes.len() - prefix {
        return Err(Error::format(
            path,
            format!(
                "{what}: not a valid .npy array: the header claims {header} bytes but only {} \
                 follow (truncated?)",
                bytes.len() - prefix
            ),
        ));
    }
    Ok(())
}

/// Parse one `.npy` array held in `bytes` as f32, with its shape.
fn npy_array(path: &Path, what: &str, bytes: &[u8]) -> Result<(Vec<u64>, Vec<Real>)> {
    check_npy_prefix(path, what, bytes)?;
    let npy = NpyFile::new(bytes)
        .map_err(|e| Error::format(path, format!("{what}: not a valid .npy array: {e}")))?;
    read_float_array(path, what, npy)
}

/// Parse a `.npy` point cloud held in `bytes` (`path` names it in errors).
pub(crate) fn read_npy_cloud(
    path: &Path,
    bytes: &[u8],
) -> Result<(Vec<Point3>, Option<Vec<Vector3>>)> {
    if bytes.is_empty() {
        return Err(Error::format(path, "file is empty"));
    }
    let (shape, data) = npy_array(path, "array", bytes)?;
    if shape.len() != 2 || (shape[1] != 3 && shape[1] != 6) {
        return Err(Error::format(
            path,
            format!("expected an N×3 (or N×6 with normals) array, found shape {shape:?}"),
        ));
    }
    let cols = shape[1] as usize;
    let points = data
        .chunks_exact(cols)
        .map(|c| Point3::new(c[0], c[1], c[2]))
        .collect();
    let normals = (cols == 6).then(|| {
        data.chunks_exact(6)
            .map(|c| Vector3::new(c[3], c[4], c[5]))
            .collect()
    });
    Ok((points, normals))
}

/// Parse `points` and (when present) `normals` from an `.npz` archive held in `bytes`.
pub(crate) fn read_npz_cloud(
    path: &Path,
    bytes: &[u8],
) -> Result<(Vec<Point3>, Option<Vec<Vector3>>)> {
    let mut npz = Npz::from_bytes(path, bytes)?;
    let rows = |npz: &mut Npz<'_>, names: &[&str]| -> Result<Option<Vec<[Real; 3]>>> {
        for name in names {
            if let Some((shape, data)) = npz.array(name)? {
                return rows_of_three(path, name, &shape, &data).map(Some);
            }
        }
        Ok(None)
    };
    let points = rows(&mut npz, &["points", "surface_points"])?.ok_or_else(|| {
        Error::format(path, "archive has no 'points' (or 'surface_points') array")
    })?;
    let normals = rows(&mut npz, &["normals", "surface_normals"])?;
    Ok((
        points.into_iter().map(Point3::from).collect(),
        normals.map(|n| n.into_iter().map(Vector3::from).collect()),
    ))
}

/// Largest ratio of a zip entry's size to its compressed size that deflate can reach (about
/// 1032), with room: an entry that claims more is lying.
const MAX_DEFLATE_RATIO: u64 = 1100;

/// An `.npz` archive held in memory (its own bytes, or borrowed ones), read one named array at
/// a time.
pub struct Npz<'a> {
    path: PathBuf,
    /// The archive's size in bytes.
    len: u64,
    zip: zip::ZipArchive<Cursor<Cow<'a, [u8]>>>,
}

impl Npz<'static> {
    /// Read the archive at `path`.
    pub fn open(path: &Path) -> Result<Npz<'static>> {
        let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
        Npz::new(path, Cow::Owned(bytes))
    }
}

impl<'a> Npz<'a> {
    /// The archive held in `bytes` (`path` names it in errors).
    pub fn from_bytes(path: &Path, bytes: &'a [u8]) -> Result<Npz<'a>> {
        Npz::new(path, Cow::Borrowed(bytes))
    }

    fn new(path: &Path, bytes: Cow<'a, [u8]>) -> Result<Npz<'a>> {
        if bytes.is_empty() {
            return Err(Error::format(path, "file is empty"));
        }
        let len = bytes.len() as u64;
        let zip = zip::ZipArchive::new(Cursor::new(bytes))
            .map_err(|e| Error::format(path, format!("not a valid .npz file: {e}")))?;
        Ok(Npz {
            path: path.to_path_buf(),
            len,
            zip,
        })
    }

    /// The float array called `name` (f32 or f64, read as f32) with its shape, if the archive
    /// holds one.
    pub fn array(&mut self, name: &str) -> Result<Option<(Vec<u64>, Vec<Real>)>> {
        let path = &self.path;
        let limit = self.len;
        let mut entry = match self.zip.by_name(&format!("{name}.npy")) {
            Ok(e) => e,
            Err(zip::result::ZipError::FileNotFound) => return Ok(None),
            Err(e) => return Err(Error::format(path, format!("{name}: {e}"))),
        };
        let size = entry.size();
        if size > entry.compressed_size().saturating_mul(MAX_DEFLATE_RATIO) + 1024
            || entry.compressed_size() > limit
        {
            return Err(Error::format(
                path,
                format!(
                    "{name}: the archive claims {size} bytes from {} compressed (corrupt)",
                    entry.compressed_size()
                ),
            ));
        }
        let mut bytes = Vec::new();
        (&mut entry)
            .take(size)
            .read_to_end(&mut bytes)
            .map_err(|e| Error::format(path, format!("{name}: {e}")))?;
        npy_array(path, name, &bytes).map(Some)
    }
}

/// Read one named float array (any shape) from an `.npz` archive as f32.
pub fn read_npz_array(path: &Path, name: &str) -> Result<(Vec<u64>, Vec<Real>)> {
    Npz::open(path)?
        .array(name)?
        .ok_or_else(|| Error::format(path, format!("archive has no '{name}' array")))
}

/// A named f32 array for [`write_npz`].
pub struct NpzArray<'a> {
    /// The array's name in the archive.
    pub name: &'a str,
    /// Its shape (row-major).
    pub shape: Vec<u64>,
    /// Its values, `shape.iter().product()` of them.
    pub data: &'a [Real],
}

/// Write named f32 arrays into an `.npz` archive, atomically.
pub fn write_npz(path: &Path, arrays: &[NpzArray<'_>]) -> Result<()> {
    for a in arrays {
        let n: u64 = a.shape.iter().product();
        if n != a.data.len() as u64 {
            return Err(Error::InvalidArgument(format!(
                "array '{}' has {} values for shape {:?}",
                a.name,
                a.data.len(),
                a.shape
            )));
        }
    }
    write_atomically(path, |w| {
        let mut npz = NpzWriter::new(std::io::Cursor::new(Vec::new()));
        for a in arrays {
            // A fixed timestamp (1980-01-01): the same arrays give the same bytes.
            let options =
                zip::write::FileOptions::default().last_modified_time(zip::DateTime::default());
            let mut writer = npz
                .array::<f32>(a.name, options)?
                .default_dtype()
                .shape(&a.shape)
                .begin_nd()?;
            writer.extend(a.data.iter().copied())?;
            writer.finish()?;
        }
        let bytes = npz.zip_writer().finish()?.into_inner();
        std::io::Write::write_all(w, &bytes)
    })
}

/// Write a point cloud as `.npy`: N×3 f32, or N×6 when it has normals.
pub fn write_point_cloud_npy(path: &Path, cloud: &PointCloud) -> Result<()> {
    let cols = if cloud.normals.is_some() { 6 } else { 3 };
    let mut data = Vec::with_capacity(cloud.len() * cols);
    for (i, p) in cloud.points.iter().enumerate() {
        data.extend_from_slice(&[p.x, p.y, p.z]);
        if let Some(n) = &cloud.normals {
            data.extend_from_slice(&[n[i].x, n[i].y, n[i].z]);
        }
    }
    write_atomically(path, |w| {
        let mut writer = npyz::WriteOptions::<f32>::new()
            .default_dtype()
            .shape(&[cloud.len() as u64, cols as u64])
            .writer(w)
            .begin_nd()?;
        writer.extend(data.iter().copied())?;
        writer.finish()
    })
}
