use std::process::ExitCode;

use ggl_core::dataset::{PrepareConfig, list_mesh_files, prepare_directory};
use ggl_core::io::write_json_atomically;
use serde_json::json;

use crate::cli::PrepareArgs;
use crate::output::say;
use crate::progress;

pub fn run(args: &PrepareArgs) -> anyhow::Result<ExitCode> {
    if !args.meshes.is_dir() {
        anyhow::bail!("{}: not a folder", args.meshes.display());
    }
    let files = list_mesh_files(&args.meshes)?;
    if files.is_empty() {
        anyhow::bail!(
            "{}: no mesh files (.ply, .obj) in this folder",
            args.meshes.display()
        );
    }
    let config = PrepareConfig {
        surface: args.surface,
        volume: args.volume,
        near: args.near,
        near_std: args.near_std,
        seed: args.seed,
        gap: args.gap,
        thin: args.thin,
        narrow_std: args.narrow_std,
        narrow_radius: args.narrow_radius,
    };
    if config.surface == 0 || config.volume == 0 || config.near == 0 {
        anyhow::bail!("--surface, --volume and --near must be at least 1");
    }
    if !(config.near_std > 0.0 && config.near_std.is_finite()) {
        anyhow::bail!("--near-std must be positive");
    }
    if !(config.narrow_std > 0.0 && config.narrow_std.is_finite()) {
        anyhow::bail!("--narrow-std must be positive");
    }
    if !(config.narrow_radius > 0.0 && config.narrow_radius.is_finite()) {
        anyhow::bail!("--narrow-radius must be positive");
    }
    let bar = progress::bar(files.len() as u64, "meshes");
    let outcomes = prepare_directory(&args.meshes, &args.out, &config, &|o| {
        if let Err(e) = &o.result {
            bar.suspend(|| eprintln!("skipped: {e}"));
        }
        bar.inc(1);
    })?;
    bar.finish_and_clear();
    let done: Vec<_> = outcomes
        .iter()
        .filter_map(|o| {
            o.result
                .as_ref()
                .ok()
                .map(|out| json!({"mesh": o.input, "sample": out}))
        })
        .collect();
    let failed: Vec<_> = outcomes
        .iter()
        .filter_map(|o| {
            o.result
                .as_ref()
                .err()
                .map(|e| json!({"mesh": o.input, "error": e.to_string()}))
        })
        .collect();
    let manifest = json!({ "config": config, "samples": done, "failed": failed });
    write_json_atomically(&args.out.join("manifest.json"), &manifest)?;
    say!(
        "prepared {} of {} meshes into {}",
        done.len(),
        outcomes.len(),
        args.out.display()
    );
    if failed.is_empty() {
        Ok(ExitCode::SUCCESS)
    } else {
        eprintln!(
            "{} meshes could not be prepared (listed above and in manifest.json)",
            failed.len()
        );
        Ok(ExitCode::FAILURE)
    }
}
