//! # ggl-core
//!
//! The burn-free half of ggl: geometry (point clouds, triangle meshes, signed distance,
//! ray casting, sampling, marching cubes), file I/O, and evaluation metrics.
//!
//! ```
//! use ggl_core::math::Point3;
//! use ggl_core::marching_cubes::{GridSpec, extract_dense};
//! use ggl_core::metrics::chamfer;
//! use ggl_core::rng::seeded;
//! use ggl_core::sampling::sample_surface;
//!
//! // Mesh an analytic sphere of radius 0.5 at two resolutions and compare the meshes.
//! let sphere = |p: &[Point3]| -> Vec<f32> { p.iter().map(|q| q.coords.norm() - 0.5).collect() };
//! let (fine, _) = extract_dense(&GridSpec::cube(64), &sphere).unwrap();
//! let (coarse, _) = extract_dense(&GridSpec::cube(16), &sphere).unwrap();
//! assert!(fine.edge_report().is_closed());
//! let a = sample_surface(&fine, 5000, &mut seeded(0)).unwrap();
//! let b = sample_surface(&coarse, 5000, &mut seeded(1)).unwrap();
//! let m = chamfer(&a, &b, 0.02).unwrap();
//! assert!(m.cd_x100 < 2.0);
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
pub mod render;
pub mod rng;
pub mod sampler;
pub mod sampling;
pub mod scan;
pub mod shape;
pub mod surface;
pub mod synth;

pub use error::{Error, Result};
pub use shape::{Normalization, PointCloud, TriMesh};
