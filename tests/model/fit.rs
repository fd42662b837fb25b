//! The per-shape IGR fit (`ggl_model::fit`): the network's exact spatial gradient, the
//! eikonal loss's gradient in the weights, and a fit of a sphere.

use burn::tensor::{Tensor, TensorData};
use ggl_core::PointCloud;
use ggl_core::math::Point3;
use ggl_core::sampling::sample_surface;
use ggl_model::device::{autodiff_device, default_device};
use ggl_model::fit::{
    FitNormals, IgrFitConfig, SdfNet, SdfNetConfig, fit_igr, mesh_net, reconstruct_igr,
};

/// A small network with softer kinks than IGR's (beta 10), so that difference quotients are
/// derivatives.
fn small() -> SdfNetConfig {
    SdfNetConfig {
        layers: 3,
        width: 16,
        skip: 1,
        beta: 10.0,
        radius: 0.5,
        seed: 4,
    }
}

fn points(n: usize) -> Vec<f32> {
    (0..3 * n)
        .map(|i| ((i as f32) * 0.61).sin() * 0.8)
        .collect()
}

fn tensor(v: &[f32]) -> Tensor<2> {
    Tensor::from_data(
        TensorData::new(v.to_vec(), [v.len() / 3, 3]),
        &autodiff_device(),
    )
}

fn vals<const D: usize>(t: Tensor<D>) -> Vec<f32> {
    t.into_data().try_to_vec::<f32>().unwrap()
}

/// A fit of 150 steps of 512 points with a network of 2 layers of 32: seconds, for tests.
fn small_fit() -> IgrFitConfig {
    IgrFitConfig {
        net: SdfNetConfig {
            layers: 2,
            width: 32,
            skip: 0,
            ..Default::default()
        },
        steps: 150,
        points: 512,
        ..Default::default()
    }
}

#[test]
fn the_networks_gradient_matches_central_differences() {
    let net = SdfNet::new(&small(), &autodiff_device()).unwrap();
    let x = points(12);
    let (f, grad) = net.forward_with_gradient(tensor(&x));
    assert_eq!(vals(f.clone()), vals(net.forward(tensor(&x))));
    let grad = vals(grad);
    let h = 1e-3;
    let mut worst: f32 = 0.0;
    for i in 0..12 {
        for a in 0..3 {
            let (mut p, mut m) = (x.clone(), x.clone());
            p[3 * i + a] += h;
            m[3 * i + a] -= h;
            let fd =
                (vals(net.forward(tensor(&p)))[i] - vals(net.forward(tensor(&m)))[i]) / (2.0 * h);
            worst = worst.max((fd - grad[3 * i + a]).abs());
        }
    }
    assert!(worst < 2e-3, "largest difference {worst}");
}

#[test]
fn the_eikonal_losss_gradient_in_the_weights_matches_central_differences() {
    let net = SdfNet::new(&small(), &autodiff_device()).unwrap();
    let x = points(24);
    let loss = |net: &SdfNet| {
        let (f, g) = net.forward_with_gradient(tensor(&x));
        let norm = g.powi_scalar(2).sum_dim(1).sqrt().squeeze_dim::<1>(1);
        norm.sub_scalar(1.0).powi_scalar(2).mean() + f.abs().mean()
    };
    let grads = loss(&net).backward();
    let mut checked = 0;
    for layer in 0..net.layer_count() {
        let g = vals(
            net.weight(layer)
                .grad(&grads)
                .expect("a gradient for every layer"),
        );
        let h = 1e-2;
        for k in [0, g.len() / 2, g.len() - 1] {
            let up = loss(&net.nudged(layer, k, h)).into_scalar::<f32>();
            let down = loss(&net.nudged(layer, k, -h)).into_scalar::<f32>();
            let fd = (up - down) / (2.0 * h);
            let tol = 2e-3 + 0.03 * fd.abs();
            assert!(
                (fd - g[k]).abs() < tol,
                "layer {layer} entry {k}: autodiff {} against {fd}",
                g[k]
            );
            checked += 1;
        }
    }
    assert_eq!(checked, 3 * 4);
}

