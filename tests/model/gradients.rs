use burn::tensor::{Device, Tensor, TensorData};
use ggl_model::vae::{Vae, VaeConfig};

fn tiny() -> VaeConfig {
    ggl_model::vae::testing::tiny_vecset(8)
}

/// A grid model with the same latent shape as [`tiny`] (2^3 cells of 4 channels).
fn tiny_grid() -> VaeConfig {
    crate::common::tiny_grid_vae()
}

fn tensor3(v: Vec<f32>, shape: [usize; 3], device: &Device) -> Tensor<3> {
    Tensor::<3>::from_data(TensorData::new(v, shape), device)
}

fn vals(t: Tensor<2>) -> Vec<f32> {
    t.into_data().try_to_vec::<f32>().unwrap()
}

/// A VAE whose SDF head is not zero, so gradients are not trivially zero.
fn vae(config: &VaeConfig, device: &Device) -> Vae {
    let v = ggl_model::seeding::build_seeded(device, 3, || Vae::new(config, device));
    let v = ggl_model::vae::testing::randomise_fine_projection(v, 5);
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
    spatial_gradient_check(&tiny(), 1e-3);
}

/// The grid model's field is piecewise smooth (ReLU kinks, and trilinear weights that change
/// form at cell centres), so a difference quotient that straddles a kink is not a derivative:
/// components whose quotients at steps h and h/2, or whose one-sided quotients, disagree are
/// skipped, and most must remain.
#[test]
fn grid_spatial_gradient_matches_central_differences() {
    spatial_gradient_check(&tiny_grid(), 1e-3);
}

fn spatial_gradient_check(config: &VaeConfig, h: f32) {
    let device = Device::flex();
    let vae = vae(config, &device);
    let tokens = vae.decode_tokens(latent(&device));
    let x = points();
    let (f0, g) = vae.sdf_with_gradient(&tokens, tensor3(x.clone(), [1, 20, 3], &device));
    let (f0, g) = (vals(f0), g.into_data().try_to_vec::<f32>().unwrap());
    let mut worst: f32 = 0.0;
    let mut scale: f32 = 0.0;
    let mut checked = 0;
    for a in 0..3 {
        let shift = |s: f32| {
            let mut y = x.clone();
            for n in 0..20 {
                y[n * 3 + a] += s;
            }
            vals(vae.sdf(&tokens, tensor3(y, [1, 20, 3], &device)))
        };
        let (p, m, p2, m2) = (shift(h), shift(-h), shift(h / 2.0), shift(-h / 2.0));
        for n in 0..20 {
            let fd = (p[n] - m[n]) / (2.0 * h);
            let half = (p2[n] - m2[n]) / h;
            // Where the field is smooth, the second difference at step h is four times the
            // one at h/2; a kink at distance d within the step breaks that by about the jump
            // in slope when d is small, where the central quotients at h and h/2 can agree.
            // Together they leave unseen only jumps below 0.016 (an error below 0.008).
            let second = |p: f32, m: f32| p - 2.0 * f0[n] + m;
            let kink = (second(p[n], m[n]) - 4.0 * second(p2[n], m2[n])).abs() / h;
            let tol = fd.abs().max(1.0);
            if (fd - half).abs() > 1e-3 * tol || kink > 1e-2 * tol {
                continue;
            }
            checked += 1;
            worst = worst.max((fd - g[n * 3 + a]).abs());
            scale = scale.max(fd.abs());
        }
    }
    eprintln!(
        "df/dx: {checked} of 60 components smooth, largest difference {worst:.2e}, gradient scale {scale:.3}"
    );
    assert!(checked >= 45, "only {checked} of 60 components are smooth");
    assert!(scale > 1e-3, "gradient is trivially small ({scale})");
    assert!(
        worst < 2e-2 * scale,
        "largest difference {worst} against a gradient scale {scale}"
    );
}

