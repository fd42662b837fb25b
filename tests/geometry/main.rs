//! ggl-core against analytic answers.

mod fuzz;
mod io;
mod marching_cubes;
mod metrics;
mod poisson;
mod prepare;
mod render;
mod sampler;
mod sampling;
mod scan;
mod sdf;
mod shapes;
mod smoothing;
mod synth;
