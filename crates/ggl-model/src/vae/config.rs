use serde::{Deserialize, Serialize};

/// Which shape of model maps point clouds to latents and latents to signed distance.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum VaeArchitecture {
    /// The paper's rebalanced VecSet: `tokens` latent tokens found by farthest-point sampling,
    /// decoded by self-attention and one cross-attention per query.
    #[default]
    VecSet,
    /// Latent cells on a fixed `cells^3` grid over `[-1, 1]^3` (`tokens = cells^3`), decoded
    /// by 3D convolutions into a finer feature grid that is interpolated at each query and
    /// read out by a small MLP ([`GridConfig`]).
    Grid,
}

/// The sizes of the [`VaeArchitecture::Grid`] model (unused by the VecSet).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct GridConfig {
    /// Latent cells per axis; the latent has `cells^3` tokens of `channels`. Default 8.
    pub cells: usize,
    /// Channels of the decoder's feature grid (`2 * cells` per axis), and of the query's
    /// Fourier-feature projection concatenated with them. Default 32.
    pub features: usize,
    /// Hidden width of the read-out MLP (two hidden layers). Default 64.
    pub hidden: usize,
    /// Channels of a second, finer feature grid (`4 * cells` per axis: a transposed
    /// convolution doubles the first grid, a convolution follows), whose interpolated
    /// features are projected to `features` channels and added to the first grid's; 0 (the
    /// default) for none. The latent stays `cells^3`: the finer grid gives the read-out
    /// detail below the first grid's cell (a chair's slats). The projection starts at zero,
    /// so the model starts as the same model without it, and a run of one can go on as the
    /// other (`ggl train vae --init`).
    pub fine_features: usize,
    /// Fourier frequencies (π·2^k, k < this) of each input point's offset inside its latent
    /// cell (scaled to [-1, 1]), embedded and added to the encoder's point features; 0 (the
    /// default) for none. Without them the encoder sees only the point's position in the box,
    /// whose finest features (`frequencies`) vary slowly across one cell, so what lies inside
    /// a cell (two slats and the gap between them) is hard for it to tell apart. The
    /// embedding's projection starts at zero, so a model with them starts as the same model
    /// without (`ggl train vae --init`).
    pub local_frequencies: usize,
    /// How the feature grid is read at a query ([`Interpolation`]). Default `trilinear`, the
    /// interpolation of every model trained before the choice existed.
    #[serde(default)]
    pub interpolation: Interpolation,
}

/// How the decoder reads its cell-centred feature grid at a query point.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Interpolation {
    /// The 8 surrounding cells, weighted trilinearly. The features are continuous but their
    /// slope jumps at every face of the grid, which the read-out MLP turns into creases of the
    /// surface on a lattice of the feature grid's cells (visible on flat, axis-aligned faces).
    #[default]
    Trilinear,
    /// The 27 cells around the nearest cell centre, weighted by the quadratic B-spline (per
    /// axis `(1/2 - f)^2 / 2`, `3/4 - f^2`, `(1/2 + f)^2 / 2` at offset `f` from that centre):
    /// the features and their slope are continuous everywhere, at 27/8 the gather's cost. A
    /// B-spline smooths rather than interpolates, so the features at a cell centre are a blend
    /// of its neighbours'.
    Bspline,
}

impl Default for GridConfig {
    fn default() -> Self {
        GridConfig {
            cells: 8,
            features: 32,
            hidden: 64,
            fine_features: 0,
            local_frequencies: 0,
            interpolation: Interpolation::Trilinear,
        }
    }
}

