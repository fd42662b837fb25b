use std::collections::BTreeSet;

use ggl_core::synth::{Category, ShapeKey, Split, SynthConfig, build, synthesize};

fn key(category: Category, split: Split, index: usize) -> ShapeKey {
    ShapeKey {
        category,
        split,
        seed: 0,
        index,
    }
}

#[test]
fn every_shape_is_one_closed_piece_in_the_unit_sphere() {
    // 50 shapes per category at a test resolution (the default is 256).
    let config = SynthConfig { resolution: 128 };
    for category in Category::ALL {
        for index in 0..50 {
            let k = key(category, Split::Train, index);
            let s = synthesize(&k, &config).unwrap();
            let r = s.mesh.edge_report();
            assert!(r.is_closed(), "{}: {r:?}", k.id());
            // Mesh tools weld vertices by position on load; that must change nothing.
            let welded = s.mesh.welded();
            assert_eq!(welded.vertices.len(), s.mesh.vertices.len(), "{}", k.id());
            let max = s
                .mesh
                .vertices
                .iter()
                .map(|v| v.coords.norm())
                .fold(0.0, f32::max);
            assert!((max - 1.0).abs() < 1e-5, "{}: max norm {max}", k.id());
            // Thin parts (legs, slats, wings) survive: no piece breaks off or vanishes.
            assert_eq!(s.mesh.connected_components(), 1, "{}", k.id());
        }
    }
}

#[test]
fn categories_vary_as_furniture_and_vehicles_do() {
    let seen = |category: Category, name: &str| -> BTreeSet<String> {
        (0..60)
            .map(|i| {
                build(&key(category, Split::Train, i)).1[name]
                    .as_str()
                    .unwrap()
                    .to_string()
            })
            .collect()
    };
    let want = |s: &[&str]| s.iter().map(|x| x.to_string()).collect::<BTreeSet<_>>();
    assert_eq!(
        seen(Category::Chair, "base"),
        want(&["four_legs", "sled", "swivel"])
    );
    assert_eq!(
        seen(Category::Chair, "back"),
        want(&["solid", "vertical_slats", "horizontal_slats"])
    );
    assert_eq!(
        seen(Category::Table, "top"),
        want(&["rectangular", "round", "oval"])
    );
    assert_eq!(
        seen(Category::Table, "base"),
        want(&["four_legs", "pedestal", "trestle"])
    );
    assert_eq!(
        seen(Category::Airplane, "wings"),
        want(&["straight", "swept", "delta"])
    );
    assert_eq!(seen(Category::Airplane, "tail"), want(&["cross", "t"]));
    assert_eq!(
        seen(Category::Car, "type"),
        want(&["sedan", "hatchback", "van", "pickup"])
    );
    let arms = (0..60)
        .filter(|&i| build(&key(Category::Chair, Split::Train, i)).1["arms"] == true)
        .count();
    assert!(arms > 5 && arms < 55, "{arms} of 60 chairs have arms");
}

#[test]
fn same_key_same_shape_and_splits_never_share_one() {
    let config = SynthConfig { resolution: 64 };
    let a = synthesize(&key(Category::Car, Split::Test, 3), &config).unwrap();
    let b = synthesize(&key(Category::Car, Split::Test, 3), &config).unwrap();
    assert_eq!(a.mesh, b.mesh);
    assert_eq!(a.params, b.params);
    let mut params = BTreeSet::new();
    for split in [Split::Train, Split::Val, Split::Test] {
        for i in 0..30 {
            let p = build(&key(Category::Chair, split, i)).1;
            assert!(
                params.insert(p.to_string()),
                "a shape repeats across splits or indices"
            );
        }
    }
}

#[test]
fn a_full_resolution_shape_meshes_in_seconds() {
    // The default resolution: thin parts and closedness hold there too.
    for category in Category::ALL {
        let s = synthesize(&key(category, Split::Val, 0), &SynthConfig::default()).unwrap();
        assert!(s.mesh.edge_report().is_closed());
        assert_eq!(s.mesh.connected_components(), 1, "{category}");
        assert!(s.stats.evaluated_fraction() < 0.2);
    }
}

#[test]
fn shapes_with_grid_points_on_their_surface_stay_watertight_when_welded() {
    // `ggl data synth --category all --count 3 --seed 11` once wrote this car with two
    // vertices at one position, where its field is exactly zero at a grid point.
    let k = ShapeKey {
        category: Category::Car,
        split: Split::Train,
        seed: 11,
        index: 2,
    };
    let s = synthesize(&k, &SynthConfig::default()).unwrap();
    let welded = s.mesh.welded();
    assert_eq!(welded.vertices.len(), s.mesh.vertices.len());
    assert!(
        welded.edge_report().is_closed(),
        "{:?}",
        welded.edge_report()
    );
}
