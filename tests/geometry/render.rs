use ggl_core::PointCloud;
use ggl_core::render::{Drawable, Panel, RenderConfig, render_panels};
use ggl_core::synth::{Category, ShapeKey, Split, SynthConfig, synthesize};

#[test]
fn panels_have_the_asked_size_and_show_something() {
    let key = ShapeKey {
        category: Category::Airplane,
        split: Split::Val,
        seed: 0,
        index: 0,
    };
    let mesh = synthesize(&key, &SynthConfig { resolution: 64 })
        .unwrap()
        .mesh;
    let cloud = PointCloud::new(mesh.vertices.clone(), None).unwrap();
    let panels = vec![
        Panel {
            label: "mesh".into(),
            items: vec![Drawable::Mesh(&mesh, [150, 170, 210])],
        },
        Panel {
            label: "points".into(),
            items: vec![Drawable::Points(&cloud, [230, 120, 40])],
        },
    ];
    let config = RenderConfig {
        size: 128,
        views: 3,
        ..Default::default()
    };
    let img = render_panels(&panels, &config);
    assert_eq!(img.width, 2 * 128);
    let label_h = img.height - 3 * 128;
    assert!(label_h > 0 && label_h < 40);
    // Each view shows the shape: a good share of its pixels are not background.
    for c in 0..2 {
        for r in 0..3 {
            let mut n = 0;
            for y in 0..128 {
                for x in 0..128 {
                    n += (img.pixels[(label_h + r * 128 + y) * img.width + c * 128 + x]
                        != [255, 255, 255]) as usize;
                }
            }
            assert!(n > 300, "panel {c} view {r}: {n} pixels drawn");
        }
    }
    // Labels are drawn in the strip above.
    let strip = img.pixels[..label_h * img.width]
        .iter()
        .filter(|&&p| p != [255, 255, 255])
        .count();
    assert!(strip > 20);
}
