//! Surfaces from points without a learned model: normals estimated and oriented from the
//! points, and screened Poisson reconstruction, the classical baseline of `ggl reconstruct
//! --sampler poisson`.

pub mod normals;
mod poisson;
mod poisson_level;
pub mod visibility;

pub use poisson::{PoissonBoundary, PoissonConfig, PoissonReport, poisson_reconstruct};
