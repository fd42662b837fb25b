//! The shapes of a benchmark: ggl's own test split (`ggl data synth --split test`, scanned
//! here), any folder of meshes (scanned here), or the layout in which the paper's authors
//! published theirs (scans given).

use std::path::{Path, PathBuf};

use ggl_core::io::{is_mesh_file, read_mesh, read_point_cloud};
use ggl_core::synth::{INDEX_FILE, SynthIndex};
use ggl_core::{PointCloud, TriMesh};
use serde_json::Value;

use crate::{BenchError, Result};

/// What a reconstruction is compared with.
#[derive(Clone, Debug)]
pub enum GroundTruth {
    /// A mesh: metric points are sampled on it with face normals.
    Mesh(TriMesh),
    /// Points with normals, as given.
    Points(PointCloud),
}

/// One shape of a benchmark.
#[derive(Clone, Debug)]
pub struct BenchShape {
    /// Its name (the file stem, or the authors' `model_id`).
    pub id: String,
    /// Its category (`chair`, `table`, `airplane`, `car`, or the class id when unknown).
    pub category: String,
    /// The ground truth.
    pub gt: GroundTruth,
    /// The scan, when the data set brings one (the authors' layout); otherwise ggl scans
    /// the ground-truth mesh.
    pub scan: Option<PointCloud>,
}

/// Which layout a data folder has.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Layout {
    /// `index.json` of `ggl data synth` with meshes under `<category>/`.
    Ggl,
    /// `datalist.json` (`model_id`, `class_id`), `scans/<model_id>.npy`,
    /// `gt_points/<model_id>.npz` (`points`, `normals`).
    Authors,
    /// A folder of meshes (PLY, OBJ) in any frame and scale, and its subfolders one level
    /// deep: a mesh's category is its subfolder's name (`mesh` at the top), its id the file
    /// stem. Each mesh is brought into the unit sphere first (centred on its bounding box,
    /// its farthest vertex at 1), as ggl's own shapes are, so that the Chamfer distances of
    /// different meshes are comparable.
    Meshes,
}

/// ShapeNet synset ids of the paper's four categories.
fn category_of_class(class_id: &str) -> String {
    match class_id {
        "02958343" => "car",
        "02691156" => "airplane",
        "04379243" => "table",
        "03001627" => "chair",
        other => other,
    }
    .to_string()
}

fn invalid(path: &Path, what: impl std::fmt::Display) -> BenchError {
    BenchError::file(path, what)
}

fn read_json(path: &Path) -> Result<Value> {
    let text = std::fs::read_to_string(path).map_err(|e| BenchError::io(path, e))?;
    serde_json::from_str(&text).map_err(|e| invalid(path, format!("invalid JSON: {e}")))
}

/// Keep the first `per_category` entries (in id order) of each category; 0 keeps all.
fn select(
    mut entries: Vec<(String, String, PathBuf)>,
    per_category: usize,
) -> Vec<(String, String, PathBuf)> {
    entries.sort_by(|a, b| (&a.1, &a.0).cmp(&(&b.1, &b.0)));
    let mut out: Vec<(String, String, PathBuf)> = Vec::new();
    for e in entries {
        let have = out.iter().filter(|o| o.1 == e.1).count();
        if per_category == 0 || have < per_category {
            out.push(e);
        }
    }
    out
}

/// The index of `ggl data synth` at `path`, if there is one (an index.json with a `shapes`
/// list; other tools' index files, such as `ggl data import-furniture`'s, are not).
fn synth_index(path: &Path) -> Result<Option<SynthIndex>> {
    if !path.is_file() {
        return Ok(None);
    }
    let v = read_json(path)?;
    if v.get("shapes").is_none() {
        return Ok(None);
    }
    Ok(Some(SynthIndex::from_value(path, v)?))
}

