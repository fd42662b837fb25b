//! A small software renderer for looking at shapes: z-buffered, shaded triangles and point
//! splats, several fixed views, and labelled grids for comparisons.

mod image;
mod label;
mod layout;
mod plot;
mod ramp;
mod raster;

pub use image::Image;
pub use layout::{Panel, RenderConfig, render_panels};
pub use plot::{Series, plot_log_curves};
pub use ramp::{ramp, ramp_colors};
pub use raster::{Drawable, View, render_view};
