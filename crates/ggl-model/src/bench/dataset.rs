//! The shapes of a benchmark: ggl's own test split (`ggl data synth --split test`, scanned
//! here), or the layout in which the paper's authors published theirs (scans given).

use std::path::{Path, PathBuf};

use ggl_core::io::{read_mesh, read_point_cloud};
use ggl_core::{PointCloud, TriMesh};
use serde_json::Value;

use crate::{ModelError, Result};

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

fn invalid(path: &Path, what: impl std::fmt::Display) -> ModelError {
    ModelError::Invalid(format!("{}: {what}", path.display()))
}

fn read_json(path: &Path) -> Result<Value> {
    let text = std::fs::read_to_string(path).map_err(|e| ModelError::Io {
        path: path.into(),
        source: e,
    })?;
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

/// Load the shapes under `dir`: the first `per_category` of each category (0: all).
pub fn load_shapes(dir: &Path, per_category: usize) -> Result<(Layout, Vec<BenchShape>)> {
    let index = dir.join("index.json");
    let datalist = dir.join("datalist.json");
    if index.is_file() {
        let v = read_json(&index)?;
        let shapes = v["shapes"]
            .as_array()
            .ok_or_else(|| invalid(&index, "no `shapes` list"))?;
        let mut entries = Vec::new();
        for s in shapes {
            let (Some(id), Some(cat), Some(file)) =
                (s["id"].as_str(), s["category"].as_str(), s["file"].as_str())
            else {
                return Err(invalid(&index, "a shape lacks `id`, `category` or `file`"));
            };
            entries.push((id.to_string(), cat.to_string(), dir.join(file)));
        }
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
    Err(invalid(
        dir,
        "neither index.json (ggl data synth) nor datalist.json (the paper's benchmark layout)",
    ))
}
