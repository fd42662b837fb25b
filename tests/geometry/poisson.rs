//! Screened Poisson reconstruction and normal estimation against analytic shapes.

use ggl_core::PointCloud;
use ggl_core::math::{Point3, Real, Vector3};
use ggl_core::surface::normals::{estimate_normals, knn_graph, orient_normals, oriented_normals};
use ggl_core::surface::visibility::VisibilityConfig;
use ggl_core::surface::{PoissonConfig, poisson_reconstruct};

/// `n` points spread evenly over a sphere of radius `r` (a Fibonacci lattice).
fn sphere_points(n: usize, r: Real) -> Vec<Point3> {
    let golden = std::f32::consts::PI * (3.0 - (5.0 as Real).sqrt());
    (0..n)
        .map(|i| {
            let y = 1.0 - 2.0 * (i as Real + 0.5) / n as Real;
            let rho = (1.0 - y * y).sqrt();
            let t = golden * i as Real;
            Point3::new(r * rho * t.cos(), r * y, r * rho * t.sin() + 0.1)
        })
        .collect()
}

fn config(depth: usize) -> PoissonConfig {
    PoissonConfig {
        depth,
        ..Default::default()
    }
}

#[test]
fn estimated_normals_of_a_sphere_are_normal_and_point_outward() {
    let pts = sphere_points(3000, 0.5);
    let graph = knn_graph(&pts, 20).unwrap();
    let mut normals = estimate_normals(&pts, &graph);
    orient_normals(&pts, &mut normals, &graph, 1.0);
    let centre = Vector3::new(0.0, 0.0, 0.1);
    let worst = pts
        .iter()
        .zip(&normals)
        .map(|(p, n)| n.dot(&(p.coords - centre).normalize()))
        .fold(1.0, Real::min);
    assert!(
        worst > 0.99,
        "least agreement with the outward normal {worst}"
    );
}

/// Points on the surface of a thin slab `w × w × t` centred at the origin (a table top, a
/// slat), evenly by area with a seeded generator, with the true outward normal of each.
fn slab_points(n: usize, w: Real, t: Real) -> (Vec<Point3>, Vec<Vector3>) {
    use rand::RngExt;
    let mut rng = ggl_core::rng::seeded(4);
    let (face, side) = (w * w, w * t);
    let total = 2.0 * face + 4.0 * side;
    (0..n)
        .map(|_| {
            let (u, v): (Real, Real) = (rng.random_range(-0.5..0.5), rng.random_range(-0.5..0.5));
            let pick = rng.random::<Real>() * total;
            let (h, s) = (w / 2.0, t / 2.0);
            if pick < 2.0 * face {
                let z = if pick < face { s } else { -s };
                (
                    Point3::new(u * w, v * w, z),
                    Vector3::new(0.0, 0.0, z.signum()),
                )
            } else {
                let k = ((pick - 2.0 * face) / side) as usize % 4;
                let (a, b) = (u * w, v * t);
                match k {
                    0 => (Point3::new(h, a, b), Vector3::x()),
                    1 => (Point3::new(-h, a, b), -Vector3::x()),
                    2 => (Point3::new(a, h, b), Vector3::y()),
                    _ => (Point3::new(a, -h, b), -Vector3::y()),
                }
            }
        })
        .unzip()
}

/// A slab thinner than the neighbourhoods (0.08 against about 0.1): each point's nearest neighbours include points of
/// the far face, whose normals are antiparallel. Hoppe's weight alone orients much of one face
/// like the other; the off-plane penalty keeps the faces apart.
#[test]
fn normals_of_a_thin_slab_keep_its_two_faces_apart() {
    let (pts, truth) = slab_points(3000, 1.0, 0.08);
    let graph = knn_graph(&pts, 30).unwrap();
    let agreement = |penalty: Real| {
        let mut normals = estimate_normals(&pts, &graph);
        orient_normals(&pts, &mut normals, &graph, penalty);
        let along = normals
            .iter()
            .zip(&truth)
            .filter(|(n, t)| n.dot(t) > 0.0)
            .count();
        let f = along as Real / pts.len() as Real;
        // The orientation as a whole is free (Poisson flips an inward field).
        f.max(1.0 - f)
    };
    let (plain, penalised) = (agreement(0.0), agreement(1.0));
    eprintln!(
        "points oriented as the slab: {plain:.3} with Hoppe's weight, {penalised:.3} with the penalty"
    );
    assert!(penalised > 0.98, "with the penalty only {penalised}");
    assert!(
        plain < 0.9,
        "Hoppe's weight alone already orients {plain}: the test shows nothing"
    );
}

