//! Reconstruction of a surface from a point cloud: normalise, encode, sample the latent,
//! decode and mesh, map back.

use std::path::Path;
use std::time::Instant;

use burn::tensor::{Device, Tensor, TensorData};
use ggl_core::bounding_volume::Aabb;
use ggl_core::marching_cubes::{GridSpec, HierarchicalConfig, MeshingStats, extract_hierarchical};
use ggl_core::math::{Point3, Real};
use ggl_core::query::MeshSdf;
use ggl_core::rng::{derive_seed, seeded};
use ggl_core::sampler::{
    DapsConfig, DpsConfig, GgLangevinConfig, IgrConfig, IgrGuidance, MapConfig, StepInfo,
    TracePoint, daps, dps, gg_langevin, map,
};
use ggl_core::shape::TaubinConfig;
use ggl_core::{Normalization, PointCloud, TriMesh};
use rand::RngExt;
use rand_distr::{Distribution, StandardNormal};
use serde::{Deserialize, Serialize};

use crate::denoiser::{Denoiser, DenoiserConfig};
use crate::latent::LatentModel;
use crate::latent::PAPER_ENCODER_POINTS;
use crate::run::{Weights, load_run, read_config};
use crate::train::TrainVaeConfig;
use crate::vae::{LatentOracle, Vae, VaeConfig};
use crate::{ModelError, Result};

/// The sampler that turns the encoding into the final latent.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "name", rename_all = "kebab-case")]
pub enum Sampler {
    /// GG-Langevin (the paper's method).
    GgLangevin(GgLangevinConfig),
    /// Adam on the loss plus a latent norm penalty.
    Map(MapConfig),
    /// Diffusion posterior sampling.
    Dps(DpsConfig),
    /// Decoupled annealed posterior sampling.
    Daps(DapsConfig),
    /// The encoder's latent, decoded as is.
    Encoder,
}

/// How the input is brought into the model's frame, the box `[-1, 1]^3` in which the model
/// encodes, decodes and meshes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum InputFrame {
    /// [`InputFrame::Object`] when the cloud looks centred on its object, otherwise
    /// [`InputFrame::World`]. A complete cloud counts as centred when its bounding-box centre
    /// lies within a quarter of its largest point norm of the origin; a partial one
    /// ([`ReconstructConfig::partial`]), whose box centre a cut moves by up to half the
    /// object's size, when the origin lies inside its bounding box grown on each side by
    /// [`PARTIAL_BOX_MARGIN`] of the box's size.
    Auto,
    /// The paper's convention, for a scan given in its object's frame: scale by the largest
    /// point norm about the cloud's own origin, which stays the object's centre.
    #[serde(alias = "max-norm")]
    Object,
    /// For a cloud in an arbitrary world frame: centre on its bounding box and scale its
    /// largest distance from that centre to 1, or for a partial cloud to
    /// [`WORLD_PARTIAL_RADIUS`], so that the part that was not scanned still fits the box.
    #[serde(alias = "unit-sphere")]
    World,
}

/// The radius that [`InputFrame::World`] gives a partial cloud about its box centre, so that
/// the completion may reach twice as far from that centre as the scan does. On the four
/// categories' test shapes cut in half through their centre along each axis (24 cuts,
/// `tests/model/frame.rs`), the whole shape then stays inside `[-1, 1]^3` wherever the scan
/// shows at least half of the object's span across the cut (22 of the 24); of the other two,
/// the airplane's tail half without its wings reaches 1.42. A partial scan of an elongated
/// object is best given in its object's frame.
pub const WORLD_PARTIAL_RADIUS: Real = 0.5;

/// How far beyond its bounding box, as a fraction of the box's size per axis, the origin may
/// lie for [`InputFrame::Auto`] to keep a partial cloud's own origin: a cut through the
/// object's centre leaves that centre on the box's face.
pub const PARTIAL_BOX_MARGIN: Real = 0.25;

/// Everything a reconstruction needs besides the model and the cloud.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ReconstructConfig {
    /// The sampler and its settings.
    pub sampler: Sampler,
    /// The geometric loss (lambda, mu, point counts).
    pub igr: IgrConfig,
    /// Seed of everything random.
    pub seed: u64,
    /// Independent samples (each a full run with its own seed).
    pub samples: usize,
    /// Marching-cubes resolution over `[-1, 1]^3`.
    pub resolution: usize,
    /// Encoder input points drawn from the cloud; `None`: as many as the model's encoder was
    /// trained with ([`LatentModel::encoder_points`]), so that it sees the density it knows.
    #[serde(default)]
    pub encoder_points: Option<usize>,
    /// How the input is normalised.
    pub frame: InputFrame,
    /// The cloud covers only part of the shape (the incomplete setting): the frame leaves
    /// room for the completion ([`InputFrame`]).
    #[serde(default)]
    pub partial: bool,
    /// Taubin smoothing iterations of the mesh (0: the marching-cubes mesh as is, the paper's).
    #[serde(default)]
    pub smooth_iterations: usize,
}

