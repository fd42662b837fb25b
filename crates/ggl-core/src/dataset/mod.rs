//! Training samples for the VAE: what `ggl data prepare` writes for each mesh.

pub mod furniture;
mod prepare;
mod sample;
mod sign_check;

pub use prepare::{
    PrepareConfig, PrepareOutcome, list_mesh_files, prepare_directory, prepare_mesh,
};
pub use sample::TrainingSample;
pub use sign_check::{Agreement, SignCheck, SignCheckConfig, check_signs};
