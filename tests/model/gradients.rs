use burn::tensor::{Device, Tensor, TensorData};
use ggl_model::vae::{Vae, VaeConfig};

fn tiny() -> VaeConfig {
    VaeConfig {
        tokens: 8,
        channels: 4,
        width: 32,
        heads: 2,
        encoder_blocks: 1,
        decoder_blocks: 1,
        frequencies: 4,
        ff_mult: 2,
    }
}

fn tensor3(v: Vec<f32>, shape: [usize; 3], device: &Device) -> Tensor<3> {
    Tensor::<3>::from_data(TensorData::new(v, shape), device)
}

fn vals(t: Tensor<2>) -> Vec<f32> {
    t.into_data().try_to_vec::<f32>().unwrap()
}

/// A VAE whose SDF head is not zero, so gradients are not trivially zero.
fn vae(device: &Device) -> Vae {
    device.seed(3);
    let v = Vae::new(&tiny(), device);
    ggl_model::vae::testing::randomise_sdf_head(v, 7)
}

fn latent(device: &Device) -> Tensor<3> {
    let z: Vec<f32> = (0..8 * 4).map(|i| ((i as f32) * 0.37).sin()).collect();
    tensor3(z, [1, 8, 4], device)
}

fn points() -> Vec<f32> {
    (0..20 * 3)
        .map(|i| ((i as f32) * 0.71).cos() * 0.8)
        .collect()
}

#[test]
fn spatial_gradient_matches_central_differences() {
    let device = Device::flex();
    let vae = vae(&device);
    let tokens = vae.decode_tokens(latent(&device));
    let x = points();
    let (_, g) = vae.sdf_with_gradient(&tokens, tensor3(x.clone(), [1, 20, 3], &device));
    let g = g.into_data().try_to_vec::<f32>().unwrap();
    let h = 1e-3;
    let mut worst: f32 = 0.0;
    let mut scale: f32 = 0.0;
    for a in 0..3 {
        let shift = |s: f32| {
            let mut y = x.clone();
            for n in 0..20 {
                y[n * 3 + a] += s;
            }
            vals(vae.sdf(&tokens, tensor3(y, [1, 20, 3], &device)))
        };
        let (p, m) = (shift(h), shift(-h));
        for n in 0..20 {
            let fd = (p[n] - m[n]) / (2.0 * h);
            worst = worst.max((fd - g[n * 3 + a]).abs());
            scale = scale.max(fd.abs());
        }
    }
    eprintln!("df/dx: largest difference {worst:.2e}, gradient scale {scale:.3}");
    assert!(scale > 1e-3, "gradient is trivially small ({scale})");
    assert!(
        worst < 2e-2 * scale,
        "largest difference {worst} against a gradient scale {scale}"
    );
}

#[test]
fn eikonal_gradient_in_the_latent_matches_central_differences() {
    let device = Device::flex();
    let ad = device.clone().autodiff();
    let vae_ad = vae(&ad);
    let x = tensor3(points(), [1, 20, 3], &ad);
    let eikonal = |vae: &Vae, z: Tensor<3>, x: Tensor<3>| -> Tensor<1> {
        let tokens = vae.decode_tokens(z);
        let (_, g) = vae.sdf_with_gradient(&tokens, x);
        (g.powi_scalar(2).sum_dim(2).sqrt().sub_scalar(1.0))
            .powi_scalar(2)
            .mean()
    };
    let z = latent(&ad).require_grad();
    let e = eikonal(&vae_ad, z.clone(), x.clone());
    let grads = e.backward();
    let gz = z
        .grad(&grads)
        .unwrap()
        .into_data()
        .try_to_vec::<f32>()
        .unwrap();
    // Central differences with the same model (no gradient asked for).
    let z0 = latent(&device).into_data().try_to_vec::<f32>().unwrap();
    let h = 1e-2;
    let mut worst: f32 = 0.0;
    let mut scale: f32 = 0.0;
    for i in (0..z0.len()).step_by(3) {
        let at = |s: f32| {
            let mut z = z0.clone();
            z[i] += s;
            eikonal(&vae_ad, tensor3(z, [1, 8, 4], &ad), x.clone())
                .into_data()
                .try_to_vec::<f32>()
                .unwrap()[0]
        };
        let fd = (at(h) - at(-h)) / (2.0 * h);
        worst = worst.max((fd - gz[i]).abs());
        scale = scale.max(fd.abs());
    }
    eprintln!("d eikonal/dz: largest difference {worst:.2e}, gradient scale {scale:.3}");
    assert!(
        scale > 1e-4,
        "eikonal gradient is trivially small ({scale})"
    );
    assert!(
        worst < 3e-2 * scale,
        "largest difference {worst} against a gradient scale {scale}"
    );
}
