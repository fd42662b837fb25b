//! The frame a point cloud is reconstructed in: how it is brought into the box `[-1, 1]^3` in
//! which the model encodes, decodes and meshes.

use ggl_core::Normalization;
use ggl_core::bounding_volume::Aabb;
use ggl_core::math::{Point3, Real};
use serde::{Deserialize, Serialize};

use crate::{ModelError, Result};

/// How the input is brought into the model's frame, the box `[-1, 1]^3` in which the model
/// encodes, decodes and meshes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum InputFrame {
    /// [`InputFrame::Object`] when the cloud looks centred on its object, otherwise
    /// [`InputFrame::World`]. A complete cloud counts as centred when its bounding-box centre
    /// lies within a quarter of its largest point norm of the origin; a partial one
    /// ([`crate::reconstruct::ReconstructConfig::partial`]), whose box centre a cut moves by up to half the
    /// object's size, when the origin lies inside its bounding box grown on each side by
    /// [`PARTIAL_BOX_MARGIN`] of the box's size.
    Auto,
    /// The paper's convention, for a scan given in its object's frame: scale by the largest
    /// point norm about the cloud's own origin, which stays the object's centre.
    #[serde(alias = "max-norm")]
    Object,
    /// For a cloud in an arbitrary world frame: centre on its bounding box and scale its
    /// largest distance from that centre to 1, or for a partial cloud to
    /// [`WORLD_PARTIAL_RADIUS`], so that the part that was not scanned still fits the box.
    #[serde(alias = "unit-sphere")]
    World,
}

/// The radius that [`InputFrame::World`] gives a partial cloud about its box centre, so that
/// the completion may reach twice as far from that centre as the scan does. On the four
/// categories' test shapes cut in half through their centre along each axis (24 cuts,
/// `tests/model/frame.rs`), the whole shape then stays inside `[-1, 1]^3` wherever the scan
/// shows at least half of the object's span across the cut (22 of the 24); of the other two,
/// the airplane's tail half without its wings reaches 1.42. A partial scan of an elongated
/// object is best given in its object's frame.
pub const WORLD_PARTIAL_RADIUS: Real = 0.5;

/// How far beyond its bounding box, as a fraction of the box's size per axis, the origin may
/// lie for [`InputFrame::Auto`] to keep a partial cloud's own origin: a cut through the
/// object's centre leaves that centre on the box's face.
pub const PARTIAL_BOX_MARGIN: Real = 0.25;

/// The frame of a cloud, complete or `partial`: see [`InputFrame`].
pub fn input_frame(points: &[Point3], frame: InputFrame, partial: bool) -> Result<Normalization> {
    let none =
        || ModelError::InvalidInput("the point cloud is empty or all its points coincide".into());
    let mut world = Normalization::unit_sphere(points).ok_or_else(none)?;
    let object = Normalization::max_norm(points).ok_or_else(none)?;
    let centred = if partial {
        let b = Aabb::from_points(points);
        let margin = b.extents() * PARTIAL_BOX_MARGIN;
        (0..3).all(|a| b.mins[a] - margin[a] <= 0.0 && 0.0 <= b.maxs[a] + margin[a])
    } else {
        world.center.norm() <= 0.25 * object.scale
    };
    if partial {
        world.scale /= WORLD_PARTIAL_RADIUS;
    }
    Ok(match frame {
        InputFrame::Object => object,
        InputFrame::World => world,
        InputFrame::Auto if centred => object,
        InputFrame::Auto => world,
    })
}
