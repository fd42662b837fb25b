use burn::tensor::{Device, Tensor, TensorData};
use ggl_core::rng::seeded;
use ggl_model::denoiser::Denoiser;
use ggl_model::run::{load_run, module_from_bytes, module_to_bytes, save_run};
use ggl_model::vae::Vae;
use rand_distr::{Distribution, StandardNormal};

use crate::common::{tiny_denoiser, tiny_vae};

fn normal(n: usize, seed: u64) -> Vec<f32> {
    let mut rng = seeded(seed);
    (0..n).map(|_| StandardNormal.sample(&mut rng)).collect()
}

#[test]
fn zero_initialised_denoiser_starts_at_loss_one() {
    let device = Device::flex();
    let cfg = tiny_denoiser();
    let model = Denoiser::new(&cfg, &device);
    let (b, m, c) = (256, cfg.tokens, cfg.channels);
    // Unit-variance latents, lognormal sigma as in training.
    let z = Tensor::<3>::from_data(TensorData::new(normal(b * m * c, 1), [b, m, c]), &device);
    let eps = Tensor::<3>::from_data(TensorData::new(normal(b * m * c, 2), [b, m, c]), &device);
    let sig: Vec<f32> = normal(b, 3)
        .iter()
        .map(|n| (-1.2 + 1.2 * n).exp())
        .collect();
    let sig = Tensor::<1>::from_data(TensorData::new(sig, [b]), &device);
    let col = |t: Tensor<1>| t.unsqueeze_dim::<2>(1).unsqueeze_dim::<3>(2);
    let eps_hat = model.eps_hat(z + eps.clone() * col(sig.clone()), sig.clone(), None);
    let loss = ((eps_hat - eps).powi_scalar(2) * col(sig.powi_scalar(2).add_scalar(1.0))).mean();
    let loss = loss.into_data().try_to_vec::<f32>().unwrap()[0];
    assert!((loss - 1.0).abs() < 0.05, "initial loss {loss}");
}

#[test]
fn save_then_load_gives_identical_outputs() {
    let device = Device::flex();
    let dir = tempfile::tempdir().unwrap();
    let cfg = tiny_vae();
    device.seed(5);
    let vae = ggl_model::vae::testing::randomise_sdf_head(Vae::new(&cfg, &device), 2);
    save_run(dir.path(), &cfg, &vae).unwrap();
    let (cfg2, back) = load_run(dir.path(), &device, |c: &ggl_model::vae::VaeConfig, d| {
        Ok(Vae::new(c, d))
    })
    .unwrap();
    assert_eq!(cfg, cfg2);
    let z = Tensor::<3>::from_data(
        TensorData::new(normal(cfg.latent_len(), 4), [1, cfg.tokens, cfg.channels]),
        &device,
    );
    let x = Tensor::<3>::from_data(TensorData::new(normal(300, 5), [1, 100, 3]), &device);
    let a = vae
        .sdf(&vae.decode_tokens(z.clone()), x.clone())
        .into_data()
        .try_to_vec::<f32>()
        .unwrap();
    let b = back
        .sdf(&back.decode_tokens(z), x)
        .into_data()
        .try_to_vec::<f32>()
        .unwrap();
    assert_eq!(a, b);
    assert!(a.iter().any(|v| *v != 0.0));
    // The denoiser too, through bytes (as the CLI's embedded model is loaded).
    let dc = tiny_denoiser();
    let den = Denoiser::new(&dc, &device);
    let bytes = module_to_bytes(&den).unwrap();
    let den2 = module_from_bytes(Denoiser::new(&dc, &device), &bytes, "bytes").unwrap();
    let z = Tensor::<3>::from_data(
        TensorData::new(
            normal(dc.tokens * dc.channels, 6),
            [1, dc.tokens, dc.channels],
        ),
        &device,
    );
    let s = Tensor::<1>::from_data(TensorData::new(vec![0.3f32], [1]), &device);
    let out = |d: &Denoiser| {
        d.eps_hat(z.clone(), s.clone(), None)
            .into_data()
            .try_to_vec::<f32>()
            .unwrap()
    };
    assert!(out(&den) == out(&den2));
}

#[test]
fn weights_that_do_not_match_the_config_are_a_clear_error() {
    let device = Device::flex();
    let dir = tempfile::tempdir().unwrap();
    let cfg = tiny_vae();
    save_run(dir.path(), &cfg, &Vae::new(&cfg, &device)).unwrap();
    // Claim a wider model in config.json than the weights hold.
    let mut wider = cfg.clone();
    wider.width = 64;
    ggl_model::run::write_config(&dir.path().join("config.json"), &wider).unwrap();
    let err = load_run(dir.path(), &device, |c: &ggl_model::vae::VaeConfig, d| {
        Ok(Vae::new(c, d))
    })
    .unwrap_err();
    let msg = err.to_string();
    assert!(
        msg.contains("model.bpk") && msg.contains("weights do not match the config"),
        "{msg}"
    );
    std::fs::write(dir.path().join("config.json"), "{\"tokens\": \"many\"}").unwrap();
    let err = load_run(dir.path(), &device, |c: &ggl_model::vae::VaeConfig, d| {
        Ok(Vae::new(c, d))
    })
    .unwrap_err();
    assert!(
        err.to_string().contains("config.json: invalid config"),
        "{err}"
    );
}
