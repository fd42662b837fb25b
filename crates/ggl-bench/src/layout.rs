//! The run folder of a benchmark, `out/<input>/{scans,meshes,cases}/` with `settings.json`:
//! what a resumed run finds there and what it checks.

use std::path::{Path, PathBuf};

use ggl_core::TriMesh;
use ggl_core::io::{read_mesh, write_json_atomically};
use ggl_core::sampler::Overrides;

use crate::config::{BenchConfig, BenchInput, CaseResult, Method};
use crate::{BenchError, Result};

/// Where a run keeps its files: `out/<input>/{scans,meshes,cases}/`.
pub struct RunLayout {
    root: PathBuf,
}

impl RunLayout {
    /// The layout of `out` for `input`.
    pub fn new(out: &Path, input: BenchInput) -> Self {
        RunLayout {
            root: out.join(input.name()),
        }
    }
    /// The folder of this input.
    pub fn root(&self) -> &Path {
        &self.root
    }
    /// The input cloud of a shape.
    pub fn scan(&self, id: &str) -> PathBuf {
        self.root.join("scans").join(format!("{id}.ply"))
    }
    /// The mesh of a case.
    pub fn mesh(&self, id: &str, method: Method) -> PathBuf {
        self.root
            .join("meshes")
            .join(id)
            .join(format!("{}.ply", method.name()))
    }
    /// The result of a case.
    pub fn case(&self, id: &str, method: Method) -> PathBuf {
        self.root
            .join("cases")
            .join(id)
            .join(format!("{}.json", method.name()))
    }
}

pub(crate) fn mkdirs(path: &Path) -> Result<()> {
    if let Some(parent) = path.parent() {
        std::fs::create_dir_all(parent).map_err(|e| BenchError::io(parent, e))?;
    }
    Ok(())
}

/// Record the settings of a run folder, or check that a resumed run keeps them (the methods
/// and the number of jobs may change). They include the model's digest and the values of the
/// preset's row, so that neither another model nor a ggl whose preset has changed reuses the
/// folder's cases.
pub(crate) fn check_settings(layout: &RunLayout, cfg: &BenchConfig) -> Result<()> {
    let path = layout.root().join("settings.json");
    let key = |c: &BenchConfig| {
        serde_json::json!({
            "input": c.input,
            "overrides": c.overrides,
            "seed": c.seed,
            "resolution": c.resolution,
            "metric_points": c.metric_points,
            "clean_points": c.clean_points,
            "model": c.model,
            "sampler": c.overrides.preset.defaults(c.input.settings()),
        })
    };
    if path.is_file() {
        let text = std::fs::read_to_string(&path).map_err(|e| BenchError::io(&path, e))?;
        let mut old: serde_json::Value =
            serde_json::from_str(&text).map_err(|e| BenchError::file(&path, e))?;
        // Overrides added since the folder was made take their defaults.
        if let Some(o) = old.get_mut("overrides")
            && let Ok(parsed) = serde_json::from_value::<Overrides>(o.clone())
        {
            *o = serde_json::to_value(parsed).expect("serialisable");
        }
        if old.get("model").is_none() || old.get("sampler").is_none() {
            return Err(BenchError::SettingsUnrecorded { path });
        }
        if old != key(cfg) {
            return Err(BenchError::SettingsChanged {
                path,
                recorded: old.to_string(),
            });
        }
        return Ok(());
    }
    mkdirs(&path)?;
    write_json_atomically(&path, &key(cfg))?;
    Ok(())
}

/// A case already in the run folder, if any.
pub(crate) fn read_case(path: &Path) -> Result<Option<CaseResult>> {
    if !path.is_file() {
        return Ok(None);
    }
    let text = std::fs::read_to_string(path).map_err(|e| BenchError::io(path, e))?;
    serde_json::from_str(&text)
        .map(Some)
        .map_err(|e| BenchError::file(path, e))
}

/// The mesh of a finished case, if it was written.
pub fn case_mesh(layout: &RunLayout, id: &str, method: Method) -> Option<TriMesh> {
    read_mesh(&layout.mesh(id, method)).ok()
}
