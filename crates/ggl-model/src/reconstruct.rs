//! Reconstruction of a surface from a point cloud: normalise, encode, sample the latent,
//! decode and mesh, map back.

use std::time::Instant;

use burn::tensor::{Tensor, TensorData};
use ggl_core::marching_cubes::{GridSpec, HierarchicalConfig, MeshingStats, extract_hierarchical};
use ggl_core::math::{Point3, Real};
use ggl_core::rng::{derive_seed, seeded};
use ggl_core::sampler::{
    IgrConfig, IgrGuidance, Overrides, SamplerKind, StepInfo, TracePoint, daps, dps, gg_langevin,
    map, sampler_config,
};
use ggl_core::scan::ScanMode;
use ggl_core::shape::TaubinConfig;
use ggl_core::{Normalization, PointCloud, TriMesh};
use rand::RngExt;
use rand_distr::{Distribution, StandardNormal};
use serde::{Deserialize, Serialize};

pub use crate::frame::{InputFrame, PARTIAL_BOX_MARGIN, WORLD_PARTIAL_RADIUS, input_frame};
use crate::latent::LatentModel;
pub use crate::load::{input_points_of, load_model, model_from_bytes};
pub use crate::spread::{SpreadSummary, spread_summary, vertex_spread};
use crate::vae::LatentOracle;
use crate::{ModelError, Result};
pub use ggl_core::sampler::Sampler;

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

impl ReconstructConfig {
    /// The settings of `kind` for `mode` ([`sampler_config`]: the row of `o.preset` with `o`
    /// applied). Seed, samples, resolution and frame take their defaults (0, 1, 256, auto); an
    /// incomplete scan is [`ReconstructConfig::partial`].
    pub fn new(mode: ScanMode, kind: SamplerKind, o: &Overrides) -> Result<Self> {
        let (sampler, igr) = sampler_config(mode, kind, o)?;
        Ok(ReconstructConfig {
            sampler,
            igr,
            seed: 0,
            samples: 1,
            resolution: 256,
            encoder_points: None,
            frame: InputFrame::Auto,
            partial: mode == ScanMode::Incomplete,
            smooth_iterations: o.smooth,
        })
    }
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
        return Err(ModelError::InvalidInput(format!(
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
        return Err(ModelError::InvalidSetting(format!(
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
        return Err(ModelError::Diverged(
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
        return Err(ModelError::NoSurface(
            "the decoded field has no zero level set inside [-1, 1]^3".into(),
        ));
    }
    Ok((mesh, meshing))
}
