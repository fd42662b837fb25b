use ggl_core::sampler::toy::{Mixture, ToyRun, compare};
use ggl_model::toy::{MlpPrior, train};

#[test]
fn a_learned_mlp_prior_samples_the_mixture_and_the_guided_product() {
    let _turn = crate::common::TRAINING
        .lock()
        .unwrap_or_else(|e| e.into_inner());
    let mix = Mixture::default();
    let prior = MlpPrior {
        mlp: train(&mix, 2000, 2048, 64, (0.15, 0.15), 0),
    };
    let run = ToyRun {
        chains: 10_000,
        steps: 2000,
        sigma: 0.15,
        lr: 0.003,
        mu: 0.9,
        seed: 1,
    };
    let c = compare(&prior, &mix, &run);
    eprintln!(
        "learned prior: TV {:.4} (plain), {:.4} (guided)",
        c.tv_plain, c.tv_guided
    );
    assert!(
        c.tv_plain < 0.05 && c.tv_guided < 0.05,
        "TV {} {}",
        c.tv_plain,
        c.tv_guided
    );
}
