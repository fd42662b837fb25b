use std::path::PathBuf;
use std::process::ExitCode;

use ggl_core::dataset::{SignCheckConfig, check_signs, list_mesh_files};
use ggl_core::io::{read_mesh, write_json_atomically};
use serde_json::json;

use crate::cli::SignsArgs;
use crate::output::say;

pub fn run(args: &SignsArgs) -> anyhow::Result<ExitCode> {
    if args.volume == 0 || args.near == 0 {
        anyhow::bail!("--volume and --near must be at least 1");
    }
    if !(args.near_std > 0.0 && args.near_std.is_finite()) {
        anyhow::bail!("--near-std must be positive");
    }
    let mut files: Vec<PathBuf> = Vec::new();
    for path in &args.meshes {
        if path.is_dir() {
            files.extend(list_mesh_files(path)?);
        } else {
            files.push(path.clone());
        }
    }
    if files.is_empty() {
        anyhow::bail!("no mesh files (.ply, .obj) in the folders given");
    }
    let config = SignCheckConfig {
        volume: args.volume,
        near: args.near,
        near_std: args.near_std,
        seed: args.seed,
    };
    say!(
        "{:<40} {:>8} {:>5} {:>14} | {:>15} | {:>15} | {:>15}",
        "mesh",
        "tris",
        "parts",
        "default rule",
        "default",
        "pseudo-normal",
        "winding number"
    );
    let pct = |a: &ggl_core::dataset::Agreement| {
        format!("{:6.2}% {:6.2}%", 100.0 * a.volume, 100.0 * a.near)
    };
    let mut results = Vec::new();
    let mut failed = 0;
    let (mut worst_volume, mut worst_near) = (1.0f64, 1.0f64);
    for file in &files {
        let check =
            read_mesh(file).and_then(|m| check_signs(&m, &config).map_err(|e| e.in_file(file)));
        match check {
            Ok(c) => {
                let name = file.file_name().unwrap_or_default().to_string_lossy();
                say!(
                    "{:<40} {:>8} {:>5} {:>14} | {} | {} | {}",
                    name,
                    c.triangles,
                    c.components,
                    c.default_rule,
                    pct(&c.default),
                    pct(&c.pseudo_normal),
                    pct(&c.winding_number)
                );
                worst_volume = worst_volume.min(c.default.volume);
                worst_near = worst_near.min(c.default.near);
                results.push(json!({"mesh": file, "check": c}));
            }
            Err(e) => {
                eprintln!("skipped: {e}");
                failed += 1;
            }
        }
    }
    say!(
        "agreement of the default sign with the exact winding number (uniform, near-surface): \
         lowest {:.2}% / {:.2}% over {} meshes",
        100.0 * worst_volume,
        100.0 * worst_near,
        results.len()
    );
    if let Some(path) = &args.json {
        let doc = json!({"config": config, "meshes": results});
        write_json_atomically(path, &doc)?;
    }
    Ok(if failed == 0 {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    })
}