/// The same with the finer feature grid, whose cells are half as wide.
#[test]
fn fine_grid_spatial_gradient_matches_central_differences() {
    spatial_gradient_check(&crate::common::tiny_fine_grid_vae(), 1e-3);
}

/// The same with the B-spline interpolation, whose 27 weights per query and their
/// derivatives are computed apart from the trilinear ones.
#[test]
fn bspline_grid_spatial_gradient_matches_central_differences() {
    spatial_gradient_check(&crate::common::tiny_bspline_grid_vae(), 1e-3);
}

#[test]
fn eikonal_gradient_in_the_latent_matches_central_differences() {
    eikonal_gradient_check(&tiny());
}

/// Its convolutions amplified as the finer grid's below, for the same reason.
#[test]
fn grid_eikonal_gradient_in_the_latent_matches_central_differences() {
    eikonal_gradient_check_at(&tiny_grid(), 2.0);
}

/// The finer grid's freshly initialised convolutions shrink the latent's features at each
/// layer, and with them the eikonal term's dependence on the latent: convolutions with
/// larger weights bring it back to where central differences resolve it.
#[test]
fn fine_grid_eikonal_gradient_in_the_latent_matches_central_differences() {
    eikonal_gradient_check_at(&crate::common::tiny_fine_grid_vae(), 3.0);
}

#[test]
fn bspline_grid_eikonal_gradient_in_the_latent_matches_central_differences() {
    eikonal_gradient_check_at(&crate::common::tiny_bspline_grid_vae(), 2.0);
}

fn eikonal_gradient_check(config: &VaeConfig) {
    eikonal_gradient_check_at(config, 1.0);
}

/// The check with the grid decoder's convolutions amplified by `amplify`.
fn eikonal_gradient_check_at(config: &VaeConfig, amplify: f32) {
    // Initialisation draws from the device's one random stream: one test at a time.
    let _turn = crate::common::TRAINING
        .lock()
        .unwrap_or_else(|e| e.into_inner());
    let device = Device::flex();
    let ad = device.clone().autodiff();
    let vae_ad = ggl_model::vae::testing::amplify_grid_decoder(vae(config, &ad), amplify);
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
    // Central differences with the same model (no gradient asked for). The grid model's
    // ReLUs make the term piecewise smooth in z: a component whose quotients at steps h and
    // h/2 disagree straddles a kink and is skipped, and a third must remain.
    let z0 = latent(&device).into_data().try_to_vec::<f32>().unwrap();
    let h = 1e-2;
    let mut worst: f32 = 0.0;
    let mut scale: f32 = 0.0;
    let (mut checked, mut tried) = (0, 0);
    for i in 0..z0.len() {
        let at = |s: f32| {
            let mut z = z0.clone();
            z[i] += s;
            eikonal(&vae_ad, tensor3(z, [1, 8, 4], &ad), x.clone())
                .into_data()
                .try_to_vec::<f32>()
                .unwrap()[0]
        };
        let quotient = |h: f32| (at(h) - at(-h)) / (2.0 * h);
        let (fd, half) = (quotient(h), quotient(h / 2.0));
        tried += 1;
        if (fd - half).abs() > 0.01 * fd.abs() + 1e-6 {
            continue;
        }
        checked += 1;
        worst = worst.max((fd - gz[i]).abs());
        scale = scale.max(fd.abs());
    }
    eprintln!(
        "d eikonal/dz: {checked} of {tried} components smooth, largest difference {worst:.2e}, gradient scale {scale:.2e}"
    );
    assert!(
        checked >= 8 && 3 * checked >= tried,
        "only {checked} of {tried} components are smooth"
    );
    assert!(
        scale > 1e-4,
        "eikonal gradient is trivially small ({scale})"
    );
    assert!(
        worst < 3e-2 * scale,
        "largest difference {worst} against a gradient scale {scale}"
    );
}

