//! The benchmark of the paper's Table 1 and its sampler ablation: scan held-out shapes,
//! reconstruct each with each method, compare with the ground truth (CD, CA, F-score), and lay
//! the numbers out as the paper does. Every case is written to its own file as it finishes, so
//! an interrupted run resumes where it stopped.
//!
//! - [`config`]: what a run measures (input, methods, settings) and what one case gives;
//! - [`dataset`]: the held-out shapes (ggl's test split, the authors' layout, meshes);
//! - [`layout`]: the run folder, its recorded settings and the finished cases;
//! - [`case`]: one shape with one method;
//! - [`run`]: every case, shapes in parallel;
//! - [`report`]: the tables and the picture grid.
#![deny(missing_docs)]

pub mod case;
pub mod config;
pub mod dataset;
mod error;
mod guard;
pub mod layout;
pub mod report;
pub mod run;

pub use case::{ground_truth_points, input_cloud, run_case};
pub use config::{BenchConfig, BenchInput, CaseResult, Method};
pub use dataset::{BenchShape, GroundTruth, Layout, load_shapes};
pub use error::{BenchError, Result};
pub use layout::{RunLayout, case_mesh};
pub use report::{Cell, Row, Summary, grid_picture, summarize};
pub use run::run_bench;
