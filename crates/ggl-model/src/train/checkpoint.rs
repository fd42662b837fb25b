//! Checkpoints: the model, the optimiser state and the step, written so that a crash or a kill
//! at any moment leaves the previous checkpoint whole.

use std::path::{Path, PathBuf};

use ggl_core::io::{write_bytes_atomically, write_json_atomically};
use serde::{Deserialize, Serialize};

use crate::{ModelError, Result};

/// What a checkpoint records beside the weights.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct CheckpointState {
    /// Steps completed.
    pub step: usize,
    /// Training seconds so far (over every resume of the run).
    pub seconds: f64,
}

/// A checkpoint read back.
pub struct Checkpoint {
    /// Its state.
    pub state: CheckpointState,
    /// Model weights (burnpack).
    pub model: Vec<u8>,
    /// Optimiser state (burnpack).
    pub optimizer: Vec<u8>,
}

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> ModelError + '_ {
    move |e| ModelError::Io {
        path: path.into(),
        source: e,
    }
}

fn dir(run: &Path) -> PathBuf {
    run.join("checkpoint")
}

/// Write a checkpoint: into `checkpoint.tmp/`, then swapped in for `checkpoint/`.
pub fn save(run: &Path, state: &CheckpointState, model: &[u8], optimizer: &[u8]) -> Result<()> {
    let tmp = run.join("checkpoint.tmp");
    let old = run.join("checkpoint.old");
    if tmp.exists() {
        std::fs::remove_dir_all(&tmp).map_err(io(&tmp))?;
    }
    std::fs::create_dir_all(&tmp).map_err(io(&tmp))?;
    write_bytes_atomically(&tmp.join("model.bpk"), model)?;
    write_bytes_atomically(&tmp.join("optimizer.bpk"), optimizer)?;
    write_json_atomically(&tmp.join("state.json"), state)?;
    let current = dir(run);
    if current.exists() {
        if old.exists() {
            std::fs::remove_dir_all(&old).map_err(io(&old))?;
        }
        std::fs::rename(&current, &old).map_err(io(&current))?;
    }
    std::fs::rename(&tmp, &current).map_err(io(&tmp))?;
    if old.exists() {
        std::fs::remove_dir_all(&old).map_err(io(&old))?;
    }
    Ok(())
}

/// The latest whole checkpoint of a run, if any (a swap cut short leaves `checkpoint.old`).
pub fn load(run: &Path) -> Result<Option<Checkpoint>> {
    for d in [dir(run), run.join("checkpoint.old")] {
        let state_path = d.join("state.json");
        if !state_path.exists() {
            continue;
        }
        let text = std::fs::read_to_string(&state_path).map_err(io(&state_path))?;
        let state: CheckpointState =
            serde_json::from_str(&text).map_err(|e| ModelError::Config {
                path: state_path.clone(),
                message: e.to_string(),
            })?;
        let model = std::fs::read(d.join("model.bpk")).map_err(io(&d))?;
        let optimizer = std::fs::read(d.join("optimizer.bpk")).map_err(io(&d))?;
        return Ok(Some(Checkpoint {
            state,
            model,
            optimizer,
        }));
    }
    Ok(None)
}