/// The IGR loss of the sampling model, differentiated in parts on several threads: the same
/// loss and gradient as one graph over all points, and a gradient that matches central
/// differences of the loss.
#[test]
fn igr_loss_in_parts_matches_one_graph_and_finite_differences() {
    igr_loss_in_parts_check(&tiny(), 1.0);
}

/// The same for the grid model, whose parts compute the feature grid only at the cells
/// their points read. Its convolutions amplified, as for the eikonal check, so that the
/// latent's gradient is well above what single precision resolves.
#[test]
fn grid_igr_loss_in_parts_matches_one_graph_and_finite_differences() {
    igr_loss_in_parts_check(&tiny_grid(), 1.5);
}

fn igr_loss_in_parts_check(config: &VaeConfig, amplify: f32) {
    use ggl_core::math::Point3;
    use ggl_core::sampler::{LatentSdf, LossWeights};
    use ggl_model::denoiser::{Denoiser, DenoiserConfig};
    use ggl_model::latent::LatentModel;

    let ad = Device::flex().autodiff();
    let dc = DenoiserConfig {
        tokens: 8,
        channels: 4,
        width: 16,
        heads: 2,
        blocks: 1,
        noise_embedding: 8,
        latent_scale: 1.3,
        ..Default::default()
    };
    let model = LatentModel::new(
        config.clone(),
        ggl_model::vae::testing::amplify_grid_decoder(vae(config, &ad), amplify),
        dc.clone(),
        Denoiser::new(&dc, &ad),
        ad.clone(),
    );
    let pts = |n: usize, phase: f32| -> Vec<Point3> {
        (0..n)
            .map(|i| {
                let t = i as f32 + phase;
                Point3::new(
                    (t * 0.71).cos() * 0.8,
                    (t * 1.3).sin() * 0.7,
                    (t * 0.37).cos() * 0.6,
                )
            })
            .collect()
    };
    // Odd sizes, so that the parts are uneven.
    let (surface, eikonal, uniform) = (pts(37, 0.0), pts(51, 0.5), pts(25, 0.25));
    let w = LossWeights {
        lambda: 0.1,
        mu: 0.05,
        alpha: 10.0,
    };
    let u: Vec<f32> = (0..8 * 4).map(|i| ((i as f32) * 0.37).sin()).collect();
    let l = model.igr_loss(&u, &surface, &eikonal, &uniform, &w);
    // With the step's other work beside it: that work runs once, and the loss and gradient
    // (in other parts) are the same to rounding.
    let mut ran = 0;
    let beside = model.igr_loss_alongside(&u, &surface, &eikonal, &uniform, &w, &mut || ran += 1);
    assert_eq!(ran, 1, "the work alongside ran {ran} times");
    assert!((beside.loss - l.loss).abs() <= 1e-5 * l.loss.abs().max(1.0));
    let g_scale = l.gradient.iter().fold(0.0f32, |m, v| m.max(v.abs()));
    let g_diff = beside
        .gradient
        .iter()
        .zip(&l.gradient)
        .fold(0.0f32, |m, (a, b)| m.max((a - b).abs()));
    assert!(
        g_scale > 0.0 && g_diff <= 1e-4 * g_scale,
        "gradients differ by {g_diff} at a scale of {g_scale}"
    );

    // One graph over all points.
    let to3 = |p: &[Point3]| {
        let flat: Vec<f32> = p.iter().flat_map(|q| [q.x, q.y, q.z]).collect();
        tensor3(flat, [1, p.len(), 3], &ad)
    };
    let x = tensor3(u.clone(), [1, 8, 4], &ad).require_grad();
    let tokens = model.vae.decode_tokens(x.clone().mul_scalar(1.3));
    let surf = model.vae.sdf(&tokens, to3(&surface)).abs().mean();
    let (_, g) = model.vae.sdf_with_gradient(&tokens, to3(&eikonal));
    let eik = (g
        .powi_scalar(2)
        .sum_dim(2)
        .add_scalar(1e-12)
        .sqrt()
        .sub_scalar(1.0))
    .powi_scalar(2)
    .mean();
    let area = model
        .vae
        .sdf(&tokens, to3(&uniform))
        .abs()
        .mul_scalar(-w.alpha)
        .exp()
        .mean();
    let loss = surf.clone()
        + eik.clone().mul_scalar(w.lambda)
        + area.mul_scalar(w.mu * 8.0 * w.alpha / 2.0);

    // The loss's definition in ggl-core, from the decoder's values and gradients.
    let sdf = |p: &[Point3]| {
        let f = model.vae.sdf(&tokens, to3(p));
        f.into_data().try_to_vec::<f32>().unwrap()
    };
    let (_, g_eik) = model.vae.sdf_with_gradient(&tokens, to3(&eikonal));
    let g_eik: Vec<ggl_core::math::Vector3> = g_eik
        .into_data()
        .try_to_vec::<f32>()
        .unwrap()
        .chunks(3)
        .map(|c| ggl_core::math::Vector3::new(c[0], c[1], c[2]))
        .collect();
    let (def_loss, def_surf, def_eik) =
        ggl_core::sampler::igr_loss_value(&sdf(&surface), &g_eik, &sdf(&uniform), &w);
    assert!((l.loss - def_loss).abs() <= 1e-5 * def_loss.abs().max(1.0));
    assert!((l.surface - def_surf).abs() <= 1e-5 * def_surf.abs().max(1.0));
    assert!((l.eikonal - def_eik).abs() <= 1e-5 * def_eik.abs().max(1.0));
    let grads = loss.clone().backward();
    let gx = x
        .grad(&grads)
        .unwrap()
        .into_data()
        .try_to_vec::<f32>()
        .unwrap();
    let scalar = |t: Tensor<1>| t.into_data().try_to_vec::<f32>().unwrap()[0];
    let (loss, surf, eik) = (scalar(loss), scalar(surf), scalar(eik));
    eprintln!("loss in parts {} / one graph {loss}", l.loss);
    assert!((l.loss - loss).abs() <= 1e-5 * loss.abs().max(1.0));
    assert!((l.surface - surf).abs() <= 1e-5 * surf.abs().max(1.0));
    assert!((l.eikonal - eik).abs() <= 1e-5 * eik.abs().max(1.0));
    let scale = gx.iter().fold(0.0f32, |m, v| m.max(v.abs()));
    assert!(scale > 1e-4, "gradient is trivially small ({scale})");
    let worst = l
        .gradient
        .iter()
        .zip(&gx)
        .fold(0.0f32, |m, (a, b)| m.max((a - b).abs()));
    assert!(
        worst <= 1e-4 * scale,
        "parts differ from one graph by {worst}"
    );

    // Central differences of the loss in parts.
    let h = 1e-2;
    let mut fd_worst: f32 = 0.0;
    for i in (0..u.len()).step_by(5) {
        let at = |s: f32| {
            let mut v = u.clone();
            v[i] += s;
            model.igr_loss(&v, &surface, &eikonal, &uniform, &w).loss
        };
        let fd = (at(h) - at(-h)) / (2.0 * h);
        fd_worst = fd_worst.max((fd - l.gradient[i]).abs());
    }
    eprintln!("d igr/du: largest difference {fd_worst:.2e}, gradient scale {scale:.2e}");
    assert!(
        fd_worst < 3e-2 * scale,
        "finite differences differ by {fd_worst}"
    );

    // A part may be empty (one surface point for two parts): the loss still adds up.
    let one = model.igr_loss(
        &u,
        &surface[..1],
        &eikonal,
        &[],
        &LossWeights { mu: 0.0, ..w },
    );
    let direct = model.vae.sdf(
        &model
            .vae
            .decode_tokens(tensor3(u.clone(), [1, 8, 4], &ad).mul_scalar(1.3)),
        to3(&surface[..1]),
    );
    let f0 = direct.into_data().try_to_vec::<f32>().unwrap()[0].abs();
    assert!((one.surface - f0).abs() <= 1e-5, "{} vs {f0}", one.surface);
}

