//! Spatial partitioning.

mod bvh;

pub use bvh::{Bvh, BvhNode};
