//! The grid encoder's in-cell features (`grid.local_frequencies`): they start at zero, so a
//! model gains them without changing, and once trained they are part of the posterior.

use burn::tensor::{Device, Tensor, TensorData};
use ggl_model::vae::Vae;

fn posterior_mean(v: &Vae, cloud: &[f32], device: &Device) -> Vec<f32> {
    let n = cloud.len() / 3;
    let x = Tensor::<3>::from_data(TensorData::new(cloud.to_vec(), [1, n, 3]), device);
    v.encode(x.clone(), x)
        .mean
        .into_data()
        .try_to_vec::<f32>()
        .unwrap()
}

#[test]
fn in_cell_features_start_at_zero_and_then_count() {
    let device = Device::flex();
    let plain = crate::common::tiny_grid_vae();
    let mut with_local = plain.clone();
    with_local.grid.local_frequencies = 3;
    let seeded = |cfg: &ggl_model::vae::VaeConfig| {
        ggl_model::seeding::build_seeded(&device, 21, || Vae::new(cfg, &device))
    };
    let trained = seeded(&plain);
    let bytes = ggl_model::run::Weights::to_weights(&trained).unwrap();
    let gained = seeded(&with_local)
        .with_partial_weights(&bytes, "plain.bpk")
        .unwrap();
    let cloud: Vec<f32> = (0..60)
        .flat_map(|i| {
            let t = i as f32;
            [
                0.5 * (t * 0.7).sin(),
                0.4 * (t * 1.1).cos(),
                0.6 * (t * 0.3).sin(),
            ]
        })
        .collect();
    let a = posterior_mean(&trained, &cloud, &device);
    let b = posterior_mean(&gained, &cloud, &device);
    assert!(a.iter().any(|v| v.abs() > 1e-4));
    for (p, q) in a.iter().zip(&b) {
        assert!((p - q).abs() < 1e-6, "{p} against {q}");
    }
    // Trained (here: made non-zero), the in-cell embedding changes the posterior.
    let live = ggl_model::vae::testing::randomise_local_embed(gained, 2);
    let c = posterior_mean(&live, &cloud, &device);
    assert!(a.iter().zip(&c).any(|(p, q)| (p - q).abs() > 1e-3));
}
