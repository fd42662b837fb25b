//! Point clouds, triangle meshes and the unit-sphere normalisation.

mod normalization;
mod point_cloud;
mod smoothing;
mod tri_mesh;

pub use normalization::Normalization;
pub use point_cloud::PointCloud;
pub use smoothing::TaubinConfig;
pub use tri_mesh::TriMesh;
pub(crate) use tri_mesh::position_key;