/// The feature grid computed at only the cells the queries read gives the distances, spatial
/// gradients, latent gradients and weight gradients (what training differentiates) of the full
/// grid, for a batch of two latents and queries in one corner of the box and on its faces.
#[test]
fn grid_at_the_queries_cells_matches_the_full_grid() {
    grid_at_the_queries_cells_check(crate::common::tiny_grid_vae());
}

/// The same with the finer feature grid (its projection made non-zero, so that it counts),
/// whose convolution and upsampling are computed at the queries' cells of the finer grid.
#[test]
fn fine_grid_at_the_queries_cells_matches_the_full_grid() {
    grid_at_the_queries_cells_check(crate::common::tiny_fine_grid_vae());
}

/// The same with the B-spline, whose queries read 27 cells each: the cells computed must
/// cover all of them.
#[test]
fn bspline_grid_at_the_queries_cells_matches_the_full_grid() {
    grid_at_the_queries_cells_check(crate::common::tiny_bspline_grid_vae());
}

fn grid_at_the_queries_cells_check(mut config: VaeConfig) {
    use ggl_model::vae::DecoderTokens;

    let ad = Device::flex().autodiff();
    config.grid.cells = 4;
    config.tokens = 64;
    let model = vae(&config, &ad);
    let z: Vec<f32> = (0..2 * 64 * 4).map(|i| ((i as f32) * 0.37).sin()).collect();
    let q: Vec<f32> = (0..2 * 30)
        .flat_map(|i| {
            let t = i as f32;
            let p = [
                0.2 + 0.35 * (1.0 + (t * 0.71).cos()),
                0.6 + 0.3 * (t * 1.3).sin(),
                0.5,
            ];
            // Every fifth point on a face of the box.
            if i % 5 == 0 { [p[0], -1.0, 1.0] } else { p }
        })
        .collect();
    let run = |sparse: bool| {
        let x = tensor3(z.clone(), [2, 64, 4], &ad).require_grad();
        let queries = tensor3(q.clone(), [2, 30, 3], &ad);
        let tokens = if sparse {
            model.decode_tokens_at(x.clone(), &[&queries])
        } else {
            model.decode_tokens(x.clone())
        };
        let DecoderTokens::Grid(grid) = &tokens else {
            panic!("a grid model")
        };
        let cells = grid.cells_computed();
        let f = model.sdf(&tokens, queries.clone());
        let (_, g) = model.sdf_with_gradient(&tokens, queries);
        let loss = f.clone().abs().sum() + g.clone().powi_scalar(2).sum();
        let grads = loss.backward();
        let gz = x.grad(&grads).unwrap();
        let flat = |t: Tensor<3>| t.into_data().try_to_vec::<f32>().unwrap();
        (
            cells,
            vals(f),
            flat(g),
            flat(gz),
            weight_grads(&model, &grads),
        )
    };
    let (full_cells, f, g, gz, gw) = run(false);
    let (cells, fs, gs, gzs, gws) = run(true);
    assert_eq!(full_cells, 2 * 8 * 8 * 8);
    assert!(
        cells < full_cells / 2,
        "{cells} of {full_cells} cells computed"
    );
    for (what, a, b) in [
        ("sdf", &f, &fs),
        ("spatial gradient", &g, &gs),
        ("dL/dz", &gz, &gzs),
        ("dL/dweights", &gw, &gws),
    ] {
        assert_close_to_rounding(what, a, b);
    }
}

