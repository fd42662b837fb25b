//! Reconstruction metrics as the paper reports them: Chamfer distance (unsquared, symmetric
//! mean, usually quoted ×100), Chamfer angle (degrees, unoriented normals), and F-score.

mod chamfer;
mod nearest;

pub use chamfer::{MetricsConfig, ShapeMetrics, chamfer, evaluate_shapes, sample_for_metrics};
pub use nearest::NearestNeighbors;