/// The architecture of the VAE. The paper's reference sizes are in the field docs; the
/// defaults are a small model that trains on a 2-core CPU.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct VaeConfig {
    /// The shape of model. A config file that does not name it gets the VecSet, the only
    /// architecture of files written before the grid existed.
    #[serde(default)]
    pub architecture: VaeArchitecture,
    /// Latent tokens M (reference 512). Default 128.
    pub tokens: usize,
    /// Channels per latent token C (reference 8). Default 16.
    pub channels: usize,
    /// Transformer width (reference 512). Default 128. For the grid: the width of the encoder's
    /// point MLP and convolutions and of the decoder's first convolution.
    pub width: usize,
    /// Attention heads (reference 8 of 64). Default 4.
    pub heads: usize,
    /// Self-attention blocks of the encoder, before the bottleneck (reference 16). Default 4.
    pub encoder_blocks: usize,
    /// Self-attention blocks of the decoder, after the bottleneck (reference 8). Default 2.
    pub decoder_blocks: usize,
    /// Fourier frequencies per axis of the point embedding (reference 8). Default 8.
    pub frequencies: usize,
    /// Hidden width of the GEGLU feed-forward layers, in multiples of the width. Default 4.
    pub ff_mult: usize,
    /// The grid model's sizes (used when `architecture` is `grid`).
    pub grid: GridConfig,
}

impl Default for VaeConfig {
    fn default() -> Self {
        VaeConfig {
            tokens: 128,
            channels: 16,
            width: 128,
            heads: 4,
            encoder_blocks: 4,
            decoder_blocks: 2,
            frequencies: 8,
            ff_mult: 4,
            architecture: VaeArchitecture::VecSet,
            grid: GridConfig::default(),
        }
    }
}

impl VaeConfig {
    /// The grid model with the given sizes (`tokens` set to `cells^3`), the transformer fields
    /// at their defaults (unused).
    pub fn grid(grid: GridConfig, channels: usize, width: usize) -> Self {
        VaeConfig {
            architecture: VaeArchitecture::Grid,
            tokens: grid.cells.pow(3),
            channels,
            width,
            grid,
            ..VaeConfig::default()
        }
    }

    /// Farthest-point query tokens the encoder needs per input cloud (none for the grid).
    pub fn query_tokens(&self) -> usize {
        match self.architecture {
            VaeArchitecture::VecSet => self.tokens,
            VaeArchitecture::Grid => 0,
        }
    }

    /// The paper's reference architecture (docs/REFERENCE.md).
    pub fn reference() -> Self {
        VaeConfig {
            tokens: 512,
            channels: 8,
            width: 512,
            heads: 8,
            encoder_blocks: 16,
            decoder_blocks: 8,
            frequencies: 8,
            ff_mult: 4,
            architecture: VaeArchitecture::VecSet,
            grid: GridConfig::default(),
        }
    }

    /// Check the sizes fit together.
    pub fn validate(&self) -> crate::Result<()> {
        let bad = |m: String| Err(crate::ModelError::InvalidSetting(m));
        crate::error::require_positive(
            "VAE sizes",
            &[
                self.tokens,
                self.channels,
                self.width,
                self.heads,
                self.frequencies,
                self.ff_mult,
            ],
        )?;
        if !self.width.is_multiple_of(self.heads) {
            return bad(format!(
                "width {} is not a multiple of heads {}",
                self.width, self.heads
            ));
        }
        if self.architecture == VaeArchitecture::Grid {
            let g = &self.grid;
            if g.cells < 2 || g.features == 0 || g.hidden == 0 {
                return bad(format!(
                    "grid sizes must be positive with at least 2 cells per axis (got cells {}, features {}, hidden {})",
                    g.cells, g.features, g.hidden
                ));
            }
            if self.tokens != g.cells.pow(3) {
                return bad(format!(
                    "the grid model has cells^3 = {} tokens, but tokens is {}",
                    g.cells.pow(3),
                    self.tokens
                ));
            }
        }
        if self.frequencies > 16 || self.grid.local_frequencies > 16 {
            return bad(format!(
                "frequencies {} or local_frequencies {} is above 16",
                self.frequencies, self.grid.local_frequencies
            ));
        }
        Ok(())
    }

    /// Elements of one latent (`tokens * channels`).
    pub fn latent_len(&self) -> usize {
        self.tokens * self.channels
    }
}
