use std::collections::BTreeMap;
use std::path::Path;
use std::process::ExitCode;

use anyhow::Context;
use ggl_core::io::{write_json_atomically, write_mesh};
use ggl_core::synth::{Category, ShapeKey, Split, SynthConfig, synthesize};
use rayon::prelude::*;
use serde_json::{Value, json};

use crate::cli::SynthArgs;
use crate::progress;

/// The entries of an existing index.json, by id (so runs into one folder add up).
fn read_index(path: &Path) -> anyhow::Result<BTreeMap<String, Value>> {
    if !path.exists() {
        return Ok(BTreeMap::new());
    }
    let text = std::fs::read_to_string(path).with_context(|| format!("{}", path.display()))?;
    let v: Value = serde_json::from_str(&text)
        .with_context(|| format!("{}: not valid JSON", path.display()))?;
    let shapes = v["shapes"]
        .as_array()
        .with_context(|| format!("{}: no 'shapes' list", path.display()))?;
    Ok(shapes
        .iter()
        .filter_map(|s| Some((s["id"].as_str()?.to_string(), s.clone())))
        .collect())
}

pub fn run(args: &SynthArgs) -> anyhow::Result<ExitCode> {
    let categories: Vec<Category> = if args.category == "all" {
        Category::ALL.to_vec()
    } else {
        vec![args.category.parse()?]
    };
    let split: Split = args.split.parse()?;
    if args.count == 0 {
        anyhow::bail!("--count must be at least 1");
    }
    if !(16..=1024).contains(&args.resolution) {
        anyhow::bail!("--resolution must be between 16 and 1024");
    }
    let config = SynthConfig {
        resolution: args.resolution,
    };
    for c in &categories {
        let dir = args.out.join(c.name());
        std::fs::create_dir_all(&dir)
            .with_context(|| format!("{}: cannot create", dir.display()))?;
    }
    let index_path = args.out.join("index.json");
    let mut index = read_index(&index_path)?;
    let keys: Vec<ShapeKey> = categories
        .iter()
        .flat_map(|&category| {
            (0..args.count).map(move |index| ShapeKey {
                category,
                split,
                seed: args.seed,
                index,
            })
        })
        .collect();
    let bar = progress::bar(keys.len() as u64, "shapes");
    let started = std::time::Instant::now();
    let entries: Vec<Value> = keys
        .par_iter()
        .map(|key| -> anyhow::Result<Value> {
            let shape = synthesize(key, &config)?;
            let rel = format!("{}/{}.ply", key.category, key.id());
            write_mesh(&args.out.join(&rel), &shape.mesh)?;
            bar.inc(1);
            Ok(json!({
                "id": key.id(),
                "category": key.category,
                "split": key.split,
                "seed": key.seed,
                "index": key.index,
                "file": rel,
                "resolution": config.resolution,
                "vertices": shape.mesh.vertices.len(),
                "triangles": shape.mesh.triangles.len(),
                "params": shape.params,
            }))
        })
        .collect::<anyhow::Result<_>>()?;
    bar.finish_and_clear();
    for e in entries {
        index.insert(e["id"].as_str().unwrap_or_default().to_string(), e);
    }
    let all: Vec<&Value> = index.values().collect();
    write_json_atomically(&index_path, &json!({ "shapes": all }))?;
    let secs = started.elapsed().as_secs_f64();
    println!(
        "wrote {} shapes to {} in {:.1} s ({:.2} s per shape); index.json lists {}",
        keys.len(),
        args.out.display(),
        secs,
        secs / keys.len() as f64,
        all.len()
    );
    Ok(ExitCode::SUCCESS)
}