/// A slab thinner than the scan noise across it (faces 0.02 apart, noise 0.02): its points form
/// one sheet, and a spanning tree gives the whole sheet one side, so the underside's normals
/// point into the slab (a fit to them fills the space under it). The views from around the
/// cloud see the lowest points from below and turn their normals down.
#[test]
fn views_turn_the_underside_of_a_sheet_thinner_than_the_noise_down() {
    use rand::RngExt;
    use rand_distr::{Distribution, Normal};
    let (mut pts, _) = slab_points(6000, 1.0, 0.02);
    let mut rng = ggl_core::rng::seeded(9);
    let noise = Normal::new(0.0, 0.02).unwrap();
    for p in &mut pts {
        p.z += noise.sample(&mut rng);
        // Keep the draw count fixed per point.
        let _: Real = rng.random();
    }
    // The points of the middle of the sheet, by height: the lowest and the highest quarter.
    let mut inner: Vec<usize> = (0..pts.len())
        .filter(|&i| pts[i].x.abs() < 0.4 && pts[i].y.abs() < 0.4)
        .collect();
    inner.sort_by(|&a, &b| pts[a].z.total_cmp(&pts[b].z));
    let quarter = inner.len() / 4;
    let (lowest, highest) = (&inner[..quarter], &inner[inner.len() - quarter..]);
    let sides = |views: usize| {
        let config = VisibilityConfig {
            views,
            ..Default::default()
        };
        let n = oriented_normals(&pts, 30, 1.0, &config).unwrap();
        // The orientation as a whole is free: measure against the highest quarter's side.
        let up = highest.iter().filter(|&&i| n[i].z > 0.0).count() as Real / quarter as Real;
        let sign: Real = if up >= 0.5 { 1.0 } else { -1.0 };
        let top_out = highest.iter().filter(|&&i| sign * n[i].z > 0.0).count();
        let bottom_out = lowest.iter().filter(|&&i| sign * n[i].z < 0.0).count();
        (
            top_out as Real / quarter as Real,
            bottom_out as Real / quarter as Real,
        )
    };
    let (tree_top, tree_bottom) = sides(0);
    let (seen_top, seen_bottom) = sides(64);
    eprintln!(
        "outward: spanning tree top {tree_top:.3} bottom {tree_bottom:.3}; with views top {seen_top:.3} bottom {seen_bottom:.3}"
    );
    assert!(
        tree_bottom < 0.2,
        "the spanning tree already turns {tree_bottom} of the underside down: the test shows nothing"
    );
    assert!(
        seen_bottom > 0.4,
        "with views only {seen_bottom} of the underside points down"
    );
    assert!(
        seen_top > 0.9,
        "with views only {seen_top} of the top points up"
    );
}

