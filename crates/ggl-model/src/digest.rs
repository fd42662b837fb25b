//! A model's fingerprint: a 64-bit FNV-1a hash of its configs and weights, so that a
//! benchmark folder resumed with another model (another `--model`, or a binary with another
//! embedded model) is refused instead of mixing its cases with the new model's.

use burn::module::{Module, ModuleVisitor, Param};
use burn::tensor::{Bool, Int, Tensor, TensorData};

use crate::latent::LatentModel;

const FNV_OFFSET: u64 = 0xcbf2_9ce4_8422_2325;
const FNV_PRIME: u64 = 0x0000_0100_0000_01b3;

/// FNV-1a of `bytes`, continuing from the state `h`.
fn fnv1a_continue(mut h: u64, bytes: &[u8]) -> u64 {
    for &b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(FNV_PRIME);
    }
    h
}

/// Hashes every parameter's shape and values in the module's order (not the burnpack bytes,
/// which carry each parameter's random id).
struct ParameterHash(u64);

impl ParameterHash {
    fn eat<const D: usize>(&mut self, shape: [usize; D], data: TensorData) {
        for d in shape {
            self.0 = fnv1a_continue(self.0, &(d as u64).to_le_bytes());
        }
        self.0 = fnv1a_continue(self.0, data.as_bytes());
    }
}

impl ModuleVisitor for ParameterHash {
    fn visit_float<const D: usize>(&mut self, param: &Param<Tensor<D>>) {
        let t = param.val();
        self.eat(t.dims(), t.into_data());
    }
    fn visit_int<const D: usize>(&mut self, param: &Param<Tensor<D, Int>>) {
        let t = param.val();
        self.eat(t.dims(), t.into_data());
    }
    fn visit_bool<const D: usize>(&mut self, param: &Param<Tensor<D, Bool>>) {
        let t = param.val();
        self.eat(t.dims(), t.into_data());
    }
}

impl LatentModel {
    /// The model's fingerprint, 16 hex digits: the hash of the VAE's config and parameter
    /// values, the encoder's input count, and the prior's config and parameter values when it
    /// has a trained prior. The same weights give the same digest wherever they were loaded
    /// from.
    pub fn digest(&self) -> String {
        let config = |h: u64, c: serde_json::Result<Vec<u8>>| {
            fnv1a_continue(h, &c.expect("configs serialise"))
        };
        let mut h = ParameterHash(config(FNV_OFFSET, serde_json::to_vec(&self.vae_config)));
        self.vae.visit(&mut h);
        h.0 = fnv1a_continue(h.0, &(self.encoder_points as u64).to_le_bytes());
        if self.prior_trained {
            h.0 = config(h.0, serde_json::to_vec(&self.denoiser_config));
            self.denoiser.visit(&mut h);
        }
        format!("{:016x}", h.0)
    }
}

#[cfg(test)]
mod tests {
    use super::{FNV_OFFSET, fnv1a_continue};

    #[test]
    fn fnv1a_matches_the_published_test_vectors() {
        // FNV-1a 64 of "", "a" and "foobar", the reference's test values.
        assert_eq!(fnv1a_continue(FNV_OFFSET, b""), 0xcbf2_9ce4_8422_2325);
        assert_eq!(fnv1a_continue(FNV_OFFSET, b"a"), 0xaf63_dc4c_8601_ec8c);
        assert_eq!(fnv1a_continue(FNV_OFFSET, b"foobar"), 0x8594_4171_f739_67e8);
    }
}
