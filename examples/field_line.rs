//! The built-in model's decoded field against the true signed distance along a vertical line:
//! the encoding of a sparse scan of the held-out chair `chair-test-s0-00001`, sampled at 400
//! points from y = -1 to 1 at the given x and z. Prints `y f(y) d(y)` per line.
//!
//! `cargo run --release --example field_line -- 0 0 [MODEL_DIR]` (a model folder as
//! `ggl reconstruct --model` takes; the built-in model without it).

use burn::tensor::Device;
use ggl_core::marching_cubes::SdfOracle;
use ggl_core::math::Point3;
use ggl_core::query::MeshSdf;
use ggl_core::sampler::{Overrides, SamplerKind};
use ggl_core::scan::ScanMode;
use ggl_core::scan::{ScanConfig, scan_mesh};
use ggl_core::synth::{Category, ShapeKey, Split, SynthConfig, synthesize};
use ggl_model::default_model;
use ggl_model::reconstruct::ReconstructConfig;
use ggl_model::reconstruct::initial_latent;
use ggl_model::vae::LatentOracle;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let coord = |i: usize| -> Result<f32, Box<dyn std::error::Error>> {
        let a = std::env::args()
            .nth(i)
            .ok_or("usage: field_line X Z (the line's x and z, in [-1, 1])")?;
        Ok(a.parse::<f32>().map_err(|e| format!("`{a}`: {e}"))?)
    };
    let (x, z) = (coord(1)?, coord(2)?);
    let device = Device::flex().autodiff();
    let model = match std::env::args().nth(3) {
        Some(dir) => ggl_model::reconstruct::load_model(dir.as_ref(), &device)?,
        None => default_model(&device)?,
    };
    let key = ShapeKey {
        category: Category::Chair,
        split: Split::Test,
        seed: 0,
        index: 1,
    };
    let chair = synthesize(&key, &SynthConfig { resolution: 128 })?;
    let (scan, _) = scan_mesh(&chair.mesh, &ScanConfig::default(), 1)?;
    let cfg = ReconstructConfig::new(
        ScanMode::Sparse,
        SamplerKind::Encoder,
        &Overrides::default(),
    )?;
    let u0 = initial_latent(&model, &scan, &cfg, 0)?.u0;
    let field = LatentOracle::new(&model.vae, model.vae_latent(&u0));
    let truth = MeshSdf::new(&chair.mesh)?;
    let line: Vec<Point3> = (0..400)
        .map(|i| Point3::new(x, -1.0 + 2.0 * i as f32 / 399.0, z))
        .collect();
    for (p, f) in line.iter().zip(field.evaluate(&line)) {
        println!("{:.4} {:.5} {:.5}", p.y, f, truth.signed_distance(p));
    }
    Ok(())
}
