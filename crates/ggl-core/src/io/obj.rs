//! Wavefront OBJ: read with tobj, written by hand (`v` and `f` lines).

use std::io::Write;
use std::path::Path;

use crate::error::{Error, Result};
use crate::io::atomic::write_atomically;
use crate::math::{Point3, Vector3};
use crate::shape::TriMesh;

/// Vertices, optional normals (one per vertex) and triangles of every model in an OBJ file,
/// merged into one mesh. Polygons are triangulated.
/// Positions, optional per-vertex normals, and triangles (indices not yet checked).
pub(crate) type ObjContent = (Vec<Point3>, Option<Vec<Vector3>>, Vec<[i64; 3]>);

/// Parse OBJ text held in `bytes` (`path` names it in errors).
pub(crate) fn read_obj(path: &Path, bytes: &[u8]) -> Result<ObjContent> {
    if bytes.is_empty() {
        return Err(Error::format(path, "file is empty"));
    }
    let options = tobj::LoadOptions {
        triangulate: true,
        single_index: true,
        ignore_points: true,
        ignore_lines: true,
    };
    // Materials are irrelevant to geometry: no .mtl is opened.
    let (models, _) = tobj::load_obj_buf(&mut &bytes[..], &options, |_| {
        Ok((Vec::new(), Default::default()))
    })
    .map_err(|e| Error::format(path, format!("not a valid OBJ file: {e}")))?;
    let mut points = Vec::new();
    let mut normals = Vec::new();
    let mut faces = Vec::new();
    let mut all_have_normals = true;
    for m in &models {
        let mesh = &m.mesh;
        let base = points.len() as i64;
        if mesh.positions.len() % 3 != 0 {
            return Err(Error::format(path, "vertex positions are not triples"));
        }
        points.extend(
            mesh.positions
                .chunks_exact(3)
                .map(|c| Point3::new(c[0], c[1], c[2])),
        );
        if mesh.normals.len() == mesh.positions.len() {
            normals.extend(
                mesh.normals
                    .chunks_exact(3)
                    .map(|c| Vector3::new(c[0], c[1], c[2])),
            );
        } else {
            all_have_normals = false;
        }
        faces.extend(
            mesh.indices
                .chunks_exact(3)
                .map(|c| [base + c[0] as i64, base + c[1] as i64, base + c[2] as i64]),
        );
    }
    if points.is_empty() {
        return Err(Error::format(path, "OBJ file has no vertices"));
    }
    let normals = (all_have_normals && !normals.is_empty()).then_some(normals);
    Ok((points, normals, faces))
}

/// Write a triangle mesh as OBJ.
pub fn write_mesh_obj(path: &Path, mesh: &TriMesh) -> Result<()> {
    write_atomically(path, |w| {
        writeln!(w, "# written by ggl")?;
        for v in &mesh.vertices {
            writeln!(w, "v {} {} {}", v.x, v.y, v.z)?;
        }
        for t in &mesh.triangles {
            writeln!(w, "f {} {} {}", t[0] + 1, t[1] + 1, t[2] + 1)?;
        }
        w.flush()
    })
}
