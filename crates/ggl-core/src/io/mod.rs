//! Reading and writing meshes and point clouds: PLY, OBJ, XYZ, NPY and NPZ.
//!
//! Every writer is atomic: bytes go to a temporary file that is renamed into place only when
//! complete. Every reader validates what it read (finite coordinates, indices in range) and
//! names the file in its errors.

mod atomic;
mod npy;
mod obj;
mod ply;
mod xyz;

use std::path::Path;

pub use atomic::{write_atomically, write_bytes_atomically, write_json_atomically};
pub use npy::{Npz, NpzArray, read_npz_array, write_npz, write_point_cloud_npy};
pub use obj::write_mesh_obj;
pub use ply::{PlyEncoding, write_mesh_ply, write_mesh_ply_with_quality, write_point_cloud_ply};
pub use xyz::write_point_cloud_xyz;

use crate::error::{Error, Result};
use crate::math::{Point3, Vector3};
use crate::shape::{PointCloud, TriMesh};

const MESH_TYPES: &str = ".ply, .obj";
const CLOUD_TYPES: &str = ".ply, .obj, .xyz, .txt, .pts, .npy, .npz";

fn extension(path: &Path) -> String {
    path.extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_ascii_lowercase()
}

/// Whether ggl can read `path` as a mesh, judged by its extension.
pub fn is_mesh_file(path: &Path) -> bool {
    matches!(extension(path).as_str(), "ply" | "obj")
}

/// A file's geometry: a mesh when it has faces, otherwise points.
#[derive(Clone, Debug)]
pub enum Shape {
    /// A triangle mesh.
    Mesh(TriMesh),
    /// A point cloud.
    Points(PointCloud),
}

/// Split polygons into triangle fans, checking every index against `n_vertices`.
fn triangulate(polygons: &[Vec<i64>], n_vertices: usize) -> Result<Vec<[u32; 3]>> {
    let mut tris = Vec::with_capacity(polygons.len());
    for (f, poly) in polygons.iter().enumerate() {
        if poly.len() < 3 {
            return Err(Error::InvalidGeometry(format!(
                "face {f} has {} corners; a face needs at least 3",
                poly.len()
            )));
        }
        if let Some(&bad) = poly.iter().find(|&&v| v < 0 || v as usize >= n_vertices) {
            return Err(Error::InvalidGeometry(format!(
                "face {f} refers to vertex {bad} but the mesh has {n_vertices} vertices"
            )));
        }
        for k in 1..poly.len() - 1 {
            tris.push([poly[0] as u32, poly[k] as u32, poly[k + 1] as u32]);
        }
    }
    Ok(tris)
}

/// The bytes of the file at `path`.
fn read_bytes(path: &Path) -> Result<Vec<u8>> {
    std::fs::read(path).map_err(|e| Error::io(path, e))
}

/// Read a file as a mesh if it has faces, else as a point cloud.
pub fn read_shape(path: &Path) -> Result<Shape> {
    if !matches!(extension(path).as_str(), "ply" | "obj") {
        return read_point_cloud(path).map(Shape::Points);
    }
    read_shape_bytes(path, &read_bytes(path)?)
}

/// [`read_shape`] on the content of a file held in memory: `path`'s extension says the format
/// and errors name it.
pub fn read_shape_bytes(path: &Path, bytes: &[u8]) -> Result<Shape> {
    match extension(path).as_str() {
        "ply" => {
            let c = ply::read_ply(path, bytes)?;
            if c.has_face_element && !c.faces.is_empty() {
                let tris = triangulate(&c.faces, c.points.len()).map_err(|e| e.in_file(path))?;
                TriMesh::new(c.points, tris)
                    .map(Shape::Mesh)
                    .map_err(|e| e.in_file(path))
            } else {
                cloud(path, c.points, c.normals).map(Shape::Points)
            }
        }
        "obj" => {
            let (points, normals, faces) = obj::read_obj(path, bytes)?;
            if faces.is_empty() {
                cloud(path, points, normals).map(Shape::Points)
            } else {
                let polys: Vec<Vec<i64>> = faces.iter().map(|f| f.to_vec()).collect();
                let tris = triangulate(&polys, points.len()).map_err(|e| e.in_file(path))?;
                TriMesh::new(points, tris)
                    .map(Shape::Mesh)
                    .map_err(|e| e.in_file(path))
            }
        }
        _ => read_point_cloud_bytes(path, bytes).map(Shape::Points),
    }
}