/// Load the shapes under `dir`: the first `per_category` of each category (0: all).
pub fn load_shapes(dir: &Path, per_category: usize) -> Result<(Layout, Vec<BenchShape>)> {
    let index = dir.join(INDEX_FILE);
    let datalist = dir.join("datalist.json");
    if let Some(synth) = synth_index(&index)? {
        let entries = synth
            .shapes
            .into_iter()
            .map(|s| (s.id, s.category.to_string(), dir.join(s.file)))
            .collect();
        let shapes = select(entries, per_category)
            .into_iter()
            .map(|(id, category, file)| {
                Ok(BenchShape {
                    id,
                    category,
                    gt: GroundTruth::Mesh(read_mesh(&file)?),
                    scan: None,
                })
            })
            .collect::<Result<Vec<_>>>()?;
        return Ok((Layout::Ggl, shapes));
    }
    if datalist.is_file() {
        let v = read_json(&datalist)?;
        // A list of entries, or an object holding one.
        let list = v
            .as_array()
            .or_else(|| {
                v.as_object()
                    .and_then(|o| o.values().find_map(|x| x.as_array()))
            })
            .ok_or_else(|| invalid(&datalist, "expected a list of {model_id, class_id}"))?;
        let mut entries = Vec::new();
        for e in list {
            let (Some(id), Some(class)) = (e["model_id"].as_str(), e["class_id"].as_str()) else {
                return Err(invalid(
                    &datalist,
                    "an entry lacks `model_id` or `class_id`",
                ));
            };
            entries.push((id.to_string(), category_of_class(class), PathBuf::new()));
        }
        let shapes = select(entries, per_category)
            .into_iter()
            .map(|(id, category, _)| {
                let scan = read_point_cloud(&dir.join("scans").join(format!("{id}.npy")))?;
                let gt_path = dir.join("gt_points").join(format!("{id}.npz"));
                let gt = read_point_cloud(&gt_path)?;
                if gt.normals.is_none() {
                    return Err(invalid(&gt_path, "no `normals` array (needed for CA)"));
                }
                Ok(BenchShape {
                    id,
                    category,
                    gt: GroundTruth::Points(gt),
                    scan: Some(scan),
                })
            })
            .collect::<Result<Vec<_>>>()?;
        return Ok((Layout::Authors, shapes));
    }
    let entries = mesh_entries(dir)?;
    if entries.is_empty() {
        return Err(invalid(
            dir,
            "no index.json (ggl data synth), no datalist.json (the paper's benchmark layout) \
             and no .ply or .obj mesh in it or its subfolders",
        ));
    }
    let shapes = select(entries, per_category)
        .into_iter()
        .map(|(id, category, file)| {
            let (mesh, _) = read_mesh(&file)?
                .normalized()
                .map_err(|e| invalid(&file, e))?;
            Ok(BenchShape {
                id,
                category,
                gt: GroundTruth::Mesh(mesh),
                scan: None,
            })
        })
        .collect::<Result<Vec<_>>>()?;
    Ok((Layout::Meshes, shapes))
}

/// The meshes of [`Layout::Meshes`]: `(id, category, path)`, ids unique.
fn mesh_entries(dir: &Path) -> Result<Vec<(String, String, PathBuf)>> {
    let list = |d: &Path| -> Result<Vec<PathBuf>> {
        let mut paths: Vec<PathBuf> = std::fs::read_dir(d)
            .map_err(|e| BenchError::io(d, e))?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .collect();
        paths.sort();
        Ok(paths)
    };
    let mut entries: Vec<(String, String, PathBuf)> = Vec::new();
    let mut add = |path: PathBuf, category: &str| -> Result<()> {
        let id = path
            .file_stem()
            .and_then(|s| s.to_str())
            .ok_or_else(|| invalid(&path, "the file name is not UTF-8"))?
            .to_string();
        if let Some(other) = entries.iter().find(|e| e.0 == id) {
            return Err(invalid(
                &path,
                format!(
                    "its name is also {}'s: ids must be unique",
                    other.2.display()
                ),
            ));
        }
        entries.push((id, category.to_string(), path));
        Ok(())
    };
    for path in list(dir)? {
        if path.is_dir() {
            let category = path
                .file_name()
                .and_then(|s| s.to_str())
                .unwrap_or("mesh")
                .to_string();
            for inner in list(&path)? {
                if inner.is_file() && is_mesh_file(&inner) {
                    add(inner, &category)?;
                }
            }
        } else if is_mesh_file(&path) {
            add(path, "mesh")?;
        }
    }
    Ok(entries)
}
