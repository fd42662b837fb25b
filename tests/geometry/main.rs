//! ggl-core against analytic answers.

mod io;
mod marching_cubes;
mod metrics;
mod render;
mod sampling;
mod scan;
mod sdf;
mod shapes;
mod synth;
