//! PLY through ply-rs: ascii and binary (both endiannesses) in, ascii or binary out.

use std::io::Write;
use std::path::Path;

use ply_rs::parser::Parser;
use ply_rs::ply::{DefaultElement, Encoding, Property, PropertyAccess};

use crate::error::{Error, Result};
use crate::io::atomic::write_atomically;
use crate::math::{Point3, Real, Vector3};
use crate::shape::{PointCloud, TriMesh};

/// How a PLY file is encoded when ggl writes one.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum PlyEncoding {
    /// Human-readable text.
    Ascii,
    /// Binary, little endian (the default: compact and fast).
    #[default]
    BinaryLittleEndian,
    /// Binary, big endian.
    BinaryBigEndian,
}

#[derive(Default)]
struct PlyVertex {
    p: [f64; 3],
    n: [f64; 3],
}

fn scalar(p: &Property) -> Option<f64> {
    Some(match *p {
        Property::Char(v) => v as f64,
        Property::UChar(v) => v as f64,
        Property::Short(v) => v as f64,
        Property::UShort(v) => v as f64,
        Property::Int(v) => v as f64,
        Property::UInt(v) => v as f64,
        Property::Float(v) => v as f64,
        Property::Double(v) => v,
        _ => return None,
    })
}

impl PropertyAccess for PlyVertex {
    fn new() -> Self {
        Self::default()
    }
    fn set_property(&mut self, name: String, property: Property) {
        let Some(v) = scalar(&property) else { return };
        let slot = match name.as_str() {
            "x" => &mut self.p[0],
            "y" => &mut self.p[1],
            "z" => &mut self.p[2],
            "nx" => &mut self.n[0],
            "ny" => &mut self.n[1],
            "nz" => &mut self.n[2],
            _ => return,
        };
        *slot = v;
    }
}

#[derive(Default)]
struct PlyFace {
    indices: Vec<i64>,
}

impl PropertyAccess for PlyFace {
    fn new() -> Self {
        Self::default()
    }
    fn set_property(&mut self, name: String, property: Property) {
        if name != "vertex_indices" && name != "vertex_index" {
            return;
        }
        self.indices = match property {
            Property::ListChar(v) => v.into_iter().map(i64::from).collect(),
            Property::ListUChar(v) => v.into_iter().map(i64::from).collect(),
            Property::ListShort(v) => v.into_iter().map(i64::from).collect(),
            Property::ListUShort(v) => v.into_iter().map(i64::from).collect(),
            Property::ListInt(v) => v.into_iter().map(i64::from).collect(),
            Property::ListUInt(v) => v.into_iter().map(i64::from).collect(),
            _ => return,
        };
    }
}

/// What a PLY file holds, as ggl reads it.
pub(crate) struct PlyContent {
    pub points: Vec<Point3>,
    pub normals: Option<Vec<Vector3>>,
    /// Polygons (any number of corners), as read.
    pub faces: Vec<Vec<i64>>,
    pub has_face_element: bool,
}

/// The fewest bytes one record of `def` takes: binary, the sizes of its scalars and of its
/// lists' length fields; text, one character per property and a line end.
fn min_record_bytes(def: &ply_rs::ply::ElementDef, encoding: Encoding) -> usize {
    use ply_rs::ply::{PropertyType, ScalarType};
    let size = |t: &ScalarType| match t {
        ScalarType::Char | ScalarType::UChar => 1,
        ScalarType::Short | ScalarType::UShort => 2,
        ScalarType::Int | ScalarType::UInt | ScalarType::Float => 4,
        ScalarType::Double => 8,
    };
    match encoding {
        Encoding::Ascii => 2 * def.properties.len(),
        _ => def
            .properties
            .values()
            .map(|p| match &p.data_type {
                PropertyType::Scalar(t) => size(t),
                PropertyType::List(len, _) => size(len),
            })
            .sum(),
    }
}

