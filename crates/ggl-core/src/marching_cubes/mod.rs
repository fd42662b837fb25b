//! Marching cubes: from a dense grid of values, or from a signed distance oracle evaluated
//! on a dense grid or hierarchically (coarse grid first, then only the narrow band around the
//! surface, level by level, as in FlashVDM's hierarchical volume decoding).
//!
//! The output has one vertex per crossed grid edge, triangles oriented so that their normals
//! point towards positive values (outside), and is watertight wherever the surface stays
//! inside the grid. Each cell is polygonised by tracing the iso-contour around its six faces,
//! with face ambiguities resolved by the asymptotic decider, so neighbouring cells always
//! agree on their shared face. A contour loop that no fan can triangulate without a chord
//! across an ambiguous face (possible only in cells with such a face, and never met on the
//! smooth fields of the tests) gets one extra vertex at its centre.

mod dense;
mod grid;
mod hierarchical;
mod oracle;
mod polygonize;

pub use dense::extract_dense;
pub use grid::GridSpec;
pub use hierarchical::{HierarchicalConfig, extract_hierarchical};
pub use oracle::{MeshingStats, SdfOracle};
pub use polygonize::polygonize_grid;
