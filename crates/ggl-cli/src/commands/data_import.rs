use std::process::ExitCode;

use ggl_core::dataset::furniture::{ImportConfig, import_catalog};
use ggl_core::io::write_json_atomically;
use serde_json::json;

use crate::cli::ImportFurnitureArgs;
use crate::output::say;

pub fn run(args: &ImportFurnitureArgs) -> anyhow::Result<ExitCode> {
    let categories = args.categories.clone();
    if !(0.0..=1.0).contains(&args.max_ambiguous) {
        anyhow::bail!("--max-ambiguous must be between 0 and 1");
    }
    let libraries = &args.libraries;
    std::fs::create_dir_all(&args.out)
        .map_err(|e| anyhow::anyhow!("{}: cannot create: {e}", args.out.display()))?;
    let mut imported = Vec::new();
    let mut skipped = Vec::new();
    for (collection, folder) in libraries {
        let config = ImportConfig {
            categories: categories.clone(),
            max_ambiguous: args.max_ambiguous,
            ..ImportConfig::new(collection.clone())
        };
        let report = import_catalog(folder, &args.out, &config)?;
        for s in &report.skipped {
            eprintln!("skipped {} ({}): {}", s.id, s.name, s.reason);
        }
        say!(
            "{collection}: imported {}, skipped {}, {} models of no known category",
            report.imported.len(),
            report.skipped.len(),
            report.uncategorised
        );
        imported.extend(report.imported);
        skipped.extend(report.skipped);
    }
    let index = json!({
        "source": "Sweet Home 3D furniture libraries",
        "libraries": libraries
            .iter()
            .map(|(c, f)| json!({"collection": c, "folder": f}))
            .collect::<Vec<_>>(),
        "models": imported,
        "skipped": skipped,
    });
    write_json_atomically(&args.out.join("index.json"), &index)?;
    say!(
        "wrote {} meshes and index.json into {}",
        imported.len(),
        args.out.display()
    );
    Ok(ExitCode::SUCCESS)
}
