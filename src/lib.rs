//! ggl: generative shape reconstruction with geometry-guided Langevin dynamics.
//!
//! This root package holds the workspace's integration tests and benches; the code lives in
//! [`ggl_core`] (geometry, I/O, metrics, the sampler) and [`ggl_model`] (the Burn networks).
pub use ggl_core;
pub use ggl_model;
