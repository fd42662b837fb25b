//! Airplanes: a fuselage, straight, swept or delta wings (low, mid or high), optional engines
//! under the wings, and a conventional (cross) or T tail. Nose towards +x, span along z.

use crate::math::{Point3, Real, Vector3};
use crate::synth::csg::Csg;
use crate::synth::draw::Draw;
use crate::synth::parts::{
    capsule, cylinder, ellipsoid, horizontal_slab, round_box, vertical_slab,
};

/// A trapezoid wing half in x-z: root chord at z = 0 from `le` back, tip at `span`.
fn wing_half(
    le: Real,
    root: Real,
    tip: Real,
    sweep: Real,
    span: Real,
    side: Real,
) -> Vec<[Real; 2]> {
    vec![
        [le, 0.0],
        [le - sweep, side * span],
        [le - sweep - tip, side * span],
        [le - root, 0.0],
    ]
}

pub fn airplane(d: &mut Draw) -> Csg {
    let mut parts = Vec::new();
    let len = d.uniform("fuselage_length", 1.2, 1.8);
    let r = d.uniform("fuselage_radius", 0.06, 0.11);
    let (nose, tail) = (len / 2.0, -len / 2.0);
    parts.push(capsule(
        Point3::new(nose - r, 0.0, 0.0),
        Point3::new(tail + r * 2.0, 0.0, 0.0),
        r,
    ));
    // A tapering tail cone that lifts towards the fin.
    let cone = d.uniform("tail_cone", 0.15, 0.3) * len;
    parts.push(capsule(
        Point3::new(tail + cone, 0.0, 0.0),
        Point3::new(tail, r * 0.5, 0.0),
        r * 0.55,
    ));

    let kind = d.choice(
        "wings",
        &[("straight", 0.35), ("swept", 0.4), ("delta", 0.25)],
    );
    let (span, root, tip, sweep) = match kind {
        "straight" => (
            d.uniform("half_span", 0.5, 0.8),
            d.uniform("root_chord", 0.18, 0.3),
            d.uniform("tip_chord", 0.1, 0.18),
            d.uniform("sweep", 0.0, 0.06),
        ),
        "swept" => (
            d.uniform("half_span", 0.5, 0.85),
            d.uniform("root_chord", 0.22, 0.35),
            d.uniform("tip_chord", 0.07, 0.14),
            d.uniform("sweep", 0.18, 0.38),
        ),
        _ => {
            let root = d.uniform("root_chord", 0.5, 0.8);
            (
                d.uniform("half_span", 0.35, 0.6),
                root,
                d.uniform("tip_chord", 0.05, 0.1),
                root * d.uniform("sweep_fraction", 0.75, 0.9),
            )
        }
    };
    let wt = d.uniform("wing_thickness", 0.04, 0.06) / 2.0;
    let le = d.uniform("wing_position", -0.1, 0.15) * len + root / 2.0;
    let wy = r * d.uniform("wing_height", -0.6, 0.6);
    for side in [1.0, -1.0] {
        parts.push(horizontal_slab(
            wing_half(le, root, tip, sweep, span, side),
            wy,
            wt,
        ));
    }
    if kind != "delta" && d.flag("engines", 0.55) {
        let per_wing = d.int("engines_per_wing", 1, 2);
        let er = d.uniform("engine_radius", 0.035, 0.055);
        let el = d.uniform("engine_length", 0.16, 0.28);
        for side in [1.0, -1.0] {
            for k in 0..per_wing {
                let f = if per_wing == 1 {
                    0.35
                } else {
                    0.3 + 0.33 * k as Real
                };
                let z = side * span * f;
                let x_le = le - sweep * f;
                let y = wy - wt - er * 1.1;
                let front = x_le + el * 0.35;
                parts.push(cylinder(
                    Point3::new(front, y, z),
                    Point3::new(front - el, y, z),
                    er,
                ));
                // Pylon joining engine and wing.
                parts.push(round_box(
                    Point3::new(front - el * 0.5, (y + wy) / 2.0, z),
                    Vector3::new(el * 0.3, (wy - y) / 2.0, 0.012),
                    0.004,
                ));
            }
        }
    }

    // Tail: a vertical fin and a horizontal stabiliser at the fuselage or on top of the fin.
    let fin_h = d.uniform("fin_height", 0.15, 0.3);
    let fin_root = d.uniform("fin_root_chord", 0.15, 0.26);
    let fin_tip = d.uniform("fin_tip_chord", 0.06, 0.12);
    let fin_sweep = d.uniform("fin_sweep", 0.04, 0.16);
    let ft = d.uniform("tail_thickness", 0.036, 0.046) / 2.0;
    let x0 = tail + fin_root + 0.02;
    parts.push(vertical_slab(
        vec![
            [x0, 0.0],
            [x0 - fin_sweep, fin_h + r * 0.5],
            [x0 - fin_sweep - fin_tip, fin_h + r * 0.5],
            [x0 - fin_root, 0.0],
        ],
        0.0,
        ft,
    ));
    let t_tail = d.choice("tail", &[("cross", 0.65), ("t", 0.35)]) == "t";
    let st_span = d.uniform("stabilizer_half_span", 0.18, 0.34);
    let st_root = d.uniform("stabilizer_root_chord", 0.12, 0.2);
    let st_tip = d.uniform("stabilizer_tip_chord", 0.06, 0.1);
    let (st_y, st_le, st_root) = if t_tail {
        (
            fin_h + r * 0.5 - ft,
            x0 - fin_sweep + 0.01,
            st_root.min(fin_tip + 0.02),
        )
    } else {
        (r * 0.3, x0, st_root)
    };
    for side in [1.0, -1.0] {
        parts.push(horizontal_slab(
            wing_half(
                st_le,
                st_root,
                st_tip.min(st_root),
                st_root * 0.5,
                st_span,
                side,
            ),
            st_y,
            ft,
        ));
    }
    if d.flag("cockpit_bulge", 0.4) {
        parts.push(ellipsoid(
            Point3::new(nose - len * 0.12, r * 0.45, 0.0),
            Vector3::new(len * 0.1, r * 0.7, r * 0.7),
        ));
    }
    Csg::Union { k: 0.012, parts }
}
