//! Sampling points: on a mesh's surface, near it, uniformly in a box, and farthest-point
//! subsets.

mod farthest_point;
mod surface;
mod volume;

pub use farthest_point::farthest_point_sampling;
pub use surface::{SurfaceSampler, sample_surface};
pub use volume::{sample_near_surface, sample_uniform_box};
