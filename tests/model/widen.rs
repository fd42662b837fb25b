//! Widening a trained grid VAE (`init` of a narrower model): the wider model starts as the same
//! function, its new channels can learn, and pairs that do not fit are refused.

use burn::tensor::{Device, Tensor, TensorData};
use ggl_core::rng::seeded;
use ggl_core::synth::Category;
use ggl_model::run::{load_run, save_run};
use ggl_model::train::train_vae;
use ggl_model::vae::{Vae, VaeConfig, check_widening};
use rand_distr::{Distribution, StandardNormal};

use crate::common::{prepared_shapes, tiny_fine_grid_vae, tiny_grid_vae, tiny_train};

fn normal(n: usize, seed: u64) -> Vec<f32> {
    let mut rng = seeded(seed);
    (0..n).map(|_| StandardNormal.sample(&mut rng)).collect()
}

fn values<const D: usize>(t: Tensor<D>) -> Vec<f32> {
    t.into_data().try_to_vec::<f32>().unwrap()
}

/// Every size of the read-out and encoder doubled, the latent kept.
fn doubled(mut c: VaeConfig) -> VaeConfig {
    c.width *= 2;
    c.grid.features *= 2;
    c.grid.hidden *= 2;
    c
}

/// A trained-looking model: seeded weights, the decoder's convolutions amplified and the SDF
/// head and finer projection randomised, so that every layer matters to the output.
fn trained(config: &VaeConfig, device: &Device) -> Vae {
    let v = ggl_model::seeding::build_seeded(device, 11, || Vae::new(config, device));
    let v = ggl_model::vae::testing::amplify_grid_decoder(v, 3.0);
    let v = ggl_model::vae::testing::randomise_fine_projection(v, 4);
    let v = ggl_model::vae::testing::randomise_local_embed(v, 5);
    ggl_model::vae::testing::randomise_sdf_head(v, 6)
}

/// The posterior of a point cloud and the field with its spatial gradient at queries.
fn outputs(v: &Vae, device: &Device) -> [Vec<f32>; 4] {
    let cloud =
        Tensor::<3>::from_data(TensorData::new(normal(2 * 200 * 3, 1), [2, 200, 3]), device)
            .mul_scalar(0.4);
    let post = v.encode(cloud.clone(), cloud);
    let x = Tensor::<3>::from_data(TensorData::new(normal(2 * 80 * 3, 2), [2, 80, 3]), device)
        .mul_scalar(0.4);
    let tokens = v.decode_tokens(post.mean.clone());
    let (f, g) = v.sdf_with_gradient(&tokens, x);
    [
        values(post.mean),
        values(post.log_var),
        values(f),
        values(g),
    ]
}

fn assert_close(a: &[f32], b: &[f32], what: &str) {
    assert_eq!(a.len(), b.len(), "{what}: lengths");
    let scale = a.iter().fold(0f32, |m, v| m.max(v.abs()));
    assert!(scale > 1e-3, "{what}: all near zero, nothing compared");
    for (p, q) in a.iter().zip(b) {
        assert!(
            (p - q).abs() <= 1e-5 * scale.max(1.0),
            "{what}: {p} against {q}"
        );
    }
}

fn widening_keeps(narrow: VaeConfig, wide: VaeConfig) {
    let device = Device::flex();
    check_widening(&narrow, &wide).unwrap();
    let small = trained(&narrow, &device);
    let fresh = ggl_model::seeding::build_seeded(&device, 12, || Vae::new(&wide, &device));
    let big = fresh.widened_from(&small).unwrap();
    let names = [
        "posterior mean",
        "posterior log-variance",
        "field",
        "spatial gradient",
    ];
    for ((a, b), what) in outputs(&small, &device)
        .iter()
        .zip(&outputs(&big, &device))
        .zip(names)
    {
        assert_close(a, b, what);
    }
}

/// Doubling the encoder's width, the feature grid's channels and the read-out's hidden width
/// keeps the posterior, the field and its gradient. The read-out's input is the grid's
/// features then the query's, so a widening that treated it as one block would move the
/// query's features and fail here.
#[test]
fn a_widened_grid_model_starts_as_the_trained_one() {
    widening_keeps(tiny_grid_vae(), doubled(tiny_grid_vae()));
    // One size at a time, the others kept.
    for pick in 0..3 {
        let mut wide = tiny_grid_vae();
        match pick {
            0 => wide.width += 8,
            1 => wide.grid.features += 4,
            _ => wide.grid.hidden += 8,
        }
        widening_keeps(tiny_grid_vae(), wide);
    }
}

/// With a finer grid in both models (its layers widened too), and with a finer grid added by
/// the widening (its projection starts at zero).
#[test]
fn a_widened_model_with_a_finer_grid_starts_as_the_trained_one() {
    let mut wide = doubled(tiny_fine_grid_vae());
    wide.grid.fine_features *= 2;
    widening_keeps(tiny_fine_grid_vae(), wide);
    widening_keeps(tiny_grid_vae(), doubled(tiny_fine_grid_vae()));
}

/// With the encoder's in-cell features in both models, and added by the widening (they
/// start at zero).
#[test]
fn a_widened_model_with_in_cell_features_starts_as_the_trained_one() {
    let mut local = tiny_grid_vae();
    local.grid.local_frequencies = 3;
    widening_keeps(local.clone(), doubled(local.clone()));
    widening_keeps(tiny_grid_vae(), doubled(local.clone()));
    let mut other = doubled(local.clone());
    other.grid.local_frequencies = 2;
    let err = check_widening(&local, &other).unwrap_err().to_string();
    assert!(err.contains("in-cell"), "{err}");
}

