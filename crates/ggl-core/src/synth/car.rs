//! Cars: sedans, hatchbacks, vans and pickups: a body, a cabin, four wheels and bumpers.
//! Front towards +x, width along z.

use crate::math::{Point3, Vector3};
use crate::synth::csg::{Csg, Primitive, Torus};
use crate::synth::draw::Draw;
use crate::synth::parts::{capsule, cylinder, round_box};

pub fn car(d: &mut Draw) -> Csg {
    let mut parts = Vec::new();
    let kind = d.choice(
        "type",
        &[
            ("sedan", 0.3),
            ("hatchback", 0.25),
            ("van", 0.2),
            ("pickup", 0.25),
        ],
    );
    let len = d.uniform("length", 1.4, 2.0);
    let w = d.uniform("width", 0.6, 0.8);
    let clearance = d.uniform("clearance", 0.08, 0.14);
    let bh = if kind == "van" {
        d.uniform("body_height", 0.3, 0.4)
    } else {
        d.uniform("body_height", 0.2, 0.3)
    };
    let round = d.uniform("body_rounding", 0.03, 0.07);
    let (hx, hz) = (len / 2.0, w / 2.0);
    let body_y = clearance + bh / 2.0;
    let body = round_box(
        Point3::new(0.0, body_y, 0.0),
        Vector3::new(hx, bh / 2.0, hz),
        round,
    );
    let top = clearance + bh;

    // The cabin: where it sits and how long and tall it is depends on the type.
    let ch = d.uniform("cabin_height", 0.18, 0.28) * if kind == "van" { 1.3 } else { 1.0 };
    let cw = hz * d.uniform("cabin_width_fraction", 0.82, 0.95);
    let (front, back) = match kind {
        "sedan" => {
            let l = d.uniform("cabin_length", 0.42, 0.55) * len;
            let c = d.uniform("cabin_offset", -0.1, 0.05) * len;
            (c + l / 2.0, c - l / 2.0)
        }
        "hatchback" => (d.uniform("cabin_front", 0.05, 0.2) * len, -hx + 0.04),
        "van" => (d.uniform("cabin_front", 0.3, 0.4) * len, -hx + 0.02),
        _ => {
            let l = d.uniform("cabin_length", 0.22, 0.3) * len;
            let f = d.uniform("cabin_front", 0.12, 0.25) * len;
            (f, f - l)
        }
    };
    let cabin_round = d.uniform("cabin_rounding", 0.04, 0.08).min(ch * 0.45);
    parts.push(round_box(
        Point3::new((front + back) / 2.0, top + ch / 2.0 - 0.02, 0.0),
        Vector3::new((front - back) / 2.0, ch / 2.0 + 0.02, cw),
        cabin_round,
    ));
    if kind == "pickup" {
        // An open bed behind the cabin: cut a box out of the body's rear top.
        let wall = d.uniform("bed_wall", 0.03, 0.045);
        let depth = bh * d.uniform("bed_depth", 0.4, 0.65);
        let bed_front = back - 0.03;
        let cut = round_box(
            Point3::new(
                (bed_front + (-hx + wall)) / 2.0,
                top - depth / 2.0 + 0.05,
                0.0,
            ),
            Vector3::new(
                (bed_front - (-hx + wall)) / 2.0,
                depth / 2.0 + 0.05,
                hz - wall,
            ),
            0.01,
        );
        parts.push(Csg::Subtract(Box::new(body), Box::new(cut)));
    } else {
        parts.push(body);
    }

    let wr = d.uniform("wheel_radius", 0.13, 0.19).max(clearance * 1.2);
    let ww = d.uniform("wheel_width", 0.08, 0.12);
    let overhang = d.uniform("overhang", 0.16, 0.26) * len;
    let tyre = d.flag("torus_tyres", 0.5);
    for sx in [1.0, -1.0] {
        for sz in [1.0, -1.0] {
            let x = sx * (hx - overhang);
            let z = sz * (hz - ww / 2.0 + 0.01);
            if tyre {
                parts.push(Csg::Part(Primitive::Torus(Torus {
                    center: Point3::new(x, wr, z),
                    axis: 2,
                    major: wr - ww * 0.4,
                    minor: ww * 0.45,
                })));
                parts.push(cylinder(
                    Point3::new(x, wr, z - ww * 0.3),
                    Point3::new(x, wr, z + ww * 0.3),
                    wr - ww * 0.4,
                ));
            } else {
                parts.push(cylinder(
                    Point3::new(x, wr, z - ww / 2.0),
                    Point3::new(x, wr, z + ww / 2.0),
                    wr,
                ));
            }
        }
    }
    if d.flag("bumpers", 0.7) {
        let br = d.uniform("bumper_radius", 0.025, 0.045);
        let y = clearance + d.uniform("bumper_height", 0.03, 0.08);
        for sx in [1.0, -1.0] {
            let x = sx * (hx - br * 0.3);
            parts.push(capsule(
                Point3::new(x, y, -hz * 0.92),
                Point3::new(x, y, hz * 0.92),
                br,
            ));
        }
    }
    Csg::Union { k: 0.01, parts }
}
