//! `index.json` of a folder of synthetic shapes: what `ggl data synth` writes and what
//! `ggl bench` and training read back.

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::io::write_json_atomically;
use crate::synth::{Category, ShapeKey, Split, SynthConfig, SynthShape};

/// The file name of the index inside its folder.
pub const INDEX_FILE: &str = "index.json";

/// One shape of the index.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SynthEntry {
    /// Its name ([`ShapeKey::id`]).
    pub id: String,
    /// Its category.
    pub category: Category,
    /// Its split.
    pub split: Split,
    /// The base seed.
    pub seed: u64,
    /// Its index in the category.
    pub index: usize,
    /// The mesh, relative to the index's folder (`<category>/<id>.ply`).
    pub file: String,
    /// The marching-cubes resolution it was meshed at.
    pub resolution: usize,
    /// Vertices of the mesh.
    pub vertices: usize,
    /// Triangles of the mesh.
    pub triangles: usize,
    /// The parameters drawn for it.
    pub params: serde_json::Value,
}

impl SynthEntry {
    /// The entry of `shape`, made from `key` with `config`.
    pub fn new(key: &ShapeKey, config: &SynthConfig, shape: &SynthShape) -> Self {
        SynthEntry {
            id: key.id(),
            category: key.category,
            split: key.split,
            seed: key.seed,
            index: key.index,
            file: format!("{}/{}.ply", key.category, key.id()),
            resolution: config.resolution,
            vertices: shape.mesh.vertices.len(),
            triangles: shape.mesh.triangles.len(),
            params: shape.params.clone(),
        }
    }
}

/// The shapes of a folder, in id order.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct SynthIndex {
    /// The shapes.
    pub shapes: Vec<SynthEntry>,
}

impl SynthIndex {
    /// Read an index; a missing file is an empty index.
    pub fn read_or_empty(path: &Path) -> Result<Self> {
        if !path.exists() {
            return Ok(SynthIndex::default());
        }
        Self::read(path)
    }

    /// Read an index.
    pub fn read(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        let value: serde_json::Value = serde_json::from_str(&text)
            .map_err(|e| Error::format(path, format!("not valid JSON: {e}")))?;
        Self::from_value(path, value)
    }

    /// The index in `value`, the JSON already read from `path` (named in the error).
    pub fn from_value(path: &Path, value: serde_json::Value) -> Result<Self> {
        serde_json::from_value(value)
            .map_err(|e| Error::format(path, format!("not an index of `ggl data synth`: {e}")))
    }

    /// Add `entries`, replacing those of the same id, and keep the list in id order (so that
    /// runs into one folder add up).
    pub fn insert(&mut self, entries: impl IntoIterator<Item = SynthEntry>) {
        for e in entries {
            match self.shapes.iter_mut().find(|s| s.id == e.id) {
                Some(s) => *s = e,
                None => self.shapes.push(e),
            }
        }
        self.shapes.sort_by(|a, b| a.id.cmp(&b.id));
    }

    /// Write the index atomically.
    pub fn write(&self, path: &Path) -> Result<()> {
        write_json_atomically(path, self)
    }
}