/// Wall time of each stage.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct Timings {
    /// Normalising and encoding.
    pub encode_s: f64,
    /// The sampler.
    pub sample_s: f64,
    /// Decoding and marching cubes.
    pub mesh_s: f64,
    /// Seconds per sampler step.
    pub per_step_s: f64,
}

/// One reconstructed sample.
pub struct Reconstruction {
    /// The mesh, in the input's frame.
    pub mesh: TriMesh,
    /// The loss trace (every 10 steps).
    pub trace: Vec<TracePoint>,
    /// What meshing did.
    pub meshing: MeshingStats,
    /// Stage timings.
    pub timings: Timings,
}

/// Minimum number of input points.
pub const MIN_POINTS: usize = 100;

/// Load the model folder layout `DIR/vae/` and `DIR/prior/` (run folders). Without `prior/`
/// the VAE loads alone ([`LatentModel::without_prior`]).
pub fn load_model(dir: &Path, device: &Device) -> Result<LatentModel> {
    let (vae_config, vae) = load_run(&dir.join("vae"), device, |c: &VaeConfig, d| {
        c.validate()?;
        Ok(Vae::new(c, d))
    })?;
    let encoder_points = trained_input_points(&dir.join("vae").join("train.json"))?;
    if !dir.join("prior").exists() {
        let mut model = LatentModel::without_prior(vae_config, vae, device.clone());
        model.encoder_points = encoder_points;
        return Ok(model);
    }
    let (denoiser_config, denoiser) =
        load_run(&dir.join("prior"), device, |c: &DenoiserConfig, d| {
            c.validate()?;
            Ok(Denoiser::new(c, d))
        })?;
    check_pair(&vae_config, &denoiser_config, &dir.display().to_string())?;
    let mut model = LatentModel::new(vae_config, vae, denoiser_config, denoiser, device.clone());
    model.encoder_points = encoder_points;
    Ok(model)
}

/// The encoder input count a VAE run trained with, from its `train.json`; the paper's 2048
/// when the run folder has none.
fn trained_input_points(path: &Path) -> Result<usize> {
    if !path.exists() {
        return Ok(PAPER_ENCODER_POINTS);
    }
    let tc: TrainVaeConfig = read_config(path)?;
    Ok(tc.data.input_points)
}

/// The encoder input count of a VAE's `train.json` text (for an embedded model).
pub fn input_points_of(train_json: &str) -> Result<usize> {
    let tc: TrainVaeConfig = serde_json::from_str(train_json)
        .map_err(|e| ModelError::Invalid(format!("embedded train.json: {e}")))?;
    Ok(tc.data.input_points)
}

/// Build the model from config JSON and weights bytes (for a model embedded in a binary).
pub fn model_from_bytes(
    vae_config: &str,
    vae_weights: &[u8],
    prior_config: &str,
    prior_weights: &[u8],
    device: &Device,
) -> Result<LatentModel> {
    let bad = |m: serde_json::Error| ModelError::Invalid(format!("embedded config: {m}"));
    let vc: VaeConfig = serde_json::from_str(vae_config).map_err(bad)?;
    let dc: DenoiserConfig = serde_json::from_str(prior_config).map_err(bad)?;
    vc.validate()?;
    dc.validate()?;
    check_pair(&vc, &dc, "embedded model")?;
    let vae = Vae::new(&vc, device).with_weights(vae_weights, "embedded VAE")?;
    let denoiser = Denoiser::new(&dc, device).with_weights(prior_weights, "embedded prior")?;
    Ok(LatentModel::new(vc, vae, dc, denoiser, device.clone()))
}

fn check_pair(vc: &VaeConfig, dc: &DenoiserConfig, what: &str) -> Result<()> {
    if vc.tokens != dc.tokens || vc.channels != dc.channels {
        return Err(ModelError::Invalid(format!(
            "{what}: the prior's latents ({}x{}) do not match the VAE's ({}x{})",
            dc.tokens, dc.channels, vc.tokens, vc.channels
        )));
    }
    Ok(())
}

