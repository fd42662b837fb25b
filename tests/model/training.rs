use std::path::Path;

use burn::tensor::{Device, Tensor, TensorData};
use ggl_core::synth::Category;
use ggl_model::denoiser::{Denoiser, DenoiserConfig};
use ggl_model::run::load_run;
use ggl_model::train::{train_prior, train_vae};
use ggl_model::vae::{Vae, VaeConfig};

use crate::common::{
    prepared_shapes, tiny_denoiser, tiny_grid_vae, tiny_prior_train, tiny_train, tiny_vae,
};

fn ad() -> Device {
    Device::flex().autodiff()
}

fn data3(v: Vec<f32>, shape: [usize; 3]) -> Tensor<3> {
    Tensor::<3>::from_data(TensorData::new(v, shape), &Device::flex())
}

fn wave(n: usize, k: f32) -> Vec<f32> {
    (0..n).map(|i| (i as f32 * k).sin()).collect()
}

/// The outputs of a trained VAE on fixed inputs (weights files also hold random parameter
/// ids, so their bytes cannot be compared).
fn vae_fingerprint(run: &Path) -> Vec<f32> {
    let (c, vae) = load_run(run, &Device::flex(), |c: &VaeConfig, d| Ok(Vae::new(c, d))).unwrap();
    let post = vae.encode(
        data3(wave(300, 0.3), [1, 100, 3]),
        data3(wave(3 * c.tokens, 0.7), [1, c.tokens, 3]),
    );
    let tokens = vae.decode_tokens(post.mean.clone());
    let f = vae.sdf(&tokens, data3(wave(150, 0.9), [1, 50, 3]));
    let mut out = post.mean.into_data().try_to_vec::<f32>().unwrap();
    out.extend(f.into_data().try_to_vec::<f32>().unwrap());
    out
}

fn denoiser_fingerprint(run: &Path) -> Vec<f32> {
    let (c, den) = load_run(run, &Device::flex(), |c: &DenoiserConfig, d| {
        Ok(Denoiser::new(c, d))
    })
    .unwrap();
    let z = data3(
        wave(2 * c.tokens * c.channels, 0.4),
        [2, c.tokens, c.channels],
    );
    let sigma = Tensor::<1>::from_data(TensorData::new(vec![0.1f32, 1.0], [2]), &Device::flex());
    den.eps_hat(z, sigma, None)
        .into_data()
        .try_to_vec::<f32>()
        .unwrap()
}

#[test]
fn same_seed_same_weights_and_resume_equals_an_uninterrupted_run() {
    let _turn = crate::common::TRAINING
        .lock()
        .unwrap_or_else(|e| e.into_inner());
    let dir = tempfile::tempdir().unwrap();
    let data = dir.path().join("data");
    prepared_shapes(&data, Category::Table, 2);
    let vae_run = |out: &Path, steps: usize, resume: bool| {
        train_vae(
            &data,
            out,
            &tiny_vae(),
            &tiny_train(steps),
            resume,
            &ad(),
            &mut |_| {},
        )
    };
    let full = dir.path().join("full");
    vae_run(&full, 4, false).unwrap();
    let again = dir.path().join("again");
    vae_run(&again, 4, false).unwrap();
    assert!(
        vae_fingerprint(&full) == vae_fingerprint(&again),
        "same seed, same weights"
    );
    // Two steps, a stop, then a resume to four.
    let split = dir.path().join("split");
    vae_run(&split, 2, false).unwrap();
    assert!(vae_fingerprint(&split) != vae_fingerprint(&full));
    let s = vae_run(&split, 4, true).unwrap();
    assert_eq!(s.steps, 4);
    assert!(
        vae_fingerprint(&split) == vae_fingerprint(&full),
        "resume gives the uninterrupted run's weights"
    );
    let csv = std::fs::read_to_string(split.join("loss.csv")).unwrap();
    assert_eq!(csv.lines().count(), 5, "one header and four steps:\n{csv}");
    assert!(split.join("loss.png").exists());
    // Starting over a run without --resume is refused.
    let err = vae_run(&split, 4, false).unwrap_err();
    assert!(err.to_string().contains("--resume"), "{err}");

    // The prior: same for its loop (dropout included).
    let prior_run = |out: &Path, steps: usize, resume: bool| {
        train_prior(
            &full,
            &data,
            out,
            &tiny_denoiser(),
            &tiny_prior_train(steps),
            resume,
            &ad(),
            &mut |_| {},
        )
        .unwrap()
    };
    let p_full = dir.path().join("p_full");
    prior_run(&p_full, 4, false);
    let p_split = dir.path().join("p_split");
    prior_run(&p_split, 2, false);
    prior_run(&p_split, 4, true);
    assert!(
        denoiser_fingerprint(&p_full) == denoiser_fingerprint(&p_split),
        "prior resume"
    );
    let cfg: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(p_full.join("config.json")).unwrap())
            .unwrap();
    let scale = cfg["latent_scale"].as_f64().unwrap();
    assert!(
        scale > 0.0 && scale != 1.0,
        "latent scale measured: {scale}"
    );
}

