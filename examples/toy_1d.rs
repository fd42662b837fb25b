//! The paper's 1D example: `cargo run --release --example toy_1d -- [OUT.png]`.
//!
//! A small MLP learns the noise prediction of a two-Gaussian mixture p(z). Half-denoising
//! Langevin with it (no guidance) must sample p(z); GG-Langevin with the guidance
//! L(z) = (z - mu)^2 and a plain gradient step lr must sample p(z) exp(-2 lr (z - mu)^2 / sigma^2).
//! Prints the total-variation distances and draws both histograms against the densities.

use ggl_core::math::Real;
use ggl_core::render::Image;
use ggl_core::sampler::toy::{Mixture, RANGE, ToyRun, compare};
use ggl_model::toy::{MlpPrior, train};

fn panel(img: &mut Image, x0: usize, hist: &[f64], mass: &[f64], w: usize, h: usize) {
    let peak = hist
        .iter()
        .chain(mass)
        .cloned()
        .fold(0.0, f64::max)
        .max(1e-9);
    let bw = w / hist.len();
    for (b, (&v, &m)) in hist.iter().zip(mass).enumerate() {
        let bar = (v / peak * (h - 20) as f64) as usize;
        for x in x0 + b * bw..x0 + (b + 1) * bw - 1 {
            for y in h - bar..h {
                img.set(x as isize, y as isize, [150, 175, 210]);
            }
        }
        // The target density as a dark line over the bars.
        let y = h - (m / peak * (h - 20) as f64) as usize;
        for x in x0 + b * bw..x0 + (b + 1) * bw {
            img.set(x as isize, y as isize - 1, [200, 40, 40]);
            img.set(x as isize, y as isize, [200, 40, 40]);
        }
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "toy_1d.png".into());
    let mix = Mixture::default();
    let started = std::time::Instant::now();
    let sigma = 0.15 as Real;
    let prior = MlpPrior {
        mlp: train(&mix, 4000, 4096, 128, (sigma, sigma), 0),
    };
    println!(
        "trained the MLP denoiser in {:.1} s",
        started.elapsed().as_secs_f64()
    );
    let run = ToyRun {
        chains: 20_000,
        steps: 3000,
        sigma,
        lr: 0.003,
        mu: 0.9,
        seed: 1,
    };
    let c = compare(&prior, &mix, &run);
    println!(
        "half-denoising Langevin vs p(z):            TV {:.4}",
        c.tv_plain
    );
    println!(
        "GG-Langevin vs p(z) exp(-2 lr L / sigma^2): TV {:.4}",
        c.tv_guided
    );
    let (w, h) = (RANGE.2 * 6, 240);
    let mut img = Image::filled(2 * w + 20, h, [255, 255, 255]);
    panel(&mut img, 0, &c.plain, &c.prior_mass, w, h);
    panel(&mut img, w + 20, &c.guided, &c.product_mass, w, h);
    img.write_png(std::path::Path::new(&out))?;
    println!("wrote {out} (left: prior; right: guided; bars: samples, red: target density)");
    Ok(())
}