/// ply-rs's header grammar panics on a count that does not fit 64 bits: refuse those first.
fn check_header_numbers(path: &Path, bytes: &[u8]) -> Result<()> {
    for line in bytes.split(|&b| b == b'\n') {
        let text = line.trim_ascii();
        if text == b"end_header" {
            break;
        }
        if text.starts_with(b"comment") || text.starts_with(b"obj_info") {
            continue;
        }
        for run in text
            .split(|b| !b.is_ascii_digit())
            .filter(|r| !r.is_empty())
        {
            if std::str::from_utf8(run)
                .ok()
                .and_then(|r| r.parse::<u64>().ok())
                .is_none()
            {
                return Err(Error::format(
                    path,
                    format!(
                        "not a valid PLY file: the header line '{}' holds a number out of range",
                        String::from_utf8_lossy(&text[..text.len().min(80)])
                    ),
                ));
            }
        }
    }
    Ok(())
}

/// Parse a PLY file held in `bytes` (`path` names it in errors).
pub(crate) fn read_ply(path: &Path, bytes: &[u8]) -> Result<PlyContent> {
    if bytes.is_empty() {
        return Err(Error::format(path, "file is empty"));
    }
    check_header_numbers(path, bytes)?;
    let mut r = bytes;
    let bad = |e: std::io::Error| Error::format(path, format!("not a valid PLY file: {e}"));
    let header = Parser::<DefaultElement>::new()
        .read_header(&mut r)
        .map_err(bad)?;
    let vparser = Parser::<PlyVertex>::new();
    let fparser = Parser::<PlyFace>::new();
    let oparser = Parser::<DefaultElement>::new();
    let mut content = PlyContent {
        points: Vec::new(),
        normals: None,
        faces: Vec::new(),
        has_face_element: false,
    };
    let mut vertex_seen = false;
    for (name, def) in &header.elements {
        // Every record takes some bytes: a count the rest of the file cannot hold is an error,
        // before anything is allocated for it (and an element without properties, which would
        // take none, is refused).
        let record = min_record_bytes(def, header.encoding);
        if def.count > 0 && (record == 0 || def.count > r.len() / record) {
            return Err(Error::format(
                path,
                format!(
                    "the header declares {} {name} elements but the {} bytes after it cannot \
                     hold them (truncated or malformed)",
                    def.count,
                    r.len()
                ),
            ));
        }
        let truncated = |e: std::io::Error| {
            Error::format(
                path,
                format!(
                    "cannot read the {} {name} elements the header declares (truncated or malformed): {e}",
                    def.count
                ),
            )
        };
        match name.as_str() {
            "vertex" => {
                vertex_seen = true;
                for axis in ["x", "y", "z"] {
                    if !def.properties.contains_key(axis) {
                        return Err(Error::format(
                            path,
                            format!("vertex element has no '{axis}' property"),
                        ));
                    }
                }
                let verts = vparser
                    .read_payload_for_element(&mut r, def, &header)
                    .map_err(truncated)?;
                let with_normals = ["nx", "ny", "nz"]
                    .iter()
                    .all(|k| def.properties.contains_key(*k));
                content.points = verts
                    .iter()
                    .map(|v| Point3::new(v.p[0] as Real, v.p[1] as Real, v.p[2] as Real))
                    .collect();
                if with_normals {
                    content.normals = Some(
                        verts
                            .iter()
                            .map(|v| Vector3::new(v.n[0] as Real, v.n[1] as Real, v.n[2] as Real))
                            .collect(),
                    );
                }
            }
            "face" => {
                content.has_face_element = true;
                if !def.properties.contains_key("vertex_indices")
                    && !def.properties.contains_key("vertex_index")
                {
                    return Err(Error::format(
                        path,
                        "face element has neither 'vertex_indices' nor 'vertex_index'",
                    ));
                }
                let faces = fparser
                    .read_payload_for_element(&mut r, def, &header)
                    .map_err(truncated)?;
                content.faces = faces.into_iter().map(|f| f.indices).collect();
            }
            _ => {
                oparser
                    .read_payload_for_element(&mut r, def, &header)
                    .map_err(truncated)?;
            }
        }
    }
    if !vertex_seen {
        return Err(Error::format(path, "PLY file has no vertex element"));
    }
    Ok(content)
}