/// The frame of a cloud, complete or `partial`: see [`InputFrame`].
pub fn input_frame(points: &[Point3], frame: InputFrame, partial: bool) -> Result<Normalization> {
    let none = || ModelError::Invalid("the point cloud is empty or all its points coincide".into());
    let mut world = Normalization::unit_sphere(points).ok_or_else(none)?;
    let object = Normalization::max_norm(points).ok_or_else(none)?;
    let centred = if partial {
        let b = Aabb::from_points(points);
        let margin = b.extents() * PARTIAL_BOX_MARGIN;
        (0..3).all(|a| b.mins[a] - margin[a] <= 0.0 && 0.0 <= b.maxs[a] + margin[a])
    } else {
        world.center.norm() <= 0.25 * object.scale
    };
    if partial {
        world.scale /= WORLD_PARTIAL_RADIUS;
    }
    Ok(match frame {
        InputFrame::Object => object,
        InputFrame::World => world,
        InputFrame::Auto if centred => object,
        InputFrame::Auto => world,
    })
}

/// The start of a reconstruction, as [`reconstruct`] draws it for sample `k`.
pub struct InitialLatent {
    /// The cloud's frame.
    pub frame: Normalization,
    /// The cloud in it.
    pub scan: Vec<Point3>,
    /// `u0`: a posterior sample of the encoding, in the prior's space (where the paper's
    /// samplers start).
    pub u0: Vec<Real>,
    /// The posterior mean, in the prior's space (what the encoder alone decodes).
    pub mean: Vec<Real>,
    /// The random stream, positioned for the sampler.
    pub rng: ggl_core::rng::GglRng,
}

/// Encode `cloud` for sample `k` ([`InitialLatent`]).
pub fn initial_latent(
    model: &LatentModel,
    cloud: &PointCloud,
    config: &ReconstructConfig,
    k: usize,
) -> Result<InitialLatent> {
    if cloud.len() < MIN_POINTS {
        return Err(ModelError::Invalid(format!(
            "the point cloud has {} points; at least {MIN_POINTS} are needed",
            cloud.len()
        )));
    }
    let frame = input_frame(&cloud.points, config.frame, config.partial)?;
    let scan: Vec<Point3> = cloud
        .points
        .iter()
        .map(|p| frame.normalize_point(p))
        .collect();
    let mut rng = seeded(derive_seed(config.seed, &format!("reconstruct-sample-{k}")));
    let count = config.encoder_points.unwrap_or(model.encoder_points);
    let input: Vec<Point3> = if scan.len() >= count {
        rand::seq::index::sample(&mut rng, scan.len(), count)
            .iter()
            .map(|i| scan[i])
            .collect()
    } else {
        (0..count)
            .map(|_| scan[rng.random_range(0..scan.len())])
            .collect()
    };
    let post = model
        .vae
        .encode_cloud(&model.vae_config, &input, &model.device)?;
    let n = model.vae_config.latent_len();
    let noise: Vec<f32> = (0..n).map(|_| StandardNormal.sample(&mut rng)).collect();
    let z = post.sample(Tensor::<3>::from_data(
        TensorData::new(noise, model.shape()),
        &model.device,
    ));
    let to_prior = |t: Tensor<3>| -> Vec<Real> {
        t.into_data()
            .try_to_vec::<f32>()
            .expect("f32")
            .iter()
            .map(|v| v / model.scale())
            .collect()
    };
    Ok(InitialLatent {
        frame,
        scan,
        u0: to_prior(z),
        mean: to_prior(post.mean),
        rng,
    })
}

