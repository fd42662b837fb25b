//! The VAE of either architecture, behind one interface: encode, decode the latent-only part
//! once, then answer signed distances (and their exact spatial gradient) at any queries.

use burn::module::Module;
use burn::tensor::{Device, Tensor};

use crate::Result;
use crate::run::{Weights, module_from_bytes, module_from_bytes_partial, module_to_bytes};
use crate::vae::decoder::VecSetTokens;
use crate::vae::grid::{FeatureGrid, GridVae};
use crate::vae::{Posterior, VaeArchitecture, VaeConfig, VecSetVae};

/// A VAE: point clouds to latents `[B, M, C]`, latents to signed distance.
#[derive(Module, Debug)]
// A process holds one or two VAEs: the variants' sizes do not matter, boxing would only add
// an indirection to every call.
#[allow(clippy::large_enum_variant)]
pub enum Vae {
    /// The rebalanced VecSet.
    VecSet(VecSetVae),
    /// Latent cells on a grid, local decoder.
    Grid(GridVae),
}

/// The decoder's latent-only part, ready for queries.
#[derive(Clone, Debug)]
pub enum DecoderTokens {
    /// Keys and values of the VecSet's query attention.
    VecSet(VecSetTokens),
    /// The grid model's feature grid.
    Grid(FeatureGrid),
}

impl Vae {
    /// A freshly initialised VAE of the config's architecture.
    pub fn new(config: &VaeConfig, device: &Device) -> Self {
        match config.architecture {
            VaeArchitecture::VecSet => Vae::VecSet(VecSetVae::new(config, device)),
            VaeArchitecture::Grid => Vae::Grid(GridVae::new(config, device)),
        }
    }

    /// Encode point clouds. `queries` are the VecSet's farthest-point query tokens
    /// ([`VaeConfig::query_tokens`] of them; the grid takes none and ignores them).
    ///
    /// # Shapes
    /// - `points`: `[B, N, 3]`, `queries`: `[B, M, 3]`, output: `[B, M, C]` twice
    pub fn encode(&self, points: Tensor<3>, queries: Tensor<3>) -> Posterior {
        match self {
            Vae::VecSet(v) => v.encode(points, queries),
            Vae::Grid(v) => v.encode(points),
        }
    }

    /// Run the latent-only part of the decoder.
    ///
    /// # Shapes
    /// - `z`: `[B, M, C]`
    pub fn decode_tokens(&self, z: Tensor<3>) -> DecoderTokens {
        match self {
            Vae::VecSet(v) => DecoderTokens::VecSet(v.decode_tokens(z)),
            Vae::Grid(v) => DecoderTokens::Grid(v.decode_grid(z)),
        }
    }

    /// The latent-only part for the given `queries` alone (`[B, N, 3]` each): the grid model
    /// computes its feature grid only where they read it ([`GridVae::decode_grid_at`]); the
    /// VecSet's tokens serve any query.
    pub fn decode_tokens_at(&self, z: Tensor<3>, queries: &[&Tensor<3>]) -> DecoderTokens {
        match self {
            Vae::VecSet(v) => DecoderTokens::VecSet(v.decode_tokens(z)),
            Vae::Grid(v) => DecoderTokens::Grid(v.decode_grid_at(z, queries)),
        }
    }

    /// Signed distance at query points (raw, untruncated).
    ///
    /// # Shapes
    /// - `x`: `[B, N, 3]`, output: `[B, N]`
    pub fn sdf(&self, tokens: &DecoderTokens, x: Tensor<3>) -> Tensor<2> {
        match (self, tokens) {
            (Vae::VecSet(v), DecoderTokens::VecSet(t)) => v.sdf(t, x),
            (Vae::Grid(v), DecoderTokens::Grid(t)) => v.sdf(t, x),
            _ => panic!("decoder tokens of another architecture"),
        }
    }

    /// Signed distance and its exact gradient in `x`, both differentiable in the latent.
    ///
    /// # Shapes
    /// - `x`: `[B, N, 3]`, output: `([B, N], [B, N, 3])`
    pub fn sdf_with_gradient(
        &self,
        tokens: &DecoderTokens,
        x: Tensor<3>,
    ) -> (Tensor<2>, Tensor<3>) {
        match (self, tokens) {
            (Vae::VecSet(v), DecoderTokens::VecSet(t)) => v.sdf_with_gradient(t, x),
            (Vae::Grid(v), DecoderTokens::Grid(t)) => v.sdf_with_gradient(t, x),
            _ => panic!("decoder tokens of another architecture"),
        }
    }
}

/// The weights file holds the architecture's own module, without the enum's variant name in
/// the parameter paths, so that VecSet weights saved before the grid existed still load.
impl Vae {
    /// This model (freshly made from a wider config) starting as the same function as
    /// `trained`, a narrower grid model ([`crate::vae::check_widening`] says which pairs fit;
    /// the module `widen` how).
    pub fn widened_from(self, trained: &Vae) -> Result<Self> {
        match (self, trained) {
            (Vae::Grid(fresh), Vae::Grid(t)) => Ok(Vae::Grid(crate::vae::widen::widen(fresh, t))),
            _ => Err(crate::ModelError::InvalidSetting(
                "only grid models can be widened".into(),
            )),
        }
    }

    /// Load the weights of a model that shares this one's parameters but may lack some
    /// (a grid model without the finer grid into one with it): the missing ones keep their
    /// initialisation.
    pub fn with_partial_weights(self, bytes: &[u8], what: &str) -> Result<Self> {
        Ok(match self {
            Vae::VecSet(v) => Vae::VecSet(module_from_bytes_partial(v, bytes, what)?),
            Vae::Grid(v) => Vae::Grid(module_from_bytes_partial(v, bytes, what)?),
        })
    }
}

impl Weights for Vae {
    fn to_weights(&self) -> Result<Vec<u8>> {
        match self {
            Vae::VecSet(v) => module_to_bytes(v),
            Vae::Grid(v) => module_to_bytes(v),
        }
    }

    fn with_weights(self, bytes: &[u8], what: &str) -> Result<Self> {
        Ok(match self {
            Vae::VecSet(v) => Vae::VecSet(module_from_bytes(v, bytes, what)?),
            Vae::Grid(v) => Vae::Grid(module_from_bytes(v, bytes, what)?),
        })
    }
}
