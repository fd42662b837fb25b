//! Decoder-only training (`freeze_encoder`): the encoder's weights, and so every latent, stay
//! as they start, while the decoder learns; without it both move.

use burn::tensor::{Device, Tensor, TensorData};
use ggl_core::rng::seeded;
use ggl_core::synth::Category;
use ggl_model::run::{load_run, save_run};
use ggl_model::train::train_vae;
use ggl_model::vae::{Vae, VaeConfig};
use rand::RngExt;

use crate::common::{
    TRAINING, prepared_shapes, tiny_bspline_grid_vae, tiny_grid_vae, tiny_train, tiny_vae,
};

fn values<const D: usize>(t: Tensor<D>) -> Vec<f32> {
    t.into_data().try_to_vec::<f32>().unwrap()
}

fn cloud(n: usize, seed: u64, device: &Device) -> Tensor<3> {
    let mut rng = seeded(seed);
    let v: Vec<f32> = (0..3 * n).map(|_| rng.random_range(-0.8..0.8)).collect();
    Tensor::from_data(TensorData::new(v, [1, n, 3]), device)
}

/// The posterior mean and log-variance of one fixed cloud, and the decoded SDF of a fixed
/// latent at fixed queries.
fn encoding_and_field(vae: &Vae, config: &VaeConfig) -> (Vec<f32>, Vec<f32>) {
    let device = Device::flex();
    let points = cloud(256, 3, &device);
    let queries = points
        .clone()
        .slice([0..1, 0..config.query_tokens().max(1), 0..3]);
    let posterior = vae.encode(points, queries);
    let mut encoding = values(posterior.mean.clone());
    encoding.extend(values(posterior.log_var));
    let z = Tensor::<3>::from_data(
        TensorData::new(
            (0..posterior.mean.dims().iter().product::<usize>())
                .map(|i| (i as f32 * 0.37).sin())
                .collect(),
            posterior.mean.dims(),
        ),
        &device,
    );
    let field = values(vae.sdf(&vae.decode_tokens(z), cloud(64, 4, &device)));
    (encoding, field)
}

fn max_change(a: &[f32], b: &[f32]) -> f32 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f32::max)
}

/// Train `config` for 3 steps from the saved `start` model, the encoder frozen or not; the
/// encoding's and the field's largest changes.
fn changes(start_config: &VaeConfig, config: &VaeConfig, freeze: bool) -> (f32, f32) {
    let _turn = TRAINING.lock().unwrap_or_else(|e| e.into_inner());
    let dir = tempfile::tempdir().unwrap();
    let data = dir.path().join("data");
    prepared_shapes(&data, Category::Chair, 2);
    let start = dir.path().join("start");
    let flex = Device::flex();
    let model = ggl_model::seeding::build_seeded(&flex, 7, || Vae::new(start_config, &flex));
    let model = ggl_model::vae::testing::randomise_sdf_head(model, 6);
    save_run(&start, start_config, &model).unwrap();
    let (_, before) = load_run(&start, &flex, |c: &VaeConfig, d| Ok(Vae::new(c, d))).unwrap();
    let mut train = tiny_train(3);
    train.init = Some(start.clone());
    train.freeze_encoder = freeze;
    train.kl_weight = 1.0;
    let out = dir.path().join("run");
    train_vae(
        &data,
        &out,
        config,
        &train,
        false,
        &flex.clone().autodiff(),
        &mut |_| {},
    )
    .unwrap();
    let (_, after) = load_run(&out, &flex, |c: &VaeConfig, d| Ok(Vae::new(c, d))).unwrap();
    let (e0, f0) = encoding_and_field(&before, start_config);
    let (e1, f1) = encoding_and_field(&after, config);
    (max_change(&e0, &e1), max_change(&f0, &f1))
}

/// Frozen, the posterior stays to the last bit while the decoder learns; unfrozen, it moves.
fn assert_frozen_encoder_keeps_latents(start: &VaeConfig, config: &VaeConfig) {
    let (encoding, field) = changes(start, config, true);
    assert_eq!(encoding, 0.0, "the frozen encoder's posterior moved");
    assert!(field > 1e-5, "the decoder did not learn: {field}");
    let (encoding, _) = changes(start, config, false);
    assert!(
        encoding > 1e-5,
        "the unfrozen encoder did not move: {encoding}"
    );
}

/// The grid model fine-tuned into the B-spline read-out with its encoder frozen.
#[test]
fn a_frozen_encoder_keeps_the_grid_models_latents() {
    assert_frozen_encoder_keeps_latents(&tiny_grid_vae(), &tiny_bspline_grid_vae());
}

/// The same for the VecSet, whose point embedding (shared with the decoder's queries) stays
/// with the encoder.
#[test]
fn a_frozen_encoder_keeps_the_vecsets_latents() {
    assert_frozen_encoder_keeps_latents(&tiny_vae(), &tiny_vae());
}
