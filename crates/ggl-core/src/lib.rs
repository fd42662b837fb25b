//! # ggl-core
//!
//! The burn-free half of ggl: geometry (point clouds, triangle meshes, signed distance,
//! ray casting, sampling, marching cubes), file I/O, and evaluation metrics.
//!
//! ```
//! use ggl_core::math::Point3;
//! use ggl_core::marching_cubes::{GridSpec, extract_dense};
//! use ggl_core::metrics::{chamfer, MetricsConfig};
//!
//! // Mesh an analytic sphere of radius 0.5 and compare it with itself.
//! let grid = GridSpec::cube(32);
//! let sphere = |p: &[Point3]| -> Vec<f32> { p.iter().map(|q| q.coords.norm() - 0.5).collect() };
//! let (mesh, _stats) = extract_dense(&grid, &sphere).unwrap();
//! assert!(mesh.edge_report().is_closed());
//! ```
#![deny(missing_docs)]

pub mod bounding_volume;
pub mod dataset;
mod error;
pub mod io;
pub mod marching_cubes;
pub mod math;
pub mod metrics;
pub mod partitioning;
pub mod query;
pub mod rng;
pub mod sampling;
pub mod shape;

pub use error::{Error, Result};
pub use shape::{Normalization, PointCloud, TriMesh};