/// `b` equals `a` to 1e-5 of `a`'s largest magnitude, and `a` is not trivially small.
fn assert_close_to_rounding(what: &str, a: &[f32], b: &[f32]) {
    assert_eq!(a.len(), b.len(), "{what}: lengths differ");
    let scale = a.iter().fold(0.0f32, |m, v| m.max(v.abs()));
    assert!(scale > 1e-4, "{what} is trivially small");
    let worst = a
        .iter()
        .zip(b)
        .fold(0.0f32, |m, (x, y)| m.max((x - y).abs()));
    assert!(
        worst <= 1e-5 * scale,
        "{what}: the sparse computation differs by {worst} (scale {scale})"
    );
}

/// Every float parameter's gradient in `grads`, in the module's order.
fn weight_grads(module: &Vae, grads: &burn::tensor::Gradients) -> Vec<f32> {
    struct Collect<'a>(&'a burn::tensor::Gradients, Vec<f32>);
    impl burn::module::ModuleVisitor for Collect<'_> {
        fn visit_float<const D: usize>(&mut self, param: &burn::module::Param<Tensor<D>>) {
            if let Some(g) = param.val().grad(self.0) {
                self.1.extend(g.into_data().try_to_vec::<f32>().unwrap());
            }
        }
    }
    let mut c = Collect(grads, Vec::new());
    burn::module::Module::visit(module, &mut c);
    c.1
}