/// Sharding a batch over threads changes only the rounding: two shards train to the weights
/// of one graph (same initial draws, gradients that add up to the batch's), and a run made
/// before sharding existed (no `shards` in its config) takes one graph.
#[test]
fn sharded_vae_training_matches_one_graph() {
    let _turn = crate::common::TRAINING
        .lock()
        .unwrap_or_else(|e| e.into_inner());
    let dir = tempfile::tempdir().unwrap();
    let data = dir.path().join("data");
    prepared_shapes(&data, Category::Chair, 3);
    let run = |name: &str, shards: usize| {
        let out = dir.path().join(name);
        let mut tc = tiny_train(3);
        tc.batch = 3;
        tc.shards = shards;
        train_vae(&data, &out, &tiny_vae(), &tc, false, &ad(), &mut |_| {}).unwrap();
        vae_fingerprint(&out)
    };
    let (one, two) = (run("one", 1), run("two", 2));
    let scale = one.iter().fold(0.0f32, |m, v| m.max(v.abs()));
    let worst = one
        .iter()
        .zip(&two)
        .fold(0.0f32, |m, (a, b)| m.max((a - b).abs()));
    eprintln!("one graph against two shards: largest difference {worst:.2e}, scale {scale:.3}");
    assert!(scale > 1e-3, "trivial outputs ({scale})");
    assert!(
        worst <= 1e-3 * scale,
        "shards differ from one graph by {worst}"
    );
    // The learning moved the weights well beyond that difference.
    let untrained = {
        let out = dir.path().join("zero");
        let mut tc = tiny_train(1);
        tc.batch = 3;
        tc.lr = 0.0;
        train_vae(&data, &out, &tiny_vae(), &tc, false, &ad(), &mut |_| {}).unwrap();
        vae_fingerprint(&out)
    };
    let moved = one
        .iter()
        .zip(&untrained)
        .fold(0.0f32, |m, (a, b)| m.max((a - b).abs()));
    assert!(
        moved > 20.0 * worst.max(1e-7),
        "training moved the outputs by only {moved}"
    );
    let config: ggl_model::train::TrainVaeConfig = serde_json::from_str("{}").unwrap();
    assert_eq!(config.shards, 1);
    assert_eq!(ggl_model::train::TrainVaeConfig::default().shards, 2);
}

/// The grid VAE under a warm-up and cosine schedule: the same seed gives the same weights, and
/// a run killed after its second step's checkpoint and resumed ends where the uninterrupted
/// one does (the rate of each step depends on the step alone). A time budget stops a run at
/// the first step past it.
#[test]
fn grid_vae_with_a_cosine_schedule_resumes_like_an_uninterrupted_run() {
    use ggl_model::train::LrDecay;
    let _turn = crate::common::TRAINING
        .lock()
        .unwrap_or_else(|e| e.into_inner());
    let dir = tempfile::tempdir().unwrap();
    let data = dir.path().join("data");
    prepared_shapes(&data, Category::Table, 2);
    let mut tc = tiny_train(4);
    tc.warmup_steps = 2;
    tc.lr_decay = LrDecay::Cosine;
    tc.final_lr_fraction = 0.1;
    tc.checkpoint_seconds = 0.0;
    let train = |name: &str| {
        let out = dir.path().join(name);
        train_vae(
            &data,
            &out,
            &tiny_grid_vae(),
            &tc,
            false,
            &ad(),
            &mut |_| {},
        )
        .unwrap();
        out
    };
    let full = train("full");
    assert!(
        vae_fingerprint(&full) == vae_fingerprint(&train("again")),
        "same seed"
    );

    // A checkpoint after every step; the run dies while reporting its third step, before that
    // step's checkpoint, as a kill would leave it.
    let split = dir.path().join("split");
    let killed = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        train_vae(
            &data,
            &split,
            &tiny_grid_vae(),
            &tc,
            false,
            &ad(),
            &mut |r| {
                assert!(r.step < 3, "killed");
            },
        )
    }));
    assert!(killed.is_err());
    assert!(vae_fingerprint(&split) != vae_fingerprint(&full));
    let s = train_vae(
        &data,
        &split,
        &tiny_grid_vae(),
        &tc,
        true,
        &ad(),
        &mut |_| {},
    )
    .unwrap();
    assert_eq!(s.steps, 4);
    assert!(
        vae_fingerprint(&split) == vae_fingerprint(&full),
        "resume gives the uninterrupted run's weights"
    );

    let mut budget = tc.clone();
    budget.max_seconds = Some(1e-9);
    let s = train_vae(
        &data,
        &dir.path().join("budget"),
        &tiny_grid_vae(),
        &budget,
        false,
        &ad(),
        &mut |_| {},
    )
    .unwrap();
    assert_eq!(s.steps, 1, "the budget is spent by the first step");
}

/// A prior over a grid VAE's cells must know where each token sits: without a position
/// embedding it is refused, with one it trains.
#[test]
fn a_prior_over_grid_cells_needs_token_positions() {
    let _turn = crate::common::TRAINING
        .lock()
        .unwrap_or_else(|e| e.into_inner());
    let dir = tempfile::tempdir().unwrap();
    let data = dir.path().join("data");
    prepared_shapes(&data, Category::Chair, 2);
    let vae = dir.path().join("vae");
    let vc = tiny_grid_vae();
    train_vae(&data, &vae, &vc, &tiny_train(2), false, &ad(), &mut |_| {}).unwrap();
    let dc = DenoiserConfig {
        tokens: vc.tokens,
        channels: vc.channels,
        ..tiny_denoiser()
    };
    let err = train_prior(
        &vae,
        &data,
        &dir.path().join("p1"),
        &dc,
        &tiny_prior_train(2),
        false,
        &ad(),
        &mut |_| {},
    )
    .unwrap_err();
    assert!(err.to_string().contains("positions"), "{err}");
    let with = DenoiserConfig {
        positions: true,
        ..dc
    };
    let s = train_prior(
        &vae,
        &data,
        &dir.path().join("p2"),
        &with,
        &tiny_prior_train(2),
        false,
        &ad(),
        &mut |_| {},
    )
    .unwrap();
    assert_eq!(s.steps, 2);
    assert!(s.final_loss.is_finite());
}
