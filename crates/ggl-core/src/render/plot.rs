//! Line plots of training curves.

use crate::math::Real;
use crate::render::Image;
use crate::render::label::{draw_text, text_width};

/// One curve: a name and `(x, y)` points.
#[derive(Clone, Debug)]
pub struct Series {
    /// Shown in the legend.
    pub name: String,
    /// The points, in increasing x.
    pub points: Vec<(f64, f64)>,
}

const PALETTE: [[u8; 3]; 6] = [
    [31, 119, 180],
    [214, 39, 40],
    [44, 160, 44],
    [255, 127, 14],
    [148, 103, 189],
    [90, 90, 90],
];

fn line(img: &mut Image, (x0, y0): (Real, Real), (x1, y1): (Real, Real), color: [u8; 3]) {
    let steps = ((x1 - x0).abs().max((y1 - y0).abs()).ceil() as usize).max(1);
    for s in 0..=steps {
        let t = s as Real / steps as Real;
        img.set(
            (x0 + (x1 - x0) * t) as isize,
            (y0 + (y1 - y0) * t) as isize,
            color,
        );
    }
}

/// Plot curves on a log-scale y axis (values <= 0 are skipped), with axes, decade ticks and a
/// legend.
pub fn plot_log_curves(series: &[Series], title: &str, width: usize, height: usize) -> Image {
    let mut img = Image::filled(width, height, [255, 255, 255]);
    let (left, right, top, bottom) = (70.0, 20.0, 30.0, 40.0);
    let pos: Vec<(f64, f64)> = series
        .iter()
        .flat_map(|s| s.points.iter().copied())
        .filter(|p| p.1 > 0.0 && p.1.is_finite())
        .collect();
    draw_text(
        &mut img,
        title,
        (width.saturating_sub(text_width(title, 1))) / 2,
        10,
        1,
        [20, 20, 20],
    );
    if pos.is_empty() {
        return img;
    }
    let (xmin, xmax) = pos
        .iter()
        .fold((f64::MAX, f64::MIN), |a, p| (a.0.min(p.0), a.1.max(p.0)));
    let (lmin, lmax) = pos.iter().fold((f64::MAX, f64::MIN), |a, p| {
        (a.0.min(p.1.log10()), a.1.max(p.1.log10()))
    });
    let (lmin, lmax) = (lmin.floor(), lmax.ceil().max(lmin.floor() + 1.0));
    let xspan = (xmax - xmin).max(1e-9);
    let pw = width as Real - left - right;
    let ph = height as Real - top - bottom;
    let to_px = |x: f64, y: f64| {
        (
            left + ((x - xmin) / xspan) as Real * pw,
            top + ((lmax - y.log10()) / (lmax - lmin)) as Real * ph,
        )
    };
    let axis = [60, 60, 60];
    line(&mut img, (left, top), (left, top + ph), axis);
    line(&mut img, (left, top + ph), (left + pw, top + ph), axis);
    let mut d = lmin;
    while d <= lmax + 1e-9 {
        let y = top + ((lmax - d) / (lmax - lmin)) as Real * ph;
        line(&mut img, (left - 4.0, y), (left + pw, y), [225, 225, 225]);
        let label = format!("1e{}", d as i64);
        draw_text(
            &mut img,
            &label,
            (left as usize).saturating_sub(8 + text_width(&label, 1)),
            y as usize - 4,
            1,
            axis,
        );
        d += 1.0;
    }
    let xl = format!("{}", xmax.round() as i64);
    draw_text(
        &mut img,
        &xl,
        (left + pw) as usize - text_width(&xl, 1),
        (top + ph) as usize + 8,
        1,
        axis,
    );
    draw_text(
        &mut img,
        &format!("{}", xmin.round() as i64),
        left as usize,
        (top + ph) as usize + 8,
        1,
        axis,
    );
    draw_text(
        &mut img,
        "step",
        (left + pw / 2.0) as usize - 16,
        (top + ph) as usize + 22,
        1,
        axis,
    );
    for (k, s) in series.iter().enumerate() {
        let color = PALETTE[k % PALETTE.len()];
        let pts: Vec<(Real, Real)> = s
            .points
            .iter()
            .filter(|p| p.1 > 0.0 && p.1.is_finite())
            .map(|p| to_px(p.0, p.1))
            .collect();
        for w in pts.windows(2) {
            line(&mut img, w[0], w[1], color);
        }
        let ly = top as usize + 6 + 12 * k;
        let lx = (left + pw) as usize - 120;
        line(
            &mut img,
            (lx as Real, ly as Real + 3.0),
            (lx as Real + 14.0, ly as Real + 3.0),
            color,
        );
        draw_text(&mut img, &s.name, lx + 18, ly, 1, color);
    }
    img
}
