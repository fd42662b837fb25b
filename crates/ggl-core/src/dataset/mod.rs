//! Training samples for the VAE: what `ggl data prepare` writes for each mesh.

mod prepare;
mod sample;

pub use prepare::{
    PrepareConfig, PrepareOutcome, list_mesh_files, prepare_directory, prepare_mesh,
};
pub use sample::TrainingSample;
