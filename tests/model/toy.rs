use ggl_core::math::Real;
use ggl_core::rng::seeded;
use ggl_core::sampler::{GgLangevinConfig, GuidanceStep, SigmaSchedule, gg_langevin};
use ggl_model::toy::{Mixture, MlpPrior, Quadratic, bin_masses, histogram, total_variation, train};
use rand_distr::{Distribution, StandardNormal};

#[test]
fn a_learned_mlp_prior_samples_the_mixture_and_the_guided_product() {
    let _turn = crate::common::TRAINING
        .lock()
        .unwrap_or_else(|e| e.into_inner());
    let mix = Mixture::default();
    let prior = MlpPrior {
        mlp: train(&mix, 2000, 2048, 64, (0.15, 0.15), 0),
    };
    let (chains, steps, sigma, lr, mu) = (
        10_000usize,
        2000usize,
        0.15 as Real,
        0.003 as Real,
        0.9 as Real,
    );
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
    let tv_p = total_variation(&histogram(&plain), &bin_masses(&|x| mix.density(x)));
    let tv_q = total_variation(
        &histogram(&guided),
        &bin_masses(&|x| mix.density(x) * (-k * (x - mu as f64).powi(2)).exp()),
    );
    eprintln!("learned prior: TV {tv_p:.4} (plain), {tv_q:.4} (guided)");
    assert!(tv_p < 0.05 && tv_q < 0.05, "TV {tv_p} {tv_q}");
}
