//! The paper's 1D example: `cargo run --release --example toy_1d -- [OUT.png]`.
//!
//! A small MLP learns the noise prediction of a two-Gaussian mixture p(z). Half-denoising
//! Langevin with it (no guidance) must sample p(z); GG-Langevin with the guidance
//! L(z) = (z - mu)^2 and a plain gradient step lr must sample p(z) exp(-2 lr (z - mu)^2 / sigma^2).
//! Prints the total-variation distances and draws both histograms against the densities.

use ggl_core::math::Real;
use ggl_core::render::Image;
use ggl_core::rng::seeded;
use ggl_core::sampler::{GgLangevinConfig, GuidanceStep, SigmaSchedule, gg_langevin};
use ggl_model::toy::{
    Mixture, MlpPrior, Quadratic, RANGE, bin_masses, histogram, total_variation, train,
};
use rand_distr::{Distribution, StandardNormal};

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
    let (chains, steps, lr, mu) = (20_000usize, 3000usize, 0.003 as Real, 0.9 as Real);
    let mut rng = seeded(1);
    let z0: Vec<Real> = (0..chains)
        .map(|_| 1.5 * <StandardNormal as Distribution<Real>>::sample(&StandardNormal, &mut rng))
        .collect();
    let config = |lr| GgLangevinConfig {
        steps,
        schedule: SigmaSchedule::Constant { sigma },
        lr,
        guidance_step: GuidanceStep::Sgd,
    };
    let (plain, _) = gg_langevin(
        &prior,
        &Quadratic(mu),
        &z0,
        &config(0.0),
        &mut rng,
        &mut |_| {},
    );
    let (guided, _) = gg_langevin(
        &prior,
        &Quadratic(mu),
        &z0,
        &config(lr),
        &mut rng,
        &mut |_| {},
    );
    let k = 2.0 * lr as f64 / (sigma as f64).powi(2);
    let p_mass = bin_masses(&|x| mix.density(x));
    let q_mass = bin_masses(&|x| mix.density(x) * (-k * (x - mu as f64).powi(2)).exp());
    let (hp, hg) = (histogram(&plain), histogram(&guided));
    println!(
        "half-denoising Langevin vs p(z):          TV {:.4}",
        total_variation(&hp, &p_mass)
    );
    println!(
        "GG-Langevin vs p(z) exp(-2 lr L / sigma^2): TV {:.4}",
        total_variation(&hg, &q_mass)
    );
    let (w, h) = (RANGE.2 * 6, 240);
    let mut img = Image::filled(2 * w + 20, h, [255, 255, 255]);
    panel(&mut img, 0, &hp, &p_mass, w, h);
    panel(&mut img, w + 20, &hg, &q_mass, w, h);
    img.write_png(std::path::Path::new(&out))?;
    println!("wrote {out} (left: prior; right: guided; bars: samples, red: target density)");
    Ok(())
}
