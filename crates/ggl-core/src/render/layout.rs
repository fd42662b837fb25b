use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::bounding_volume::Aabb;
use crate::math::Real;
use crate::render::label::{draw_text, text_width};
use crate::render::{Drawable, Image, View, render_view};

/// One column of a picture: a label over the views of some drawables.
#[derive(Clone, Debug)]
pub struct Panel<'a> {
    /// Shown above the column.
    pub label: String,
    /// What the column shows.
    pub items: Vec<Drawable<'a>>,
}

/// How pictures are laid out.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct RenderConfig {
    /// Side of each view, in pixels. Default 320.
    pub size: usize,
    /// Views per panel (rows), at azimuths spread evenly from 35 degrees. Default 1.
    pub views: usize,
    /// Elevation of the views in degrees. Default 20.
    pub elevation: Real,
    /// Radius of point splats in pixels. Default 1.5.
    pub splat_px: Real,
    /// One frame for all panels (true: sizes compare) or one per panel. Default true.
    pub shared_frame: bool,
    /// Panels per row of the picture (0: all in one row). Default 0.
    pub columns: usize,
}

impl Default for RenderConfig {
    fn default() -> Self {
        RenderConfig {
            size: 320,
            views: 1,
            elevation: 20.0,
            splat_px: 1.5,
            shared_frame: true,
            columns: 0,
        }
    }
}

fn bounds(items: &[Drawable<'_>]) -> Aabb {
    let mut b = Aabb::empty();
    for item in items {
        match item {
            Drawable::Mesh(m, _) | Drawable::ColoredMesh(m, _) => {
                m.vertices.iter().for_each(|p| b.grow(p))
            }
            Drawable::Points(c, _) => c.points.iter().for_each(|p| b.grow(p)),
        }
    }
    b
}

/// Render panels side by side (columns), each from `config.views` views (rows), labelled.
pub fn render_panels(panels: &[Panel<'_>], config: &RenderConfig) -> Image {
    let size = config.size.max(16);
    let scale = if size >= 256 { 2 } else { 1 };
    let label_h = if panels.iter().any(|p| !p.label.is_empty()) {
        8 * scale + 8
    } else {
        0
    };
    let all: Vec<Drawable<'_>> = panels
        .iter()
        .flat_map(|p| p.items.iter().copied())
        .collect();
    let frame = |items: &[Drawable<'_>]| {
        let b = bounds(items);
        if b.mins.x > b.maxs.x {
            (crate::math::Point3::origin(), 1.0)
        } else {
            (b.center(), (b.extents() * 0.5).norm().max(1e-6))
        }
    };
    let shared = frame(&all);
    let views = config.views.max(1);
    let cells: Vec<(usize, usize)> = (0..panels.len())
        .flat_map(|c| (0..views).map(move |r| (c, r)))
        .collect();
    let images: Vec<Image> = cells
        .par_iter()
        .map(|&(c, r)| {
            let (target, radius) = if config.shared_frame {
                shared
            } else {
                frame(&panels[c].items)
            };
            let az = 35.0 + 360.0 * r as Real / views as Real;
            let view = View::orbit(target, radius, az, config.elevation);
            render_view(&panels[c].items, &view, size, config.splat_px)
        })
        .collect();
    let columns = if config.columns == 0 {
        panels.len().max(1)
    } else {
        config.columns.min(panels.len().max(1))
    };
    let rows = panels.len().div_ceil(columns).max(1);
    let block = label_h + size * views;
    // Top-left corner of panel p.
    let origin = |p: usize| ((p % columns) * size, (p / columns) * block);
    let mut out = Image::filled(size * columns, block * rows, [255, 255, 255]);
    for (&(c, r), img) in cells.iter().zip(&images) {
        let (x, y) = origin(c);
        out.blit(img, x, y + label_h + r * size);
    }
    for (c, p) in panels.iter().enumerate() {
        let (x0, y0) = origin(c);
        // Large letters when the label fits, small ones when not, cut short as a last resort.
        let room = size.saturating_sub(8);
        let scale = if text_width(&p.label, scale) <= room {
            scale
        } else {
            1
        };
        let mut label = p.label.clone();
        while label.chars().count() > 1 && text_width(&label, scale) > room {
            label.pop();
        }
        let x = x0 + (size.saturating_sub(text_width(&label, scale))) / 2;
        draw_text(&mut out, &label, x, y0 + 4, scale, [30, 30, 30]);
    }
    out
}