#[test]
fn the_initial_network_is_close_to_the_sphere_and_a_fit_finds_another() {
    let net = SdfNet::new(&SdfNetConfig::default(), &default_device()).unwrap();
    let probe: Vec<Point3> = (0..50)
        .map(|i| {
            let t = i as f32 * 0.4;
            Point3::new(t.sin(), t.cos(), (2.0 * t).sin()) * 0.3
        })
        .collect();
    for (p, f) in probe.iter().zip(net.evaluate(&probe, &default_device())) {
        let d = p.coords.norm() - 0.5;
        assert!((f - d).abs() < 0.1, "f {f} at distance {d}");
    }
    // A sphere of radius 0.8 off the origin: the fit moves the zero set onto it.
    let field = |q: &[Point3]| -> Vec<f32> {
        q.iter()
            .map(|p| (p.coords - nalgebra::Vector3::new(0.1, 0.0, 0.0)).norm() - 0.8)
            .collect()
    };
    let (shifted, _) = ggl_core::marching_cubes::extract_dense(
        &ggl_core::marching_cubes::GridSpec::cube(48),
        &field,
    )
    .unwrap();
    let cloud = sample_surface(&shifted, 2000, &mut ggl_core::rng::seeded(1)).unwrap();
    let cloud = PointCloud::new(cloud.points, None).unwrap();
    let cfg = small_fit();
    let (net, report) = fit_igr(&cloud, &cfg, &autodiff_device(), &mut |_, _| {}).unwrap();
    let first = report.trace.first().unwrap().1;
    let last = report.trace.last().unwrap().1;
    assert!(last < 0.3 * first, "loss {first} -> {last}");
    let on = net.evaluate(&cloud.points, &default_device());
    let mean = on.iter().map(|f| f.abs()).sum::<f32>() / on.len() as f32;
    assert!(mean < 0.02, "mean |f| on the points {mean}");
    let mesh = mesh_net(&net, 32).unwrap();
    assert!(mesh.welded().edge_report().is_closed());
    // Same seed, same mesh; and end to end in the cloud's own frame and scale.
    let again = mesh_net(
        &fit_igr(&cloud, &cfg, &autodiff_device(), &mut |_, _| {})
            .unwrap()
            .0,
        32,
    );
    assert_eq!(again.unwrap().vertices, mesh.vertices);
    let far = PointCloud::new(
        cloud
            .points
            .iter()
            .map(|p| p * 5.0 + nalgebra::Vector3::new(10.0, 0.0, 0.0))
            .collect(),
        None,
    )
    .unwrap();
    let (big, _) = reconstruct_igr(&far, &cfg, 32, &mut |_, _| {}).unwrap();
    let cx = big.vertices.iter().map(|v| v.x).sum::<f32>() / big.vertices.len() as f32;
    assert!((cx - 10.5).abs() < 0.5, "mean x {cx}");
}

/// DiffCD's pieces on a field whose answers are known, the distance to a sphere of radius 0.5:
/// one Newton step lands on it, and a surface point with its nearest scan point 0.1 inside
/// along the normal gets weight -1 (the surrogate's descent raises f there: the surface
/// shrinks towards the scan), one with the scan point off to the side gets less.
#[test]
fn diffcds_newton_step_and_weights_on_a_sphere() {
    use ggl_model::fit::diffcd::{newton_step, surface_to_scan_weights};
    let x = [Point3::new(0.9, 0.0, 0.0), Point3::new(0.0, -0.2, 0.0)];
    let f: Vec<f32> = x.iter().map(|p| p.coords.norm() - 0.5).collect();
    let grad: Vec<f32> = x
        .iter()
        .flat_map(|p| {
            let n = p.coords.normalize();
            [n.x, n.y, n.z]
        })
        .collect();
    let y = newton_step(&x, &f, &grad);
    assert!(
        (y[0] - Point3::new(0.5, 0.0, 0.0)).norm() < 1e-6,
        "{:?}",
        y[0]
    );
    assert!(
        (y[1] - Point3::new(0.0, -0.5, 0.0)).norm() < 1e-6,
        "{:?}",
        y[1]
    );
    let scan = vec![Point3::new(0.4, 0.0, 0.0), Point3::new(0.1, -0.5, 0.0)];
    let index = ggl_core::metrics::NearestNeighbors::new(&scan).unwrap();
    let g_y = [1.0, 0.0, 0.0, 0.0, -1.0, 0.0];
    let (c, distance) = surface_to_scan_weights(&y, &[0.0, 0.0], &g_y, 0.02, &scan, &index);
    assert!((c[0] + 1.0).abs() < 1e-5, "weight {}", c[0]);
    assert!(
        c[1].abs() < 1e-5,
        "a tangential offset does not move the surface: {}",
        c[1]
    );
    assert!((distance - 0.1).abs() < 1e-5, "mean distance {distance}");
}

