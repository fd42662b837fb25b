//! Spatial partitioning.

mod bvh;

pub use bvh::{Bvh, BvhNode, MAX_DEPTH, TRAVERSAL_STACK};