/// Reconstruct one sample from `cloud` (any frame). `k` numbers the sample (its seed is derived
/// from the config's seed and `k`).
pub fn reconstruct(
    model: &LatentModel,
    cloud: &PointCloud,
    config: &ReconstructConfig,
    k: usize,
    on_step: &mut dyn FnMut(&StepInfo),
) -> Result<Reconstruction> {
    if !(16..=1024).contains(&config.resolution) {
        return Err(ModelError::Invalid(format!(
            "resolution {} is outside 16..=1024",
            config.resolution
        )));
    }
    match &config.sampler {
        Sampler::GgLangevin(_) => model.require_prior("GG-Langevin")?,
        Sampler::Dps(_) => model.require_prior("DPS")?,
        Sampler::Daps(_) => model.require_prior("DAPS")?,
        Sampler::Map(_) | Sampler::Encoder => {}
    }
    let t1 = Instant::now();
    let InitialLatent {
        frame,
        scan,
        u0,
        mean,
        mut rng,
    } = initial_latent(model, cloud, config, k)?;
    let mut timings = Timings {
        encode_s: t1.elapsed().as_secs_f64(),
        ..Default::default()
    };

    let t2 = Instant::now();
    let guidance = IgrGuidance {
        model,
        scan: &scan,
        config: config.igr,
    };
    let (u, trace, steps) = match &config.sampler {
        Sampler::GgLangevin(c) => {
            let (u, t) = gg_langevin(model, &guidance, &u0, c, &mut rng, on_step);
            (u, t, c.steps)
        }
        Sampler::Map(c) => {
            let (u, t) = map(&guidance, &u0, c, &mut rng, on_step);
            (u, t, c.steps)
        }
        Sampler::Dps(c) => {
            let (u, t) = dps(model, &guidance, &u0, c, &mut rng, on_step);
            (u, t, c.steps)
        }
        Sampler::Daps(c) => {
            let (u, t) = daps(model, &guidance, &u0, c, &mut rng, on_step);
            (u, t, c.levels * c.inner_steps)
        }
        // The encoder alone: the posterior's mean, not a draw from it.
        Sampler::Encoder => (mean, Vec::new(), 0),
    };
    if u.iter().any(|v| !v.is_finite()) {
        return Err(ModelError::Invalid(
            "the sampler diverged (non-finite latent); lower the learning rate".into(),
        ));
    }
    timings.sample_s = t2.elapsed().as_secs_f64();
    timings.per_step_s = if steps > 0 {
        timings.sample_s / steps as f64
    } else {
        0.0
    };

    let t3 = Instant::now();
    let (unit_mesh, meshing) = mesh_latent(model, &u, config.resolution)?;
    let unit_mesh = unit_mesh.taubin_smoothed(&TaubinConfig {
        iterations: config.smooth_iterations,
        ..Default::default()
    });
    timings.mesh_s = t3.elapsed().as_secs_f64();
    Ok(Reconstruction {
        mesh: unit_mesh.denormalized(&frame),
        trace,
        meshing,
        timings,
    })
}

/// Mesh the zero level set of latent `u` (prior space) over `[-1, 1]^3` with hierarchical
/// marching cubes, the decoder's token part computed once. An error when there is no surface.
pub fn mesh_latent(
    model: &LatentModel,
    u: &[Real],
    resolution: usize,
) -> Result<(TriMesh, MeshingStats)> {
    let oracle = LatentOracle::new(&model.vae, model.vae_latent(u));
    let hier = HierarchicalConfig {
        band: 2.0,
        ..Default::default()
    };
    let (mesh, meshing) = extract_hierarchical(&GridSpec::cube(resolution), &oracle, &hier)?;
    if mesh.triangles.is_empty() {
        return Err(ModelError::Invalid(
            "the decoded field has no zero level set inside [-1, 1]^3".into(),
        ));
    }
    Ok((mesh, meshing))
}

/// The mean spread of a mesh's vertices where the input has points and where it has none.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct SpreadSummary {
    /// A vertex counts as covered when an input point lies within this distance.
    pub radius: Real,
    /// The mean spread of the covered vertices (0 when there are none).
    pub covered: Real,
    /// The mean spread of the others (0 when there are none).
    pub uncovered: Real,
    /// How many vertices are covered.
    pub covered_vertices: usize,
    /// How many are not.
    pub uncovered_vertices: usize,
}

/// Split `spread` (one value per vertex of `mesh`) by whether an `input` point lies within
/// `radius` of the vertex: what the scan shows should be certain, what it misses need not be.
pub fn spread_summary(
    mesh: &TriMesh,
    spread: &[Real],
    input: &[Point3],
    radius: Real,
) -> Result<SpreadSummary> {
    let nn = ggl_core::metrics::NearestNeighbors::new(input)?;
    let (mut sums, mut counts) = ([0.0f64; 2], [0usize; 2]);
    for ((_, d), s) in nn.nearest(&mesh.vertices).into_iter().zip(spread) {
        let k = usize::from(d > radius);
        sums[k] += *s as f64;
        counts[k] += 1;
    }
    let mean = |k: usize| (sums[k] / counts[k].max(1) as f64) as Real;
    Ok(SpreadSummary {
        radius,
        covered: mean(0),
        uncovered: mean(1),
        covered_vertices: counts[0],
        uncovered_vertices: counts[1],
    })
}

/// For each vertex of `mesh`, its mean distance to the surfaces of `others`: where the
/// samples disagree, the completion is uncertain.
pub fn vertex_spread(mesh: &TriMesh, others: &[TriMesh]) -> Result<Vec<Real>> {
    let mut spread = vec![0.0; mesh.vertices.len()];
    if others.is_empty() {
        return Ok(spread);
    }
    for o in others {
        let sdf = MeshSdf::new(o)?;
        for (s, d) in spread.iter_mut().zip(sdf.distances(&mesh.vertices)) {
            *s += d / others.len() as Real;
        }
    }
    Ok(spread)
}
