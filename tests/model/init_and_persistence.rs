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
    let vae = ggl_model::seeding::build_seeded(&device, 5, || Vae::new(&cfg, &device));
    let vae = ggl_model::vae::testing::randomise_sdf_head(vae, 2);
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

/// The noise level is embedded, not hashed: by default neighbouring sigmas (2% apart) get
/// almost the same features, as with EDM's `c_noise = ln(sigma) / 4` fed straight to the
/// sinusoids. A config file without `noise_scale` keeps the factor 1000 that earlier models
/// were trained with, under which the same neighbours get unrelated features.
#[test]
fn the_noise_embedding_varies_smoothly_with_sigma() {
    use ggl_model::denoiser::DenoiserConfig;
    let device = Device::flex();
    let similarity = |cfg: &DenoiserConfig| {
        let den = Denoiser::new(cfg, &device);
        let c = Tensor::<1>::from_data(
            TensorData::new(vec![0.1f32.ln() / 4.0, 0.102f32.ln() / 4.0], [2]),
            &device,
        );
        let f = den
            .noise_features(c)
            .into_data()
            .try_to_vec::<f32>()
            .unwrap();
        let (a, b) = f.split_at(f.len() / 2);
        let dot: f32 = a.iter().zip(b).map(|(x, y)| x * y).sum();
        let norm = |v: &[f32]| v.iter().map(|x| x * x).sum::<f32>().sqrt();
        dot / (norm(a) * norm(b))
    };
    let default = tiny_denoiser();
    assert_eq!(default.noise_scale, 1.0);
    let smooth = similarity(&default);
    let legacy: DenoiserConfig = serde_json::from_str(r#"{"tokens": 16, "channels": 4}"#).unwrap();
    assert_eq!(legacy.noise_scale, 1000.0);
    let hashed = similarity(&DenoiserConfig {
        noise_scale: legacy.noise_scale,
        ..tiny_denoiser()
    });
    eprintln!(
        "cosine similarity of the features of sigma 0.1 and 0.102: {smooth} (factor 1), {hashed} (factor 1000)"
    );
    assert!(smooth > 0.999, "{smooth}");
    assert!(hashed < 0.9, "{hashed}");
}

/// A model folder holding only a VAE loads for the samplers that need no prior, and the
/// others refuse it with an error that says why.
#[test]
fn a_model_folder_without_a_prior_serves_the_encoder_only() {
    use ggl_model::reconstruct::{InputFrame, ReconstructConfig, Sampler, load_model, reconstruct};
    let device = Device::flex().autodiff();
    let dir = tempfile::tempdir().unwrap();
    let cfg = tiny_vae();
    save_run(&dir.path().join("vae"), &cfg, &Vae::new(&cfg, &device)).unwrap();
    let model = load_model(dir.path(), &device).unwrap();
    assert!(!model.prior_trained);
    let pts: Vec<ggl_core::math::Point3> = (0..500)
        .map(|i| {
            let t = i as f32;
            ggl_core::math::Point3::new(
                (t * 0.3).cos() * 0.5,
                (t * 0.7).sin() * 0.5,
                (t * 0.11).cos() * 0.5,
            )
        })
        .collect();
    let cloud = ggl_core::PointCloud::new(pts, None).unwrap();
    let mut rc = ReconstructConfig {
        sampler: Sampler::GgLangevin(ggl_core::sampler::GgLangevinConfig::sparse()),
        igr: Default::default(),
        seed: 0,
        samples: 1,
        resolution: 16,
        encoder_points: Some(256),
        frame: InputFrame::Auto,
        partial: false,
        smooth_iterations: 0,
    };
    let err = reconstruct(&model, &cloud, &rc, 0, &mut |_| {})
        .err()
        .expect("refused");
    assert!(err.to_string().contains("prior"), "{err}");
    rc.sampler = Sampler::Encoder;
    // An untrained VAE may decode no surface; what matters is that it is not refused.
    if let Err(e) = reconstruct(&model, &cloud, &rc, 0, &mut |_| {}) {
        assert!(!e.to_string().contains("prior"), "{e}");
    }
}

/// A model's digest depends on its weights and configs, not on where it was loaded from:
/// `ggl bench` records it, so that a folder resumed with another model is refused.
#[test]
fn the_digest_tells_models_apart_and_survives_a_reload() {
    use ggl_model::reconstruct::load_model;
    use ggl_model::seeding::build_seeded;
    let device = Device::flex().autodiff();
    let cfg = tiny_vae();
    let folder = |seed: u64, prior: bool| {
        let dir = tempfile::tempdir().unwrap();
        let vae = build_seeded(&device, seed, || Vae::new(&cfg, &device));
        save_run(&dir.path().join("vae"), &cfg, &vae).unwrap();
        if prior {
            let dc = tiny_denoiser();
            let den = build_seeded(&device, seed, || Denoiser::new(&dc, &device));
            save_run(&dir.path().join("prior"), &dc, &den).unwrap();
        }
        dir
    };
    let digest = |dir: &tempfile::TempDir| load_model(dir.path(), &device).unwrap().digest();
    let (a, b) = (folder(1, true), folder(2, true));
    let a_again = tempfile::tempdir().unwrap();
    for f in [
        "vae/config.json",
        "vae/model.bpk",
        "prior/config.json",
        "prior/model.bpk",
    ] {
        let to = a_again.path().join(f);
        std::fs::create_dir_all(to.parent().unwrap()).unwrap();
        std::fs::copy(a.path().join(f), to).unwrap();
    }
    let d = digest(&a);
    assert_eq!(d.len(), 16);
    assert_eq!(d, digest(&a), "the same folder loaded twice");
    assert_eq!(d, digest(&a_again), "the same weights in another folder");
    assert_ne!(d, digest(&b), "other weights");
    assert_ne!(
        d,
        digest(&folder(1, false)),
        "the same VAE without its prior"
    );
}

/// A grid model's weights start a model with the finer grid (`ggl train vae --init`): the
/// finer grid's projection starts at zero, so the new model's field is the old one's until
/// training moves it; the other way round, a file with tensors the model lacks is refused.
#[test]
fn a_grid_models_weights_start_the_same_model_with_a_finer_grid() {
    let _turn = crate::common::TRAINING
        .lock()
        .unwrap_or_else(|e| e.into_inner());
    let device = Device::flex();
    let coarse_cfg = crate::common::tiny_grid_vae();
    let fine_cfg = crate::common::tiny_fine_grid_vae();
    let seeded =
        |seed, cfg| ggl_model::seeding::build_seeded(&device, seed, || Vae::new(cfg, &device));
    let coarse = ggl_model::vae::testing::randomise_sdf_head(seeded(8, &coarse_cfg), 3);
    let bytes = ggl_model::run::Weights::to_weights(&coarse).unwrap();
    let fine = seeded(9, &fine_cfg)
        .with_partial_weights(&bytes, "coarse.bpk")
        .unwrap();
    let z = Tensor::<3>::from_data(
        TensorData::new(
            normal(coarse_cfg.latent_len(), 4),
            [1, coarse_cfg.tokens, coarse_cfg.channels],
        ),
        &device,
    );
    let x = Tensor::<3>::from_data(TensorData::new(normal(300, 5), [1, 100, 3]), &device);
    let field = |v: &Vae| {
        v.sdf(&v.decode_tokens(z.clone()), x.clone().mul_scalar(0.4))
            .into_data()
            .try_to_vec::<f32>()
            .unwrap()
    };
    let (a, b) = (field(&coarse), field(&fine));
    assert!(a.iter().any(|v| *v != 0.0));
    for (p, q) in a.iter().zip(&b) {
        assert!((p - q).abs() < 1e-6, "{p} against {q}");
    }
    // The finer grid does change the field once its projection is not zero.
    let moved = field(&ggl_model::vae::testing::randomise_fine_projection(
        fine.clone(),
        1,
    ));
    assert!(a.iter().zip(&moved).any(|(p, q)| (p - q).abs() > 1e-4));
    // Weights with the finer grid do not go into a model without it.
    let fine_bytes = ggl_model::run::Weights::to_weights(&fine).unwrap();
    let err = Vae::new(&coarse_cfg, &device)
        .with_partial_weights(&fine_bytes, "fine.bpk")
        .unwrap_err();
    assert!(err.to_string().contains("fine.bpk"), "{err}");
}

/// burn's random stream is one for the process: models built with `build_seeded` on several
/// threads at once get the weights each seed gives alone. (With `Device::seed` followed by
/// `Vae::new`, each model's lazily drawn parameters took turns on the stream with the others'.)
///
/// The harness's other tests build models too, and a lazily drawn parameter outside
/// `build_seeded` takes from the stream unheld; so the check runs in a child process of this
/// test binary that runs this test alone.
#[test]
fn models_seeded_on_several_threads_at_once_get_the_weights_of_their_seed() {
    const NAME: &str = "init_and_persistence::models_seeded_on_several_threads_at_once_get_the_weights_of_their_seed";
    if std::env::var_os("GGL_SEEDING_ALONE").is_none() {
        let out = std::process::Command::new(std::env::current_exe().unwrap())
            .args(["--exact", NAME, "--test-threads=1"])
            .env("GGL_SEEDING_ALONE", "1")
            .output()
            .unwrap();
        let stdout = String::from_utf8_lossy(&out.stdout);
        assert!(
            out.status.success() && stdout.contains("1 passed"),
            "{stdout}{}",
            String::from_utf8_lossy(&out.stderr)
        );
        return;
    }
    use burn::module::{Module, ModuleVisitor, Param};
    use ggl_model::seeding::build_seeded;
    /// Every float parameter's values, in the module's order.
    struct Values(Vec<f32>);
    impl ModuleVisitor for Values {
        fn visit_float<const D: usize>(&mut self, param: &Param<Tensor<D>>) {
            let v = param.val().into_data().try_to_vec::<f32>().unwrap();
            self.0.extend(v);
        }
    }
    let device = Device::flex();
    let cfg = tiny_vae();
    let weights = |seed: u64| {
        let vae = build_seeded(&device, seed, || Vae::new(&cfg, &device));
        let mut values = Values(Vec::new());
        vae.visit(&mut values);
        values.0
    };
    let alone: Vec<Vec<f32>> = (0..4).map(weights).collect();
    assert_ne!(alone[0], alone[1], "different seeds give different weights");
    for _ in 0..3 {
        let together: Vec<Vec<f32>> = std::thread::scope(|s| {
            let handles: Vec<_> = (0..4u64)
                .map(|seed| s.spawn(move || weights(seed)))
                .collect();
            handles.into_iter().map(|h| h.join().unwrap()).collect()
        });
        assert!(
            together == alone,
            "a model built beside others got other weights"
        );
    }
}