/// A closed surface with noise across it and a gap (a sphere with its top cap unscanned): the
/// points at the inner edge of the noise are hidden from every view outside and seen from
/// inside through the gap. Without `min_seen` the views turn many of them inward; with the
/// default, which asks that most views behind a point see it, hardly any.
#[test]
fn views_leave_a_noisy_sphere_seen_through_a_gap_outward() {
    use rand_distr::{Distribution, Normal};
    let mut rng = ggl_core::rng::seeded(5);
    let noise = Normal::new(0.0, 0.01).unwrap();
    let dirs: Vec<Vector3> = sphere_points(8000, 1.0)
        .iter()
        .map(|p| (p.coords - Vector3::new(0.0, 0.0, 0.1)).normalize())
        .filter(|d| d.y < 0.8)
        .collect();
    let pts: Vec<Point3> = dirs
        .iter()
        .map(|d| Point3::from(*d * (0.5 + noise.sample(&mut rng))))
        .collect();
    let inward = |min_seen: Real| {
        let config = VisibilityConfig {
            min_seen,
            ..Default::default()
        };
        let n = oriented_normals(&pts, 30, 1.0, &config).unwrap();
        let out = pts
            .iter()
            .zip(&n)
            .filter(|(p, n)| n.dot(&p.coords) > 0.0)
            .count();
        // The orientation as a whole is free.
        out.min(pts.len() - out) as Real / pts.len() as Real
    };
    let (loose, default) = (inward(0.0), inward(VisibilityConfig::default().min_seen));
    eprintln!("share turned against the rest: min_seen 0 {loose:.3}, default {default:.3}");
    assert!(
        loose > 0.05,
        "without min_seen only {loose} turn: the test shows nothing"
    );
    assert!(default < 0.01, "with the default {default} turn inward");
}

#[test]
fn poisson_of_a_sampled_sphere_is_a_closed_sphere_without_with_and_with_inverted_normals() {
    let pts = sphere_points(4000, 0.5);
    let centre = Vector3::new(0.0, 0.0, 0.1);
    let normals: Vec<Vector3> = pts
        .iter()
        .map(|p| (p.coords - centre).normalize())
        .collect();
    let inward: Vec<Vector3> = normals.iter().map(|n| -n).collect();
    for (cloud, flipped) in [
        (PointCloud::new(pts.clone(), None).unwrap(), false),
        (PointCloud::new(pts.clone(), Some(normals)).unwrap(), false),
        // Inward normals on the whole: the far field tells, and the surface comes out the same.
        (PointCloud::new(pts.clone(), Some(inward)).unwrap(), true),
    ] {
        let (mesh, report) = poisson_reconstruct(&cloud, &config(6)).unwrap();
        assert_eq!(report.estimated_normals, cloud.normals.is_none());
        assert_eq!(report.flipped, flipped);
        assert!(mesh.welded().edge_report().is_closed(), "watertight");
        assert_eq!(mesh.welded().connected_components(), 1);
        let err: Vec<Real> = mesh
            .vertices
            .iter()
            .map(|v| ((v.coords - centre).norm() - 0.5).abs())
            .collect();
        let mean = err.iter().sum::<Real>() / err.len() as Real;
        let max = err.iter().copied().fold(0.0, Real::max);
        // Depth 6 over a box of 1.1: cells of 0.017.
        assert!(
            mean < 0.006 && max < 0.02,
            "radius error mean {mean}, max {max}"
        );
        // Outward: the enclosed volume (divergence theorem) is positive, about 4/3 pi r^3.
        let volume: Real = mesh
            .triangles
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| mesh.vertices[i as usize].coords - centre);
                a.dot(&b.cross(&c)) / 6.0
            })
            .sum();
        let exact = 4.0 / 3.0 * std::f32::consts::PI * 0.125;
        assert!(
            (volume / exact - 1.0).abs() < 0.05,
            "volume {volume} of {exact}"
        );
    }
}

