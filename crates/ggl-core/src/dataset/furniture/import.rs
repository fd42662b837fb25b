//! Turning a Sweet Home 3D library into per-category folders of unit-sphere meshes.

use std::path::{Path, PathBuf};

use rayon::prelude::*;
use serde::Serialize;

use crate::dataset::furniture::{Catalog, CatalogEntry, furniture_category};
use crate::error::{Error, Result};
use crate::io::{read_mesh, write_mesh};
use crate::math::{Point3, Real};
use crate::query::MeshSdf;
use crate::rng::{derive_seed, seeded};
use crate::sampling::{SurfaceSampler, sample_near_surface};
use crate::shape::TriMesh;

/// What [`import_catalog`] keeps.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ImportConfig {
    /// The name the library's models are filed under (e.g. `Scopia`); it prefixes every file.
    pub collection: String,
    /// Keep only these categories (all when empty).
    pub categories: Vec<String>,
    /// Near-surface points drawn to judge whether a model bounds a volume. Default 2048.
    pub probe_points: usize,
    /// Largest fraction of probe points whose winding number is ambiguous (between 1/4 and
    /// 3/4, the mark of an open surface with no inside) for a model to be kept. Default 0.05.
    pub max_ambiguous: f64,
}

impl ImportConfig {
    /// The defaults, for the library called `collection`.
    pub fn new(collection: impl Into<String>) -> Self {
        ImportConfig {
            collection: collection.into(),
            categories: Vec::new(),
            probe_points: 2048,
            max_ambiguous: 0.05,
        }
    }
}

/// One model written by [`import_catalog`].
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ImportedModel {
    /// The mesh written, relative to the output folder (`<category>/<collection>-<id>.ply`).
    pub file: PathBuf,
    /// The category it was filed under.
    pub category: String,
    /// The catalog's name of the model.
    pub name: String,
    /// The catalog's identifier of the model.
    pub id: String,
    /// The library it came from.
    pub collection: String,
    /// Who made it.
    pub creator: String,
    /// The library's licence.
    pub license: String,
    /// The model file inside the library.
    pub source: PathBuf,
    /// Its triangles.
    pub triangles: usize,
    /// Fraction of probe points with an ambiguous winding number.
    pub ambiguous: f64,
}

/// A model of a known category that [`import_catalog`] did not write, and why.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SkippedModel {
    /// The catalog's identifier of the model.
    pub id: String,
    /// The catalog's name of the model.
    pub name: String,
    /// Why it was left out, in one line.
    pub reason: String,
}

/// What [`import_catalog`] did with one library.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct ImportReport {
    /// The models written.
    pub imported: Vec<ImportedModel>,
    /// Models of a known category that could not be used.
    pub skipped: Vec<SkippedModel>,
    /// Models whose name names no known category (or two), or doors and windows.
    pub uncategorised: usize,
}

/// Read the library unpacked into `root`, and write each model of a known category (see
/// [`furniture_category`]) upright (the catalog's model rotation applied) and normalised to the
/// unit sphere as `out/<category>/<collection>-<id>.ply`. A model that cannot be read, has no
/// area, or is an open surface that bounds no volume is skipped with its reason; the others
/// still finish.
pub fn import_catalog(root: &Path, out: &Path, config: &ImportConfig) -> Result<ImportReport> {
    let catalog = Catalog::read(root)?;
    let mut report = ImportReport::default();
    let mut chosen = Vec::new();
    for entry in &catalog.entries {
        let category = furniture_category(&entry.name).filter(|_| !entry.door_or_window);
        match category {
            Some(c) if config.categories.is_empty() || config.categories.iter().any(|k| k == c) => {
                chosen.push((entry, c))
            }
            Some(_) => {}
            None => report.uncategorised += 1,
        }
    }
    let results: Vec<_> = chosen
        .par_iter()
        .map(|(entry, category)| import_model(&catalog, entry, category, out, config))
        .collect();
    for (result, (entry, _)) in results.into_iter().zip(&chosen) {
        match result {
            Ok(model) => report.imported.push(model),
            Err(reason) => report.skipped.push(SkippedModel {
                id: entry.id.clone(),
                name: entry.name.clone(),
                reason,
            }),
        }
    }
    Ok(report)
}

fn import_model(
    catalog: &Catalog,
    entry: &CatalogEntry,
    category: &str,
    out: &Path,
    config: &ImportConfig,
) -> Result<ImportedModel, String> {
    let source = catalog.root.join(&entry.model);
    let mut mesh = read_mesh(&source).map_err(|e| e.to_string())?;
    if let Some(r) = entry.rotation {
        for v in &mut mesh.vertices {
            *v = Point3::new(
                r[0] * v.x + r[1] * v.y + r[2] * v.z,
                r[3] * v.x + r[4] * v.y + r[5] * v.z,
                r[6] * v.x + r[7] * v.y + r[8] * v.z,
            );
        }
    }
    let (unit, _) = mesh
        .normalized()
        .map_err(|e| format!("{}: {}", source.display(), e))?;
    let ambiguous = ambiguous_fraction(&unit, config.probe_points, derive_seed(0, &entry.id))
        .map_err(|e| format!("{}: {}", source.display(), e))?;
    if ambiguous > config.max_ambiguous {
        return Err(format!(
            "{}: an open surface with no clear inside (winding number ambiguous at {:.1}% of \
             near-surface points, more than {:.1}%)",
            source.display(),
            100.0 * ambiguous,
            100.0 * config.max_ambiguous
        ));
    }
    let id = entry.id.rsplit('#').next().unwrap_or(&entry.id);
    let file = PathBuf::from(category).join(format!(
        "{}-{}.ply",
        file_safe(&config.collection),
        file_safe(id)
    ));
    let target = out.join(&file);
    let dir = target.parent().unwrap_or(out);
    std::fs::create_dir_all(dir)
        .map_err(|e| Error::io(dir, e))
        .and_then(|_| write_mesh(&target, &unit))
        .map_err(|e| e.to_string())?;
    Ok(ImportedModel {
        file,
        category: category.to_string(),
        name: entry.name.clone(),
        id: entry.id.clone(),
        collection: config.collection.clone(),
        creator: entry.creator.clone(),
        license: catalog.license.clone(),
        source: entry.model.clone(),
        triangles: unit.triangles.len(),
        ambiguous,
    })
}

/// Fraction of near-surface points (std 0.01) whose winding number lies strictly between 1/4
/// and 3/4 in magnitude: near 0 for a surface that bounds a volume, large for an open sheet.
fn ambiguous_fraction(mesh: &TriMesh, points: usize, seed: u64) -> Result<f64> {
    let sdf = MeshSdf::new(mesh)?;
    let sampler = SurfaceSampler::new(mesh)?;
    let near = sample_near_surface(&sampler, points.max(1), 0.01, &mut seeded(seed))?;
    let ambiguous = near
        .iter()
        .filter(|p| {
            let w: Real = sdf.winding_number(p).abs();
            w > 0.25 && w < 0.75
        })
        .count();
    Ok(ambiguous as f64 / near.len() as f64)
}

/// `s` in lower case with every character but ASCII letters and digits made a `-`.
fn file_safe(s: &str) -> String {
    s.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() {
                c.to_ascii_lowercase()
            } else {
                '-'
            }
        })
        .collect()
}
