//! ggl-core against analytic answers.

mod io;
mod marching_cubes;
mod metrics;
mod sampling;
mod sdf;
mod shapes;