#[test]
fn trimming_removes_the_surface_far_from_a_half_sphere_and_keeps_the_rest() {
    // The upper half of a sphere: Poisson closes it below, where no point supports the
    // surface; trimming the low-density vertices takes that part away.
    let pts: Vec<Point3> = sphere_points(6000, 0.5)
        .into_iter()
        .filter(|p| p.y > 0.0)
        .collect();
    let cloud = PointCloud::new(pts.clone(), None).unwrap();
    let (whole, _) = poisson_reconstruct(&cloud, &config(6)).unwrap();
    let trimmed_config = PoissonConfig {
        trim_quantile: 0.3,
        ..config(6)
    };
    let (trimmed, report) = poisson_reconstruct(&cloud, &trimmed_config).unwrap();
    assert!(report.trimmed_vertices > 0);
    assert!(trimmed.vertices.len() < whole.vertices.len());
    let count = |m: &ggl_core::TriMesh, f: &dyn Fn(Real) -> bool| {
        m.vertices.iter().filter(|v| f(v.y)).count()
    };
    // The lid closing the hemisphere lies just below its rim (the box's faces held outside).
    let (low, high) = (|y: Real| y < -0.03, |y: Real| y > 0.05);
    let (lw, lt) = (count(&whole, &low), count(&trimmed, &low));
    let (hw, ht) = (count(&whole, &high), count(&trimmed, &high));
    assert!(lt * 10 < lw, "unsupported part: {lt} of {lw} vertices left");
    assert!(
        ht * 100 > hw * 95,
        "supported part: {ht} of {hw} vertices left"
    );
}

#[test]
fn the_same_cloud_gives_the_same_mesh() {
    let cloud = PointCloud::new(sphere_points(2000, 0.4), None).unwrap();
    let (a, _) = poisson_reconstruct(&cloud, &config(5)).unwrap();
    let (b, _) = poisson_reconstruct(&cloud, &config(5)).unwrap();
    assert_eq!(a.vertices, b.vertices);
    assert_eq!(a.triangles, b.triangles);
}

#[test]
fn clouds_that_carry_no_surface_are_refused_with_the_reason() {
    let line: Vec<Point3> = (0..100)
        .map(|i| Point3::new(i as Real * 0.01, 0.0, 0.0))
        .collect();
    let plane: Vec<Point3> = (0..400)
        .map(|i| Point3::new((i % 20) as Real * 0.05, (i / 20) as Real * 0.05, 0.3))
        .collect();
    let same = vec![Point3::new(0.1, 0.2, 0.3); 100];
    let few = sphere_points(20, 0.5);
    for (pts, reason) in [
        (line, "line"),
        (plane, "plane"),
        (same, "same point"),
        (few, "at least"),
    ] {
        let cloud = PointCloud::new(pts, None).unwrap();
        let err = poisson_reconstruct(&cloud, &config(5)).unwrap_err();
        assert!(err.to_string().contains(reason), "{reason}: {err}");
    }
    let bad = PoissonConfig {
        depth: 12,
        ..Default::default()
    };
    assert!(bad.validate().unwrap_err().to_string().contains("depth"));
}

/// An open bowl with its true normals: with free faces the function's level set runs out of
/// the bowl's rim to the box, whose faces then cap it; held outside at the faces, the surface
/// closes the bowl near its rim.
#[test]
fn a_dirichlet_boundary_keeps_an_open_bowls_surface_off_the_box() {
    use ggl_core::surface::PoissonBoundary;
    let pts: Vec<Point3> = sphere_points(6000, 0.5)
        .into_iter()
        .filter(|p| p.y < 0.1)
        .collect();
    let centre = Vector3::new(0.0, 0.0, 0.1);
    let normals: Vec<Vector3> = pts
        .iter()
        .map(|p| (p.coords - centre).normalize())
        .collect();
    let cloud = PointCloud::new(pts.clone(), Some(normals)).unwrap();
    // The points reach y = 0.1 at the rim; the box (1.1 times the extent of 1) reaches 0.35.
    let top = |boundary| {
        let cfg = PoissonConfig {
            boundary,
            ..config(6)
        };
        let (mesh, _) = poisson_reconstruct(&cloud, &cfg).unwrap();
        assert!(mesh.welded().edge_report().is_closed(), "watertight");
        mesh.vertices.iter().map(|v| v.y).fold(Real::MIN, Real::max)
    };
    let (free, held) = (
        top(PoissonBoundary::Neumann),
        top(PoissonBoundary::Dirichlet),
    );
    assert!(
        free > 0.34,
        "with free faces the surface reaches y = {free}"
    );
    assert!(held < 0.2, "held outside, the surface reaches y = {held}");
}
