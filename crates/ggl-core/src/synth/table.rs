//! Tables: a rectangular, round or oval top on four legs, a pedestal or trestles, with an
//! optional lower shelf.

use crate::math::{Point3, Vector3};
use crate::synth::csg::Csg;
use crate::synth::draw::Draw;
use crate::synth::parts::{capsule, cylinder, round_box};

pub fn table(d: &mut Draw) -> Csg {
    let mut parts = Vec::new();
    let h = d.uniform("height", 0.62, 0.80);
    let t = d.uniform("top_thickness", 0.03, 0.06);
    let top_y = h - t / 2.0;
    // Half extents of the top along x and z (the footprint the base must fit under).
    let (hx, hz, round_top) = match d.choice(
        "top",
        &[("rectangular", 0.45), ("round", 0.3), ("oval", 0.25)],
    ) {
        "rectangular" => {
            let hx = d.uniform("top_length", 0.8, 1.6) / 2.0;
            let hz = d.uniform("top_width", 0.5, 0.9) / 2.0;
            parts.push(round_box(
                Point3::new(0.0, top_y, 0.0),
                Vector3::new(hx, t / 2.0, hz),
                d.uniform("top_rounding", 0.005, 0.02),
            ));
            (hx, hz, false)
        }
        "round" => {
            let r = d.uniform("top_radius", 0.35, 0.6);
            parts.push(cylinder(
                Point3::new(0.0, h - t, 0.0),
                Point3::new(0.0, h, 0.0),
                r,
            ));
            (r, r, true)
        }
        _ => {
            let hz = d.uniform("top_width", 0.5, 0.85) / 2.0;
            let hx = hz + d.uniform("top_extra_length", 0.2, 0.6) / 2.0;
            // A stadium: a box between two round ends.
            parts.push(round_box(
                Point3::new(0.0, top_y, 0.0),
                Vector3::new(hx - hz, t / 2.0, hz),
                0.005,
            ));
            for sx in [1.0, -1.0] {
                let x = sx * (hx - hz);
                parts.push(cylinder(
                    Point3::new(x, h - t, 0.0),
                    Point3::new(x, h, 0.0),
                    hz,
                ));
            }
            (hx, hz, true)
        }
    };
    let under = h - t;
    match d.choice(
        "base",
        &[("four_legs", 0.5), ("pedestal", 0.25), ("trestle", 0.25)],
    ) {
        "four_legs" => {
            let r = d.uniform("leg_radius", 0.022, 0.045);
            let square = d.flag("square_legs", 0.5);
            // Round tops keep their legs inside the rim.
            let f = if round_top { 0.62 } else { 1.0 };
            let inset = d.uniform("leg_inset", 0.02, 0.1) + r;
            let (lx, lz) = (hx * f - inset, hz * f - inset);
            for (sx, sz) in [(1.0, 1.0), (1.0, -1.0), (-1.0, 1.0), (-1.0, -1.0)] {
                let (x, z) = (sx * lx, sz * lz);
                if square {
                    parts.push(round_box(
                        Point3::new(x, under / 2.0, z),
                        Vector3::new(r, under / 2.0 + 0.005, r),
                        0.006,
                    ));
                } else {
                    parts.push(cylinder(
                        Point3::new(x, 0.0, z),
                        Point3::new(x, under + 0.005, z),
                        r,
                    ));
                }
            }
            if d.flag("apron", 0.5) && !round_top {
                let ah = d.uniform("apron_height", 0.05, 0.1);
                parts.push(round_box(
                    Point3::new(0.0, under - ah / 2.0, lz),
                    Vector3::new(lx, ah / 2.0, 0.012),
                    0.004,
                ));
                parts.push(round_box(
                    Point3::new(0.0, under - ah / 2.0, -lz),
                    Vector3::new(lx, ah / 2.0, 0.012),
                    0.004,
                ));
            }
            if d.flag("shelf", 0.3) {
                let y = d.uniform("shelf_height", 0.12, 0.3);
                let st = d.uniform("shelf_thickness", 0.025, 0.04);
                parts.push(round_box(
                    Point3::new(0.0, y, 0.0),
                    Vector3::new(lx + r * 0.5, st / 2.0, lz + r * 0.5),
                    0.004,
                ));
            }
        }
        "pedestal" => {
            let r = d.uniform("column_radius", 0.04, 0.08);
            parts.push(cylinder(
                Point3::new(0.0, 0.02, 0.0),
                Point3::new(0.0, under + 0.005, 0.0),
                r,
            ));
            let reach = d.uniform("foot_reach", 0.6, 0.9) * hx.min(hz).max(0.3);
            if d.flag("disc_foot", 0.5) {
                parts.push(cylinder(
                    Point3::new(0.0, 0.0, 0.0),
                    Point3::new(0.0, 0.035, 0.0),
                    reach,
                ));
            } else {
                let fr = d.uniform("foot_radius", 0.02, 0.035);
                for (dx, dz) in [(1.0, 0.0), (-1.0, 0.0), (0.0, 1.0), (0.0, -1.0)] {
                    let along = if dx != 0.0 {
                        hx.max(reach) * 0.8
                    } else {
                        reach
                    };
                    parts.push(capsule(
                        Point3::new(0.0, fr + 0.02, 0.0),
                        Point3::new(dx * along, fr, dz * along),
                        fr,
                    ));
                }
            }
            if d.flag("shelf", 0.2) {
                let y = d.uniform("shelf_height", 0.15, 0.3);
                parts.push(cylinder(
                    Point3::new(0.0, y, 0.0),
                    Point3::new(0.0, y + 0.03, 0.0),
                    reach * 0.8,
                ));
            }
        }
        _ => {
            let bt = d.uniform("board_thickness", 0.03, 0.05);
            let inset = d.uniform("trestle_inset", 0.05, 0.15) * hx;
            let x0 = hx * if round_top { 0.6 } else { 1.0 } - inset - bt / 2.0;
            let span = hz * d.uniform("board_span", 0.35, 0.6);
            let foot = hz * 0.85;
            for sx in [1.0, -1.0] {
                let x = sx * x0;
                parts.push(round_box(
                    Point3::new(x, under / 2.0, 0.0),
                    Vector3::new(bt / 2.0, under / 2.0 + 0.005, span),
                    0.006,
                ));
                parts.push(round_box(
                    Point3::new(x, 0.025, 0.0),
                    Vector3::new(bt, 0.025, foot),
                    0.01,
                ));
            }
            let sy = d.uniform("stretcher_height", 0.2, 0.45) * under;
            parts.push(round_box(
                Point3::new(0.0, sy, 0.0),
                Vector3::new(x0, 0.03, 0.02),
                0.008,
            ));
            if d.flag("shelf", 0.2) {
                parts.push(round_box(
                    Point3::new(0.0, 0.12, 0.0),
                    Vector3::new(x0, 0.015, span * 0.9),
                    0.004,
                ));
            }
        }
    }
    Csg::Union { k: 0.008, parts }
}
