use std::process::ExitCode;

use anyhow::Context;
use ggl_core::io::write_mesh;
use ggl_core::synth::{
    Category, INDEX_FILE, ShapeKey, Split, SynthConfig, SynthEntry, SynthIndex, synthesize,
};
use rayon::prelude::*;

use crate::cli::SynthArgs;
use crate::output::say;
use crate::progress;

pub fn run(args: &SynthArgs) -> anyhow::Result<ExitCode> {
    let mut categories: Vec<Category> = Vec::new();
    for c in args.category.iter().flat_map(|c| &c.0) {
        if !categories.contains(c) {
            categories.push(*c);
        }
    }
    let split: Split = args.split;
    if args.count == 0 {
        anyhow::bail!("--count must be at least 1");
    }
    let config = SynthConfig {
        resolution: args.mesh.resolution,
    };
    for c in &categories {
        let dir = args.out.join(c.name());
        std::fs::create_dir_all(&dir)
            .with_context(|| format!("{}: cannot create", dir.display()))?;
    }
    let index_path = args.out.join(INDEX_FILE);
    let mut index = SynthIndex::read_or_empty(&index_path)?;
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
    let entries: Vec<SynthEntry> = keys
        .par_iter()
        .map(|key| -> anyhow::Result<SynthEntry> {
            let shape = synthesize(key, &config)?;
            let entry = SynthEntry::new(key, &config, &shape);
            write_mesh(&args.out.join(&entry.file), &shape.mesh)?;
            bar.inc(1);
            Ok(entry)
        })
        .collect::<anyhow::Result<_>>()?;
    bar.finish_and_clear();
    index.insert(entries);
    index.write(&index_path)?;
    let secs = started.elapsed().as_secs_f64();
    say!(
        "wrote {} shapes to {} in {:.1} s ({:.2} s per shape); index.json lists {}",
        keys.len(),
        args.out.display(),
        secs,
        secs / keys.len() as f64,
        index.shapes.len()
    );
    Ok(ExitCode::SUCCESS)
}
