//! The encoder as the reconstruction uses it: the input count it was trained with, and the
//! `encoder` baseline on the posterior's mean.

use burn::tensor::Device;
use ggl_core::PointCloud;
use ggl_core::math::Point3;
use ggl_model::reconstruct::{
    InputFrame, ReconstructConfig, Sampler, initial_latent, load_model, mesh_latent, reconstruct,
};
use ggl_model::run::{save_run, write_config};
use ggl_model::vae::Vae;
use ggl_model::vae::testing::{field_median, randomise_sdf_head, shift_sdf_bias};

use crate::common::{tiny_train, tiny_vae};

fn cloud(n: usize) -> PointCloud {
    let pts: Vec<Point3> = (0..n)
        .map(|i| {
            let t = i as f32;
            Point3::new(
                (t * 0.31).cos() * 0.6,
                (t * 0.73).sin() * 0.5,
                (t * 0.17).cos() * 0.4,
            )
        })
        .collect();
    PointCloud::new(pts, None).unwrap()
}

fn config(encoder_points: Option<usize>) -> ReconstructConfig {
    ReconstructConfig {
        sampler: Sampler::Encoder,
        igr: Default::default(),
        seed: 4,
        samples: 1,
        resolution: 24,
        encoder_points,
        frame: InputFrame::Auto,
        partial: false,
        smooth_iterations: 0,
    }
}

/// A model folder whose VAE trained on 300 input points encodes 300 points of a scan by
/// default (not the paper's 2048), and the `encoder` baseline decodes the posterior's mean,
/// not a draw from it.
#[test]
fn the_encoder_sees_its_training_count_and_the_baseline_decodes_the_mean() {
    let device = Device::flex().autodiff();
    let dir = tempfile::tempdir().unwrap();
    let vc = tiny_vae();
    let plain = Device::flex();
    let vae = ggl_model::seeding::build_seeded(&plain, 5, || Vae::new(&vc, &plain));
    let vae = randomise_sdf_head(vae, 9);
    let vae_dir = dir.path().join("vae");
    save_run(&vae_dir, &vc, &vae).unwrap();
    let mut tc = tiny_train(1);
    tc.data.input_points = 300;
    write_config(&vae_dir.join("train.json"), &tc).unwrap();

    let model = load_model(dir.path(), &device).unwrap();
    assert_eq!(model.encoder_points, 300);
    let scan = cloud(3000);
    let start = |n: Option<usize>| initial_latent(&model, &scan, &config(n), 0).unwrap();
    assert_eq!(start(None).u0, start(Some(300)).u0);
    assert_ne!(start(None).u0, start(Some(2048)).u0);

    // Centre the untrained field on its surface so that there is one to mesh.
    let s = start(None);
    let median = field_median(&model.vae, model.vae_latent(&s.mean));
    save_run(&vae_dir, &vc, &shift_sdf_bias(vae, -median)).unwrap();
    let model = load_model(dir.path(), &device).unwrap();
    let s = start(None);
    assert_ne!(s.mean, s.u0, "the posterior has spread");
    let out = reconstruct(&model, &scan, &config(None), 0, &mut |_| {}).unwrap();
    let (from_mean, _) = mesh_latent(&model, &s.mean, 24).unwrap();
    assert_eq!(out.mesh.vertices, from_mean.denormalized(&s.frame).vertices);
    if let Ok((from_sample, _)) = mesh_latent(&model, &s.u0, 24) {
        assert_ne!(
            out.mesh.vertices,
            from_sample.denormalized(&s.frame).vertices
        );
    }
}