/// Points on the upper half of a sphere only: IGR's loss holds the zero set to the points but
/// not away from them, so a fit started from the whole sphere keeps its lower half, far from
/// every point; DiffCD's surface-to-scan term pulls it up towards the points. Its distance
/// falls during the fit, and its mesh lies nearer the points than IGR's.
#[test]
fn diffcd_keeps_the_surface_nearer_the_points_than_igr() {
    let field = |q: &[Point3]| -> Vec<f32> { q.iter().map(|p| p.coords.norm() - 0.5).collect() };
    let (sphere, _) = ggl_core::marching_cubes::extract_dense(
        &ggl_core::marching_cubes::GridSpec::cube(48),
        &field,
    )
    .unwrap();
    let cloud = sample_surface(&sphere, 4000, &mut ggl_core::rng::seeded(2)).unwrap();
    let upper: Vec<Point3> = cloud.points.into_iter().filter(|p| p.z > 0.0).collect();
    let cloud = PointCloud::new(upper, None).unwrap();
    // Both on the bare points: the comparison is of the losses, not of the normals.
    let igr = IgrFitConfig {
        uniform_fraction: 0.5,
        normals: FitNormals::Input,
        ..small_fit()
    };
    let diffcd = IgrFitConfig {
        surface_to_scan: 1.0,
        ..igr.clone()
    };
    let index = ggl_core::metrics::NearestNeighbors::new(&cloud.points).unwrap();
    let mesh_to_points = |cfg: &IgrFitConfig| {
        let (net, report) = fit_igr(&cloud, cfg, &autodiff_device(), &mut |_, _| {}).unwrap();
        let mesh = mesh_net(&net, 48).unwrap();
        let d = index.nearest(&mesh.vertices);
        let mean = d.iter().map(|&(_, d)| d).sum::<f32>() / d.len() as f32;
        (mean, report)
    };
    let (igr_d, igr_report) = mesh_to_points(&igr);
    let (diffcd_d, report) = mesh_to_points(&diffcd);
    assert!(igr_report.surface_to_scan.is_empty());
    let (first, last) = (
        report.surface_to_scan[0],
        *report.surface_to_scan.last().unwrap(),
    );
    eprintln!(
        "mesh to points: IGR {igr_d:.4}, DiffCD {diffcd_d:.4}; DiffCD's term {first:.4} -> {last:.4}"
    );
    assert!(
        last < 0.5 * first,
        "the surface-to-scan distance {first} -> {last}"
    );
    assert!(
        diffcd_d < 0.8 * igr_d,
        "DiffCD {diffcd_d} against IGR {igr_d}"
    );
}

/// The points of a sphere of radius 0.6, with their outward normals.
fn sphere_cloud(n: usize, seed: u64) -> PointCloud {
    let field = |q: &[Point3]| -> Vec<f32> { q.iter().map(|p| p.coords.norm() - 0.6).collect() };
    let (sphere, _) = ggl_core::marching_cubes::extract_dense(
        &ggl_core::marching_cubes::GridSpec::cube(40),
        &field,
    )
    .unwrap();
    let cloud = sample_surface(&sphere, n, &mut ggl_core::rng::seeded(seed)).unwrap();
    let normals = cloud.points.iter().map(|p| p.coords.normalize()).collect();
    PointCloud::new(cloud.points, Some(normals)).unwrap()
}

