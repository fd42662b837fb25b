//! The learned parts at the default model sizes: one VAE training step, one denoiser training
//! step, and the decoder call at the heart of every GG-Langevin step (SDF + exact spatial
//! gradient + backward to the latent on 2.5k query points).

use burn::module::Module;
use burn::optim::{AdamWConfig, GradientsParams};

// The ggl binary's allocator and its settings: mimalloc, keeping freed pages.
#[path = "../crates/ggl-cli/src/alloc.rs"]
mod alloc;
use burn::tensor::{Device, Tensor, TensorData};
use criterion::{Criterion, criterion_group, criterion_main};
use ggl_core::math::Point3;
use ggl_core::rng::seeded;
use ggl_core::sampler::{GgLangevinConfig, IgrConfig, IgrGuidance, gg_langevin};
use ggl_core::sampler::{Overrides, SamplerKind};
use ggl_core::scan::ScanMode;
use ggl_core::scan::{ScanConfig, scan_mesh};
use ggl_core::synth::{Category, ShapeKey, Split, SynthConfig, synthesize};
use ggl_model::default_model;
use ggl_model::denoiser::{Denoiser, DenoiserConfig};
use ggl_model::latent::LatentModel;
use ggl_model::reconstruct::ReconstructConfig;
use ggl_model::reconstruct::{initial_latent, mesh_latent};
use ggl_model::vae::testing::randomise_sdf_head;
use ggl_model::vae::{DecoderTokens, Vae, VaeConfig, VecSetQueryPass};
use rand::RngExt;

fn uniform(n: usize, seed: u64) -> Vec<f32> {
    let mut rng = seeded(seed);
    (0..n).map(|_| rng.random_range(-1.0..1.0)).collect()
}

fn t3(v: Vec<f32>, shape: [usize; 3], d: &Device) -> Tensor<3> {
    Tensor::<3>::from_data(TensorData::new(v, shape), d)
}

fn bench(c: &mut Criterion) {
    alloc::keep_freed_pages();
    let ad = Device::flex().autodiff();
    let vc = VaeConfig::default();
    let dc = DenoiserConfig::default();
    let mut g = c.benchmark_group("model_default_size");
    g.sample_size(10);

    // The decoder call of one GG-Langevin step: token part, SDF at 1024 scan points, SDF and
    // gradient at 1524 eikonal points, loss, backward to z; in one graph on one thread, the
    // weights frozen as in sampling.
    let vae = randomise_sdf_head(Vae::new(&vc, &ad), 1).freeze();
    let z0 = uniform(vc.latent_len(), 2);
    let scan = uniform(1024 * 3, 3);
    let eik = uniform(1524 * 3, 4);
    g.bench_function("decoder_sdf_gradient_backward_2548_points", |b| {
        b.iter(|| {
            let z = t3(z0.clone(), [1, vc.tokens, vc.channels], &ad).require_grad();
            let tokens = vae.decode_tokens(z.clone());
            let f = vae.sdf(&tokens, t3(scan.clone(), [1, 1024, 3], &ad));
            let (_, grad) = vae.sdf_with_gradient(&tokens, t3(eik.clone(), [1, 1524, 3], &ad));
            let eikonal = grad
                .powi_scalar(2)
                .sum_dim(2)
                .sqrt()
                .sub_scalar(1.0)
                .powi_scalar(2)
                .mean();
            let loss = f.abs().mean() + eikonal.mul_scalar(0.1);
            z.grad(&loss.backward()).unwrap()
        })
    });

    // One VAE training step: batch 8, 2048 input points, 2560 queries, eikonal on 512.
    let (bsz, n, q, e) = (8, 2048, 2560, 512);
    let input = uniform(bsz * n * 3, 5);
    let queries = uniform(bsz * vc.tokens * 3, 6);
    let pts = uniform(bsz * q * 3, 7);
    let target = uniform(bsz * q, 8);
    let mut model = Vae::new(&vc, &ad);
    let mut optim = AdamWConfig::new().init();
    // Meshing's decoder call: the SDF at one batch of 4096 points, the latent's tokens
    // computed once, through the decoder's tensors and through the one-pass kernel that
    // `LatentOracle` uses on the CPU.
    let plain = Device::flex();
    let vae_plain = randomise_sdf_head(Vae::new(&vc, &plain), 1);
    let tokens = vae_plain.decode_tokens(t3(z0.clone(), [1, vc.tokens, vc.channels], &plain));
    let batch = uniform(4096 * 3, 5);
    g.bench_function("mesh_sdf_4096_points_tensors", |b| {
        b.iter(|| {
            vae_plain
                .sdf(&tokens, t3(batch.clone(), [1, 4096, 3], &plain))
                .into_data()
        })
    });
    let (Vae::VecSet(v), DecoderTokens::VecSet(t)) = (&vae_plain, &tokens) else {
        panic!("the default architecture is the VecSet");
    };
    let pass = VecSetQueryPass::new(v, t);
    let points: Vec<Point3> = batch
        .chunks_exact(3)
        .map(|p| Point3::new(p[0], p[1], p[2]))
        .collect();
    g.bench_function("mesh_sdf_4096_points_one_pass", |b| {
        b.iter(|| pass.sdf(&points))
    });

    g.bench_function("vae_train_step_batch8", |b| {
        b.iter(|| {
            let post = model.encode(
                t3(input.clone(), [bsz, n, 3], &ad),
                t3(queries.clone(), [bsz, vc.tokens, 3], &ad),
            );
            let noise = t3(
                vec![0.0; bsz * vc.latent_len()],
                [bsz, vc.tokens, vc.channels],
                &ad,
            );
            let tokens = model.decode_tokens(post.sample(noise));
            let points = t3(pts.clone(), [bsz, q, 3], &ad);
            let f = model.sdf(&tokens, points.clone());
            let (_, grad) = model.sdf_with_gradient(&tokens, points.slice([0..bsz, 0..e, 0..3]));
            let t = Tensor::<2>::from_data(TensorData::new(target.clone(), [bsz, q]), &ad);
            let loss = (f - t).abs().mean()
                + grad
                    .powi_scalar(2)
                    .sum_dim(2)
                    .sqrt()
                    .sub_scalar(1.0)
                    .powi_scalar(2)
                    .mean()
                    .mul_scalar(1e-3)
                + post.kl().mul_scalar(1e-3);
            let grads = GradientsParams::from_grads(loss.backward(), &model);
            model = optim.step(1e-4, model.clone(), grads);
        })
    });

    // One denoiser training step: batch 32 latents.
    let mut den = Denoiser::new(&dc, &ad);
    let mut optim = AdamWConfig::new().init();
    let zs = uniform(32 * dc.tokens * dc.channels, 9);
    let eps = uniform(32 * dc.tokens * dc.channels, 10);
    g.bench_function("denoiser_train_step_batch32", |b| {
        b.iter(|| {
            let sig = Tensor::<1>::from_data(TensorData::new(vec![0.3f32; 32], [32]), &ad);
            let z = t3(zs.clone(), [32, dc.tokens, dc.channels], &ad);
            let e = t3(eps.clone(), [32, dc.tokens, dc.channels], &ad);
            let eps_hat = den.eps_hat(z + e.clone().mul_scalar(0.3), sig, None);
            let loss = (eps_hat - e).powi_scalar(2).mean();
            let grads = GradientsParams::from_grads(loss.backward(), &den);
            den = optim.step(1e-4, den.clone(), grads);
        })
    });

    // One whole GG-Langevin step through the sampler traits: scan points and eikonal points
    // drawn, IGR loss and gradient, noise, half-denoising, Adam.
    let lm = LatentModel::new(
        vc.clone(),
        randomise_sdf_head(Vae::new(&vc, &ad), 1),
        dc.clone(),
        Denoiser::new(&dc, &ad),
        ad.clone(),
    );
    let scan: Vec<Point3> = uniform(4000 * 3, 11)
        .chunks(3)
        .map(|c| Point3::new(c[0], c[1], c[2]) * 0.8)
        .collect();
    let guidance = IgrGuidance {
        model: &lm,
        scan: &scan,
        config: IgrConfig::default(),
    };
    let one_step = GgLangevinConfig {
        steps: 1,
        ..GgLangevinConfig::sparse()
    };
    let u0 = uniform(vc.latent_len(), 12);
    let mut rng = seeded(13);
    g.bench_function("gg_langevin_step", |b| {
        b.iter(|| gg_langevin(&lm, &guidance, &u0, &one_step, &mut rng, &mut |_| {}))
    });
    g.finish();
}

