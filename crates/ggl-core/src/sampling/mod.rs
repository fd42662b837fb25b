//! Sampling points: on a mesh's surface, near it, in its narrow gaps and thin parts, uniformly
//! in a box, and farthest-point subsets.

mod farthest_point;
mod narrow;
mod surface;
mod volume;

pub use farthest_point::farthest_point_sampling;
pub use narrow::{NarrowSampling, NarrowSide, is_narrow_at, sample_narrow_near_surface};
pub use surface::{SurfaceSampler, sample_surface};
pub use volume::{sample_near_surface, sample_uniform_box};