/// Read a triangle mesh from a PLY or OBJ file.
pub fn read_mesh(path: &Path) -> Result<TriMesh> {
    if !is_mesh_file(path) {
        return Err(Error::UnsupportedFormat {
            path: path.into(),
            expected: MESH_TYPES,
        });
    }
    match read_shape(path)? {
        Shape::Mesh(m) => Ok(m),
        Shape::Points(_) => Err(Error::format(
            path,
            "file has no faces: it is a point cloud, not a mesh",
        )),
    }
}

fn cloud(path: &Path, points: Vec<Point3>, normals: Option<Vec<Vector3>>) -> Result<PointCloud> {
    if points.is_empty() {
        return Err(Error::format(path, "file holds no points"));
    }
    PointCloud::new(points, normals).map_err(|e| e.in_file(path))
}

/// Read a point cloud: PLY (vertices, with normals when present), OBJ (vertices), XYZ text,
/// NPY (N×3 or N×6, f32 or f64) or NPZ (`points` and optional `normals`).
pub fn read_point_cloud(path: &Path) -> Result<PointCloud> {
    if !matches!(
        extension(path).as_str(),
        "ply" | "obj" | "xyz" | "txt" | "pts" | "npy" | "npz"
    ) {
        return Err(Error::UnsupportedFormat {
            path: path.into(),
            expected: CLOUD_TYPES,
        });
    }
    read_point_cloud_bytes(path, &read_bytes(path)?)
}

/// [`read_point_cloud`] on the content of a file held in memory: `path`'s extension says the
/// format and errors name it.
pub fn read_point_cloud_bytes(path: &Path, bytes: &[u8]) -> Result<PointCloud> {
    let (points, normals) = match extension(path).as_str() {
        "ply" => {
            let c = ply::read_ply(path, bytes)?;
            (c.points, c.normals)
        }
        "obj" => {
            let (p, n, _) = obj::read_obj(path, bytes)?;
            (p, n)
        }
        "xyz" | "txt" | "pts" => xyz::read_xyz(path, bytes)?,
        "npy" => npy::read_npy_cloud(path, bytes)?,
        "npz" => npy::read_npz_cloud(path, bytes)?,
        _ => {
            return Err(Error::UnsupportedFormat {
                path: path.into(),
                expected: CLOUD_TYPES,
            });
        }
    };
    cloud(path, points, normals)
}

/// Write a mesh as PLY (binary little endian) or OBJ, chosen by the extension.
pub fn write_mesh(path: &Path, mesh: &TriMesh) -> Result<()> {
    match extension(path).as_str() {
        "ply" => write_mesh_ply(path, mesh, PlyEncoding::default()),
        "obj" => write_mesh_obj(path, mesh),
        _ => Err(Error::UnsupportedFormat {
            path: path.into(),
            expected: MESH_TYPES,
        }),
    }
}

/// Write a point cloud as PLY, XYZ text or NPY, chosen by the extension.
pub fn write_point_cloud(path: &Path, cloud: &PointCloud) -> Result<()> {
    match extension(path).as_str() {
        "ply" => write_point_cloud_ply(path, cloud, PlyEncoding::default()),
        "xyz" | "txt" | "pts" => write_point_cloud_xyz(path, cloud),
        "npy" => write_point_cloud_npy(path, cloud),
        _ => Err(Error::UnsupportedFormat {
            path: path.into(),
            expected: ".ply, .xyz, .npy",
        }),
    }
}
