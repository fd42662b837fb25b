//! The input frame of `ggl reconstruct` (`--frame`) on a scan whose half has been cut away.

use ggl_core::math::{Point3, Real, Vector3};
use ggl_core::rng::seeded;
use ggl_core::sampling::sample_surface;
use ggl_core::synth::{Category, ShapeKey, Split, SynthConfig, synthesize};
use ggl_model::reconstruct::{InputFrame, WORLD_PARTIAL_RADIUS, input_frame};

/// Surface points of a test shape (in its unit-sphere frame), and the half of them on the
/// negative side of the plane through the centre with normal `n`.
fn halves(category: Category, n: Vector3) -> (Vec<Point3>, Vec<Point3>) {
    let key = ShapeKey {
        category,
        split: Split::Test,
        seed: 0,
        index: 0,
    };
    let mesh = synthesize(&key, &SynthConfig { resolution: 64 })
        .unwrap()
        .mesh;
    let full = sample_surface(&mesh, 6000, &mut seeded(3)).unwrap().points;
    let half = full
        .iter()
        .copied()
        .filter(|p| n.dot(&p.coords) <= 0.0)
        .collect();
    (full, half)
}

/// The largest coordinate of `points` in `frame`: the box `[-1, 1]^3` holds them when <= 1.
fn reach(points: &[Point3], frame: &ggl_core::Normalization) -> Real {
    points
        .iter()
        .map(|p| frame.normalize_point(p).coords.abs().max())
        .fold(0.0, Real::max)
}

const AXES: [[Real; 3]; 6] = [
    [1.0, 0.0, 0.0],
    [-1.0, 0.0, 0.0],
    [0.0, 1.0, 0.0],
    [0.0, -1.0, 0.0],
    [0.0, 0.0, 1.0],
    [0.0, 0.0, -1.0],
];

#[test]
fn a_half_scan_in_its_object_frame_keeps_its_origin_and_its_completion_fits_the_box() {
    for category in Category::ALL {
        for a in AXES {
            let (full, half) = halves(category, Vector3::from(a));
            let f = input_frame(&half, InputFrame::Auto, true).unwrap();
            assert_eq!(
                f.center,
                Vector3::zeros(),
                "{category:?} cut along {a:?}: the scan's own origin is the object's centre"
            );
            assert_eq!(f, input_frame(&half, InputFrame::Object, true).unwrap());
            let r = reach(&full, &f);
            println!("object {category:?} {a:?}: whole shape reaches {r:.3}");
            // 1% over: the scan's farthest sample and the shape's differ by the sampling.
            assert!(r <= 1.01, "{category:?} {a:?}: the whole shape reaches {r}");
        }
    }
}

/// The smallest fraction of the whole shape's span, along an axis other than the cut's,
/// that the half keeps.
fn kept_span(full: &[Point3], half: &[Point3], cut: usize) -> Real {
    let span = |p: &[Point3], a: usize| {
        let (lo, hi) = p.iter().fold((Real::MAX, Real::MIN), |(lo, hi), q| {
            (lo.min(q[a]), hi.max(q[a]))
        });
        hi - lo
    };
    (0..3)
        .filter(|&a| a != cut)
        .map(|a| span(half, a) / span(full, a))
        .fold(Real::MAX, Real::min)
}

#[test]
fn a_half_scan_in_a_world_frame_is_centred_with_room_for_its_completion() {
    let offset = Vector3::new(4.0, -3.0, 2.5);
    let mut fitted = 0;
    let to_world = |p: &Point3| Point3::from(p.coords * 2.0 + offset);
    for category in Category::ALL {
        for a in AXES {
            let (full, half) = halves(category, Vector3::from(a));
            let (full, half): (Vec<_>, Vec<_>) = (
                full.iter().map(to_world).collect(),
                half.iter().map(to_world).collect(),
            );
            let f = input_frame(&half, InputFrame::Auto, true).unwrap();
            assert_eq!(f, input_frame(&half, InputFrame::World, true).unwrap());
            assert!(
                (f.center - offset).norm() < 2.0,
                "centred on the cloud ({:?}), not on the world's origin",
                f.center
            );
            let kept = half
                .iter()
                .map(|p| f.normalize_point(p).coords.norm())
                .fold(0.0, Real::max);
            assert!(
                (kept - WORLD_PARTIAL_RADIUS).abs() < 1e-5,
                "scaled to {kept}"
            );
            let r = reach(&full, &f);
            let cut = a.iter().position(|v| *v != 0.0).unwrap();
            let shown = kept_span(&full, &half, cut);
            println!("world {category:?} {a:?}: shows {shown:.2} of the span, reaches {r:.3}");
            // Where the scan shows at least half of the object's span across the cut, the
            // completion fits the box (an airplane's tail half without its wings does not).
            if shown >= 0.5 {
                assert!(r <= 1.0, "{category:?} {a:?}: the whole shape reaches {r}");
                fitted += 1;
            }
            // The complete cloud in the same world frame fills the unit sphere.
            let whole = input_frame(&full, InputFrame::Auto, false).unwrap();
            let filled = full
                .iter()
                .map(|p| whole.normalize_point(p).coords.norm())
                .fold(0.0, Real::max);
            assert!(
                (filled - 1.0).abs() < 1e-5,
                "complete cloud scaled to {filled}"
            );
        }
    }
    assert_eq!(fitted, 22, "cuts that show half the span");
}