/// Where the normal term's normals come from: estimated for a bare cloud by default (and then
/// oriented outward, so that the fitted gradient at the points points out of the sphere), the
/// cloud's own when it has them, none when they are off or, for `Input`, absent.
#[test]
fn igr_estimates_normals_for_a_bare_cloud_and_uses_the_clouds_own() {
    let with = sphere_cloud(1500, 3);
    let bare = PointCloud::new(with.points.clone(), None).unwrap();
    let cfg = IgrFitConfig {
        steps: 60,
        ..small_fit()
    };
    let fit = |cloud: &PointCloud, normals: FitNormals| {
        let cfg = IgrFitConfig {
            normals,
            ..cfg.clone()
        };
        fit_igr(cloud, &cfg, &autodiff_device(), &mut |_, _| {}).unwrap()
    };
    assert_eq!(fit(&bare, FitNormals::Estimate).1.normals, "estimated");
    assert_eq!(fit(&with, FitNormals::Estimate).1.normals, "input");
    assert_eq!(fit(&with, FitNormals::Input).1.normals, "input");
    assert_eq!(fit(&bare, FitNormals::Input).1.normals, "none");
    assert_eq!(fit(&with, FitNormals::Off).1.normals, "none");
    // The estimated normals are oriented as the true ones: the fit on them ends near the fit
    // on the true normals, far from the fit on the true normals turned inward.
    let inward = PointCloud::new(
        with.points.clone(),
        Some(with.normals.as_ref().unwrap().iter().map(|n| -n).collect()),
    )
    .unwrap();
    let last = |cloud: &PointCloud, normals| fit(cloud, normals).1.trace.last().unwrap().1;
    let (estimated, truth, flipped) = (
        last(&bare, FitNormals::Estimate),
        last(&with, FitNormals::Input),
        last(&inward, FitNormals::Input),
    );
    eprintln!("final loss: estimated normals {estimated}, true {truth}, true inward {flipped}");
    assert!(
        (estimated - truth).abs() < 0.2 * (flipped - truth),
        "estimated {estimated}, true {truth}, inward {flipped}"
    );
}

/// A step's points split over threads give the step of one thread, to rounding: the same
/// losses along the fit and the same field at the end.
#[test]
fn an_igr_fit_on_two_threads_matches_the_fit_on_one() {
    let cloud = PointCloud::new(sphere_cloud(1200, 5).points, None).unwrap();
    let run = |shards: usize| {
        let cfg = IgrFitConfig {
            steps: 40,
            shards,
            surface_to_scan: 1.0,
            mu: 0.1,
            ..small_fit()
        };
        fit_igr(&cloud, &cfg, &autodiff_device(), &mut |_, _| {}).unwrap()
    };
    let ((one, r1), (two, r2)) = (run(1), run(2));
    for (a, b) in r1.trace.iter().zip(&r2.trace) {
        assert_eq!(a.0, b.0);
        assert!(
            (a.1 - b.1).abs() < 1e-4 * a.1.abs().max(1.0),
            "{a:?} against {b:?}"
        );
    }
    for (a, b) in r1.surface_to_scan.iter().zip(&r2.surface_to_scan) {
        assert!((a - b).abs() < 1e-4, "surface-to-scan {a} against {b}");
    }
    let probe: Vec<Point3> = (0..64)
        .map(|i| {
            let t = i as f32 * 0.37;
            Point3::new(t.sin(), t.cos(), (3.0 * t).sin()) * 0.7
        })
        .collect();
    let (fa, fb) = (
        one.evaluate(&probe, &default_device()),
        two.evaluate(&probe, &default_device()),
    );
    let worst = fa
        .iter()
        .zip(&fb)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0f32, f32::max);
    assert!(worst < 1e-3, "largest difference in f {worst}");
}
