//! Run folders: `config.json` next to the weights (`model.bpk`, burn's burnpack record), and
//! the same from bytes, so a binary can embed a model with `include_bytes!`.

use std::path::Path;

use burn::module::Module;
use burn::store::ModuleRecord;
use burn::tensor::{Bytes, Device};
use ggl_core::io::{write_bytes_atomically, write_json_atomically};
use serde::Serialize;
use serde::de::DeserializeOwned;

use crate::{ModelError, Result};

/// The weights file of a run folder.
pub const WEIGHTS_FILE: &str = "model.bpk";
/// The architecture file of a run folder.
pub const CONFIG_FILE: &str = "config.json";

/// A module's weights as burnpack bytes.
pub fn module_to_bytes<M: Module>(module: &M) -> Result<Vec<u8>> {
    let bytes = module
        .clone()
        .into_record()
        .into_bytes()
        .map_err(|e| ModelError::Serialize(format!("cannot serialise weights: {e}")))?;
    Ok(bytes.to_vec())
}

/// A module whose weights go to and come from burnpack bytes: by default the module's own
/// record; a module may store a part of itself instead (the VAE stores its architecture's
/// module, so the files do not depend on the enum around it).
pub trait Weights: Module {
    /// The weights as burnpack bytes.
    fn to_weights(&self) -> Result<Vec<u8>> {
        module_to_bytes(self)
    }

    /// Load burnpack `bytes` into `self` (freshly built from its config); `what` names the
    /// source in errors.
    fn with_weights(self, bytes: &[u8], what: &str) -> Result<Self> {
        module_from_bytes(self, bytes, what)
    }
}

/// Load burnpack `bytes` into `module` (freshly built from its config); `what` names the source
/// in errors.
pub fn module_from_bytes<M: Module>(module: M, bytes: &[u8], what: &str) -> Result<M> {
    load_bytes(module, bytes, what, false)
}

/// The same, where `module` may have parameters that `bytes` lacks (they keep their values);
/// every tensor of `bytes` must still fit one of the module's.
pub fn module_from_bytes_partial<M: Module>(module: M, bytes: &[u8], what: &str) -> Result<M> {
    load_bytes(module, bytes, what, true)
}

fn load_bytes<M: Module>(module: M, bytes: &[u8], what: &str, partial: bool) -> Result<M> {
    let record = ModuleRecord::from_bytes(Bytes::from_bytes_vec(bytes.to_vec()))
        .map_err(|e| ModelError::Weights {
            what: what.to_string(),
            message: e.to_string(),
        })?
        .allow_partial(partial);
    module
        .try_load_record(record)
        .map_err(|e| ModelError::Weights {
            what: what.to_string(),
            message: e.to_string(),
        })
}

/// Read a JSON config.
pub fn read_config<C: DeserializeOwned>(path: &Path) -> Result<C> {
    let text = std::fs::read_to_string(path).map_err(|e| ModelError::Io {
        path: path.into(),
        source: e,
    })?;
    serde_json::from_str(&text).map_err(|e| ModelError::Config {
        path: path.into(),
        message: e.to_string(),
    })
}

/// Write a JSON config atomically.
pub fn write_config<C: Serialize>(path: &Path, config: &C) -> Result<()> {
    Ok(write_json_atomically(path, config)?)
}

/// Save `module` with its config into `dir` (created if missing), atomically file by file.
pub fn save_run<C: Serialize, M: Weights>(dir: &Path, config: &C, module: &M) -> Result<()> {
    std::fs::create_dir_all(dir).map_err(|e| ModelError::Io {
        path: dir.into(),
        source: e,
    })?;
    write_bytes_atomically(&dir.join(WEIGHTS_FILE), &module.to_weights()?)?;
    write_config(&dir.join(CONFIG_FILE), config)
}

/// Load the config and weights of a run folder; `build` makes the module from the config.
pub fn load_run<C: DeserializeOwned, M: Weights>(
    dir: &Path,
    device: &Device,
    build: impl Fn(&C, &Device) -> Result<M>,
) -> Result<(C, M)> {
    if !dir.is_dir() {
        return Err(ModelError::RunFolder(format!(
            "{}: not a model folder",
            dir.display()
        )));
    }
    let config: C = read_config(&dir.join(CONFIG_FILE))?;
    let weights_path = dir.join(WEIGHTS_FILE);
    let bytes = std::fs::read(&weights_path).map_err(|e| ModelError::Io {
        path: weights_path.clone(),
        source: e,
    })?;
    let module =
        build(&config, device)?.with_weights(&bytes, &weights_path.display().to_string())?;
    Ok((config, module))
}