/// The new channels are unread at first but not dead: the SDF head's weights from the new
/// hidden units are zero and get gradients.
#[test]
fn the_new_channels_of_a_widened_model_get_gradients() {
    let ad = Device::flex().autodiff();
    let narrow = tiny_grid_vae();
    let wide = doubled(narrow.clone());
    let small = trained(&narrow, &ad);
    let fresh = ggl_model::seeding::build_seeded(&ad, 12, || Vae::new(&wide, &ad));
    let big = fresh.widened_from(&small).unwrap();
    let z = Tensor::<3>::from_data(
        TensorData::new(
            normal(narrow.latent_len(), 3),
            [1, narrow.tokens, narrow.channels],
        ),
        &ad,
    );
    let x =
        Tensor::<3>::from_data(TensorData::new(normal(300, 4), [1, 100, 3]), &ad).mul_scalar(0.4);
    let loss = big.sdf(&big.decode_tokens(z), x).powi_scalar(2).sum();
    let grads = loss.backward();
    // The SDF head is the one parameter of shape [hidden, 1].
    struct Head<'a>(
        &'a burn::tensor::Gradients,
        usize,
        Option<(Vec<f32>, Vec<f32>)>,
    );
    impl burn::module::ModuleVisitor for Head<'_> {
        fn visit_float<const D: usize>(&mut self, param: &burn::module::Param<Tensor<D>>) {
            let t = param.val();
            if t.dims().as_slice() == [self.1, 1] {
                let g = t.grad(self.0).expect("the head has a gradient");
                self.2 = Some((values(t.clone()), values(g)));
            }
        }
    }
    let mut head = Head(&grads, wide.grid.hidden, None);
    burn::module::Module::visit(&big, &mut head);
    let (w, g) = head.2.expect("an SDF head of the wider size");
    let old = narrow.grid.hidden;
    assert!(
        w[old..].iter().all(|v| *v == 0.0),
        "new head weights start at zero"
    );
    assert!(w[..old].iter().any(|v| *v != 0.0));
    assert!(
        g[old..].iter().any(|v| v.abs() > 1e-6),
        "the new hidden units' head weights get no gradient"
    );
}

/// Widening is refused across latents, frequencies, shrinking sizes and architectures.
#[test]
fn widening_refuses_models_that_do_not_fit() {
    let base = tiny_grid_vae();
    let mut other_latent = doubled(base.clone());
    other_latent.channels += 1;
    let mut other_frequencies = doubled(base.clone());
    other_frequencies.frequencies += 1;
    let mut narrower = base.clone();
    narrower.grid.hidden -= 1;
    let cases = [
        (other_latent, "latent"),
        (other_frequencies, "frequencies"),
        (narrower, "shrinks"),
        (crate::common::tiny_vae(), "grid"),
    ];
    for (config, word) in cases {
        let err = check_widening(&base, &config).unwrap_err().to_string();
        assert!(err.contains(word), "{err}");
    }
    let no_fine = tiny_grid_vae();
    let err = check_widening(&tiny_fine_grid_vae(), &doubled(no_fine))
        .unwrap_err()
        .to_string();
    assert!(err.contains("finer grid"), "{err}");
}

/// `init` naming a narrower grid model: training starts from its function, so the first
/// step's loss (before any update) is the narrow model's own first-step loss on the same
/// batch; a model that cannot be widened is refused, naming the problem.
#[test]
fn training_from_a_narrower_model_starts_at_its_loss() {
    let _turn = crate::common::TRAINING
        .lock()
        .unwrap_or_else(|e| e.into_inner());
    let ad = Device::flex().autodiff();
    let dir = tempfile::tempdir().unwrap();
    let data = dir.path().join("data");
    prepared_shapes(&data, Category::Chair, 2);
    let narrow = tiny_grid_vae();
    let start = dir.path().join("start");
    save_run(&start, &narrow, &trained(&narrow, &Device::flex())).unwrap();
    let first_loss = |config: &VaeConfig, name: &str| {
        let mut train = tiny_train(1);
        train.init = Some(start.clone());
        let mut loss = None;
        train_vae(
            &data,
            &dir.path().join(name),
            config,
            &train,
            false,
            &ad,
            &mut |r| {
                loss.get_or_insert(r.loss);
            },
        )
        .map(|_| loss.unwrap())
    };
    let same = first_loss(&narrow, "same").unwrap();
    let widened = first_loss(&doubled(narrow.clone()), "wide").unwrap();
    assert!(
        (same - widened).abs() <= 1e-5 * same.abs(),
        "first loss {same} narrow, {widened} widened"
    );
    // The widened run's weights load as a model of the wider config.
    let (c, _) = load_run(
        &dir.path().join("wide"),
        &Device::flex(),
        |c: &VaeConfig, d| Ok(Vae::new(c, d)),
    )
    .unwrap();
    assert_eq!(c, doubled(narrow.clone()));
    let mut bad = doubled(narrow);
    bad.channels += 1;
    let err = first_loss(&bad, "bad").unwrap_err().to_string();
    assert!(
        err.contains("cannot be widened") && err.contains("latent"),
        "{err}"
    );
}