/// The grid encoder's convolutions over only the occupied cells (and a constant for the
/// rest) give the dense convolutions' posterior and weight gradients, on a 5^3 grid (odd, so
/// that cells touch the faces unevenly) for a batch of three: points spread over the box, points
/// in one corner, and points all outside the box; and for a batch whose only item has no
/// point inside.
#[test]
fn the_sparse_grid_encoder_matches_the_dense_one() {
    let ad = Device::flex().autodiff();
    let mut config = tiny_grid();
    config.grid.cells = 5;
    config.tokens = 125;
    let model = vae(&config, &ad);
    let Vae::Grid(grid) = &model else {
        panic!("a grid model")
    };
    let n = 40;
    let spread = |i: usize| {
        let t = i as f32;
        [(t * 0.91).sin(), (t * 1.37).cos(), (t * 0.53).sin() * 0.98]
    };
    let corner = |i: usize| {
        let t = i as f32;
        [
            0.75 + 0.2 * (t * 0.7).sin().abs(),
            -0.9,
            0.8 + 0.15 * (t * 1.1).cos(),
        ]
    };
    let outside = |i: usize| [1.5 + i as f32 * 0.01, 0.0, -2.0];
    let batches: [Vec<[f32; 3]>; 2] = [
        (0..n)
            .map(spread)
            .chain((0..n).map(corner))
            .chain((0..n).map(outside))
            .collect(),
        (0..n).map(outside).collect(),
    ];
    for (case, pts) in batches.iter().enumerate() {
        let b = pts.len() / n;
        let flat: Vec<f32> = pts.iter().flatten().copied().collect();
        let run = |sparse: bool| {
            let x = tensor3(flat.clone(), [b, n, 3], &ad);
            let post = if sparse {
                grid.encode(x)
            } else {
                grid.encode_dense(x)
            };
            let len = b * 125 * 4;
            let wm: Vec<f32> = (0..len).map(|i| ((i as f32) * 0.19).sin()).collect();
            let wv: Vec<f32> = (0..len).map(|i| ((i as f32) * 0.41).cos()).collect();
            let loss = (post.mean.clone() * tensor3(wm, [b, 125, 4], &ad)).sum()
                + (post.log_var.clone() * tensor3(wv, [b, 125, 4], &ad)).sum();
            let grads = loss.backward();
            let flat3 = |t: Tensor<3>| t.into_data().try_to_vec::<f32>().unwrap();
            (
                flat3(post.mean),
                flat3(post.log_var),
                weight_grads(&model, &grads),
            )
        };
        let (m, v, g) = run(false);
        let (ms, vs, gs) = run(true);
        for (what, a, s) in [
            ("mean", &m, &ms),
            ("log variance", &v, &vs),
            ("dL/dweights", &g, &gs),
        ] {
            assert_close_to_rounding(&format!("case {case}: {what}"), a, s);
        }
    }
}
