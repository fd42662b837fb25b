//! Chairs: a seat, a base (four legs, sled runners or a swivel star), a back (solid or
//! slatted, upright or reclined), optional arms and stretchers.

use crate::math::{Point3, Real, Vector3};
use crate::synth::csg::{Csg, rotation};
use crate::synth::draw::Draw;
use crate::synth::parts::{capsule, cylinder, ellipsoid, rotated_box, round_box};

/// cos and sin of 72 degrees, for the five arms of a swivel base.
const C72: Real = 0.309_017;
const S72: Real = 0.951_056_5;

pub fn chair(d: &mut Draw) -> Csg {
    let mut parts = Vec::new();
    let w = d.uniform("seat_width", 0.40, 0.60);
    let depth = d.uniform("seat_depth", 0.38, 0.55);
    let h = d.uniform("seat_height", 0.40, 0.50);
    let t = d.uniform("seat_thickness", 0.04, 0.08);
    let round = d.uniform("seat_rounding", 0.005, 0.02);
    parts.push(round_box(
        Point3::new(0.0, h - t / 2.0, 0.0),
        Vector3::new(depth / 2.0, t / 2.0, w / 2.0),
        round,
    ));
    let (hx, hz) = (depth / 2.0, w / 2.0);

    match d.choice(
        "base",
        &[("four_legs", 0.5), ("sled", 0.2), ("swivel", 0.3)],
    ) {
        "four_legs" => {
            let r = d.uniform("leg_radius", 0.02, 0.035);
            let square = d.flag("square_legs", 0.5);
            let inset = d.uniform("leg_inset", 0.0, 0.04) + r;
            let splay = d.uniform("leg_splay", 0.0, 0.04);
            let top = h - t / 2.0;
            let mut feet = Vec::new();
            for (sx, sz) in [(1.0, 1.0), (1.0, -1.0), (-1.0, 1.0), (-1.0, -1.0)] {
                let at = Point3::new(sx * (hx - inset), top, sz * (hz - inset));
                let foot = Point3::new(sx * (hx - inset + splay), 0.0, sz * (hz - inset + splay));
                feet.push(foot);
                if square && splay < 0.01 {
                    parts.push(round_box(
                        Point3::new(at.x, top / 2.0, at.z),
                        Vector3::new(r, top / 2.0, r),
                        0.005,
                    ));
                } else {
                    parts.push(cylinder(foot, at, r));
                }
            }
            if d.flag("stretchers", 0.4) {
                let y = d.uniform("stretcher_height", 0.10, 0.22);
                let sr = (r * 0.7).max(0.016);
                let lerp = |a: Point3, b: Point3| {
                    let f = y / top;
                    Point3::from(a.coords * (1.0 - f) + b.coords * f)
                };
                let at =
                    |sx: Real, sz: Real| Point3::new(sx * (hx - inset), top, sz * (hz - inset));
                let p = |i: usize, sx: Real, sz: Real| lerp(feet[i], at(sx, sz));
                let (fl, fr, bl, br) = (
                    p(0, 1.0, 1.0),
                    p(1, 1.0, -1.0),
                    p(2, -1.0, 1.0),
                    p(3, -1.0, -1.0),
                );
                parts.push(capsule(fl, bl, sr));
                parts.push(capsule(fr, br, sr));
                if d.flag("cross_stretcher", 0.5) {
                    parts.push(capsule(
                        Point3::from((fl.coords + bl.coords) / 2.0),
                        Point3::from((fr.coords + br.coords) / 2.0),
                        sr,
                    ));
                }
            }
        }
        "sled" => {
            let r = d.uniform("runner_radius", 0.016, 0.026);
            let inset = d.uniform("runner_inset", 0.0, 0.05) + r;
            let reach = d.uniform("runner_reach", 0.0, 0.08);
            for sz in [1.0, -1.0] {
                let z = sz * (hz - inset);
                let front_floor = Point3::new(hx + reach, r, z);
                let back_floor = Point3::new(-hx, r, z);
                let front_top = Point3::new(hx - inset, h - t / 2.0, z);
                let back_top = Point3::new(-hx + inset, h - t / 2.0, z);
                parts.push(capsule(front_floor, back_floor, r));
                parts.push(capsule(front_floor, front_top, r));
                parts.push(capsule(back_floor, back_top, r));
            }
        }
        _ => {
            let col_r = d.uniform("column_radius", 0.025, 0.04);
            let arm = d.uniform("star_radius", 0.22, 0.32);
            let hub_y = d.uniform("star_height", 0.07, 0.12);
            let wheels = d.flag("wheels", 0.6);
            parts.push(cylinder(
                Point3::new(0.0, hub_y - 0.02, 0.0),
                Point3::new(0.0, h - t / 2.0, 0.0),
                col_r,
            ));
            let (mut c, mut s) = (1.0 as Real, 0.0 as Real);
            for _ in 0..5 {
                let tip = Point3::new(arm * c, hub_y * 0.5, arm * s);
                parts.push(capsule(Point3::new(0.0, hub_y, 0.0), tip, 0.022));
                if wheels {
                    parts.push(ellipsoid(
                        Point3::new(tip.x, 0.03, tip.z),
                        Vector3::new(0.03, 0.03, 0.022),
                    ));
                    parts.push(capsule(tip, Point3::new(tip.x, 0.03, tip.z), 0.016));
                }
                (c, s) = (c * C72 - s * S72, s * C72 + c * S72);
            }
        }
    }

    // The back, hinged at the seat's rear edge and possibly reclined.
    let bh = d.uniform("back_height", 0.35, 0.55);
    let bt = d.uniform("back_thickness", 0.03, 0.06);
    let recline = rotation(2, d.uniform("back_recline", 0.0, 0.12));
    let pivot = Point3::new(-hx, h, 0.0);
    let bx = -hx + bt / 2.0;
    match d.choice(
        "back",
        &[
            ("solid", 0.5),
            ("vertical_slats", 0.25),
            ("horizontal_slats", 0.25),
        ],
    ) {
        "solid" => {
            let bw = w * d.uniform("back_width_fraction", 0.8, 1.0);
            parts.push(rotated_box(
                Point3::new(bx, h + bh / 2.0 - t / 2.0, 0.0),
                Vector3::new(bt / 2.0, bh / 2.0 + t / 2.0, bw / 2.0),
                0.015,
                recline,
                pivot,
            ));
        }
        style => {
            let post = d.uniform("post_width", 0.035, 0.05);
            let rail = d.uniform("top_rail_height", 0.04, 0.08);
            for sz in [1.0, -1.0] {
                parts.push(rotated_box(
                    Point3::new(bx, h + bh / 2.0 - t / 2.0, sz * (hz - post / 2.0)),
                    Vector3::new(bt / 2.0, bh / 2.0 + t / 2.0, post / 2.0),
                    0.008,
                    recline,
                    pivot,
                ));
            }
            parts.push(rotated_box(
                Point3::new(bx, h + bh - rail / 2.0, 0.0),
                Vector3::new(bt / 2.0, rail / 2.0, hz),
                0.008,
                recline,
                pivot,
            ));
            let inner = hz - post;
            if style == "vertical_slats" {
                let n = d.int("slats", 3, 6);
                let sw = d
                    .uniform("slat_width", 0.03, 0.05)
                    .min(2.0 * inner / (n as Real + 1.0));
                for i in 0..n {
                    let z = -inner + 2.0 * inner * (i as Real + 1.0) / (n as Real + 1.0);
                    parts.push(rotated_box(
                        Point3::new(bx, h + bh / 2.0, z),
                        Vector3::new(bt * 0.35, bh / 2.0, sw / 2.0),
                        0.005,
                        recline,
                        pivot,
                    ));
                }
            } else {
                let n = d.int("rails", 2, 4);
                let rh = d.uniform("rail_height", 0.035, 0.06);
                for i in 0..n {
                    let y = h + (bh - rail) * (i as Real + 0.6) / (n as Real + 0.5);
                    parts.push(rotated_box(
                        Point3::new(bx, y, 0.0),
                        Vector3::new(bt * 0.35, rh / 2.0, inner + post / 2.0),
                        0.005,
                        recline,
                        pivot,
                    ));
                }
            }
        }
    }

    if d.flag("arms", 0.35) {
        let ah = d.uniform("arm_height", 0.18, 0.26);
        let aw = d.uniform("arm_width", 0.04, 0.07);
        let reach = d.uniform("arm_reach", 0.7, 0.95);
        for sz in [1.0, -1.0] {
            let z = sz * (hz - aw / 2.0);
            let front = -hx + 2.0 * hx * reach;
            parts.push(round_box(
                Point3::new((front - hx) / 2.0, h + ah, z),
                Vector3::new((front + hx) / 2.0, 0.02, aw / 2.0),
                0.012,
            ));
            parts.push(round_box(
                Point3::new(front - 0.03, h + ah / 2.0, z),
                Vector3::new(0.022, ah / 2.0, aw / 2.0 * 0.8),
                0.008,
            ));
        }
    }
    Csg::Union { k: 0.01, parts }
}
