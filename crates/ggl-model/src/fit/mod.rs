//! Per-shape fits with no learned prior, the paper's optimisation baselines: a neural signed
//! distance function trained on one point cloud alone.

mod config;
pub mod diffcd;
mod igr;
mod net;

pub use config::{FitNormals, IgrFitConfig};
pub use igr::{IgrFitReport, MIN_FIT_POINTS, fit_igr, mesh_net, reconstruct_igr};
pub use net::{SdfNet, SdfNetConfig};