/// ply-rs 0.1.3 writes a binary list's length as the element count (a bug), so ggl writes
/// PLY itself: a header, then the vertex and face records.
fn write_ply_data(
    path: &Path,
    encoding: PlyEncoding,
    points: &[Point3],
    normals: Option<&[Vector3]>,
    quality: Option<&[Real]>,
    faces: Option<&[[u32; 3]]>,
) -> Result<()> {
    let format = match encoding {
        PlyEncoding::Ascii => "ascii",
        PlyEncoding::BinaryLittleEndian => "binary_little_endian",
        PlyEncoding::BinaryBigEndian => "binary_big_endian",
    };
    let mut header = format!(
        "ply\nformat {format} 1.0\ncomment written by ggl\nelement vertex {}\n\
         property float x\nproperty float y\nproperty float z\n",
        points.len()
    );
    if normals.is_some() {
        header.push_str("property float nx\nproperty float ny\nproperty float nz\n");
    }
    if quality.is_some() {
        header.push_str("property float quality\n");
    }
    if let Some(f) = faces {
        header.push_str(&format!(
            "element face {}\nproperty list uchar int vertex_indices\n",
            f.len()
        ));
    }
    header.push_str("end_header\n");
    write_atomically(path, |w| {
        w.write_all(header.as_bytes())?;
        let f32_bytes = |v: f32| match encoding {
            PlyEncoding::BinaryBigEndian => v.to_be_bytes(),
            _ => v.to_le_bytes(),
        };
        let i32_bytes = |v: i32| match encoding {
            PlyEncoding::BinaryBigEndian => v.to_be_bytes(),
            _ => v.to_le_bytes(),
        };
        for (i, p) in points.iter().enumerate() {
            let mut row = vec![p.x, p.y, p.z];
            if let Some(n) = normals {
                row.extend_from_slice(&[n[i].x, n[i].y, n[i].z]);
            }
            if let Some(q) = quality {
                row.push(q[i]);
            }
            if encoding == PlyEncoding::Ascii {
                let text: Vec<String> = row.iter().map(|v| v.to_string()).collect();
                writeln!(w, "{}", text.join(" "))?;
            } else {
                for v in row {
                    w.write_all(&f32_bytes(v))?;
                }
            }
        }
        for t in faces.unwrap_or(&[]) {
            if encoding == PlyEncoding::Ascii {
                writeln!(w, "3 {} {} {}", t[0], t[1], t[2])?;
            } else {
                w.write_all(&[3u8])?;
                for &v in t {
                    w.write_all(&i32_bytes(v as i32))?;
                }
            }
        }
        w.flush()
    })
}

/// Write a triangle mesh as PLY.
pub fn write_mesh_ply(path: &Path, mesh: &TriMesh, encoding: PlyEncoding) -> Result<()> {
    write_ply_data(
        path,
        encoding,
        &mesh.vertices,
        None,
        None,
        Some(&mesh.triangles),
    )
}

/// Write a triangle mesh as PLY with a per-vertex scalar `quality` property (as MeshLab
/// colours it), binary little endian.
pub fn write_mesh_ply_with_quality(path: &Path, mesh: &TriMesh, quality: &[Real]) -> Result<()> {
    if quality.len() != mesh.vertices.len() {
        return Err(Error::InvalidArgument(format!(
            "{} quality values for {} vertices",
            quality.len(),
            mesh.vertices.len()
        )));
    }
    write_ply_data(
        path,
        PlyEncoding::BinaryLittleEndian,
        &mesh.vertices,
        None,
        Some(quality),
        Some(&mesh.triangles),
    )
}

/// Write a point cloud (with its normals, if any) as PLY.
pub fn write_point_cloud_ply(path: &Path, cloud: &PointCloud, encoding: PlyEncoding) -> Result<()> {
    write_ply_data(
        path,
        encoding,
        &cloud.points,
        cloud.normals.as_deref(),
        None,
        None,
    )
}