/// The model built into ggl, on a sparse scan of a held-out chair: one GG-Langevin step at
/// the paper's sparse settings, and meshing the encoder's latent (decoder tokens once,
/// hierarchical marching cubes) at 128^3 and 256^3.
fn bench_embedded(c: &mut Criterion) {
    alloc::keep_freed_pages();
    let ad = Device::flex().autodiff();
    let model = default_model(&ad).expect("embedded model");
    let key = ShapeKey {
        category: Category::Chair,
        split: Split::Test,
        seed: 0,
        index: 0,
    };
    let chair = synthesize(&key, &SynthConfig { resolution: 128 }).expect("chair");
    let (scan, _) = scan_mesh(&chair.mesh, &ScanConfig::default(), 1).expect("scan");
    let mut cfg = ReconstructConfig::new(
        ScanMode::Sparse,
        SamplerKind::GgLangevin,
        &Overrides::default(),
    )
    .expect("settings");
    cfg.seed = 2;
    let start = initial_latent(&model, &scan, &cfg, 0).expect("encoding");
    let (points, u0, mut rng) = (start.scan, start.u0, start.rng);
    let guidance = IgrGuidance {
        model: &model,
        scan: &points,
        config: cfg.igr,
    };
    let one_step = GgLangevinConfig {
        steps: 1,
        ..GgLangevinConfig::sparse()
    };
    let mut g = c.benchmark_group("embedded_model");
    g.sample_size(10);
    g.bench_function("gg_langevin_step", |b| {
        b.iter(|| gg_langevin(&model, &guidance, &u0, &one_step, &mut rng, &mut |_| {}))
    });
    for res in [128, 256] {
        g.bench_function(format!("mesh_extraction_{res}"), |b| {
            b.iter(|| mesh_latent(&model, &u0, res).expect("surface"))
        });
    }
    g.finish();
}

criterion_group!(benches, bench, bench_embedded);
criterion_main!(benches);
