//! The VAE as ggl-core sees it: encode a point cloud, and a latent's decoder as a signed
//! distance oracle for marching cubes.

use burn::tensor::{Device, Tensor, TensorData};
use ggl_core::marching_cubes::SdfOracle;
use ggl_core::math::{Point3, Real};

use crate::Result;
use crate::device::on_cpu;
use crate::vae::{DecoderTokens, Posterior, Vae, VaeConfig, VecSetQueryPass, fps_queries};

impl Vae {
    /// Encode one point cloud (unit-sphere frame), with farthest-point query tokens for the
    /// VecSet.
    pub fn encode_cloud(
        &self,
        config: &VaeConfig,
        points: &[Point3],
        device: &Device,
    ) -> Result<Posterior> {
        let m = config.query_tokens();
        let queries = fps_queries(points, m)?;
        let flat: Vec<f32> = points.iter().flat_map(|p| [p.x, p.y, p.z]).collect();
        let x = Tensor::<3>::from_data(TensorData::new(flat, [1, points.len(), 3]), device);
        let q = Tensor::<3>::from_data(TensorData::new(queries, [1, m, 3]), device);
        Ok(self.encode(x, q))
    }
}

/// One latent's decoder, token part computed once, answering batches of SDF queries. A
/// VecSet on the CPU answers through [`VecSetQueryPass`] (the same values to float
/// rounding, in about half the time); everything else through the decoder's tensors.
pub struct LatentOracle<'a> {
    vae: &'a Vae,
    tokens: DecoderTokens,
    device: Device,
    pass: Option<VecSetQueryPass>,
}

impl<'a> LatentOracle<'a> {
    /// Prepare the decoder of latent `z` `[1, M, C]`.
    pub fn new(vae: &'a Vae, z: Tensor<3>) -> Self {
        let device = z.device();
        let cpu = on_cpu(&z);
        let tokens = vae.decode_tokens(z);
        let pass = match (vae, &tokens) {
            (Vae::VecSet(v), DecoderTokens::VecSet(t)) if cpu => Some(VecSetQueryPass::new(v, t)),
            _ => None,
        };
        LatentOracle {
            vae,
            tokens,
            device,
            pass,
        }
    }
}

impl SdfOracle for LatentOracle<'_> {
    fn evaluate(&self, points: &[Point3]) -> Vec<Real> {
        if let Some(pass) = &self.pass {
            return pass.sdf(points);
        }
        let flat: Vec<f32> = points.iter().flat_map(|p| [p.x, p.y, p.z]).collect();
        let x = Tensor::<3>::from_data(TensorData::new(flat, [1, points.len(), 3]), &self.device);
        self.vae
            .sdf(&self.tokens, x)
            .into_data()
            .try_to_vec::<f32>()
            .unwrap_or_else(|_| vec![Real::NAN; points.len()])
    }

    // `parallel_batches` keeps its default: the CPU backend runs each batch on one thread, so
    // the batches go to rayon's threads (and come back in order, so the field does not depend
    // on the thread count).
    fn batch_size(&self) -> usize {
        4_096
    }
}
