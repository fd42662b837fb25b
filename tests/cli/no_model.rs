//! `ggl reconstruct` with the methods that need no learned model (screened Poisson, IGR and
//! DiffCD fits), and the preset table in the help of the commands that sample.

use std::path::{Path, PathBuf};

use ggl_core::PointCloud;
use ggl_core::io::{read_mesh, write_point_cloud};
use ggl_core::math::Point3;

use crate::{assert_clean_failure, ggl, repo_file, run, torus_scan};

/// A grid of 400 points in the plane z = 0, written to `dir/flat.xyz`.
fn flat_cloud(dir: &Path) -> PathBuf {
    let flat = dir.join("flat.xyz");
    let pts: Vec<Point3> = (0..400)
        .map(|i| Point3::new((i % 20) as f32 * 0.05, (i / 20) as f32 * 0.05, 0.0))
        .collect();
    write_point_cloud(&flat, &PointCloud::new(pts, None).unwrap()).unwrap();
    flat
}

/// `--sampler poisson` needs no model: a scan of the torus asset gives a closed torus-sized
/// mesh; a cloud that lies in one plane is refused with the file's name and no output.
#[test]
fn poisson_reconstructs_a_scan_without_a_model_and_refuses_a_flat_cloud() {
    let dir = tempfile::tempdir().unwrap();
    let scan = torus_scan(dir.path());
    let mesh = dir.path().join("mesh.ply");
    let report = dir.path().join("report.json");
    let (out, stdout, stderr) = run(ggl()
        .args([
            "reconstruct",
            "--sampler",
            "poisson",
            "--poisson-depth",
            "6",
            "--input",
        ])
        .arg(&scan)
        .arg("--output")
        .arg(&mesh)
        .arg("--json")
        .arg(&report));
    assert!(out.status.success(), "{stderr}");
    assert!(stdout.contains("screened Poisson"), "{stdout}");
    let m = read_mesh(&mesh).unwrap();
    assert!(m.welded().edge_report().is_closed());
    let truth = read_mesh(&repo_file("assets/meshes/torus.ply")).unwrap();
    let size = |m: &ggl_core::TriMesh| {
        let xs: Vec<f32> = m.vertices.iter().map(|v| v.x).collect();
        xs.iter().copied().fold(f32::MIN, f32::max) - xs.iter().copied().fold(f32::MAX, f32::min)
    };
    assert!(
        (size(&m) / size(&truth) - 1.0).abs() < 0.1,
        "{} vs {}",
        size(&m),
        size(&truth)
    );
    let r: serde_json::Value = serde_json::from_slice(&std::fs::read(&report).unwrap()).unwrap();
    assert_eq!(r["report"]["estimated_normals"], true);

    let flat = flat_cloud(dir.path());
    let bad = dir.path().join("bad.ply");
    let refuse_flat = |sampler: &str| {
        let (out, _, stderr) = run(ggl()
            .args(["reconstruct", "--sampler", sampler, "--input"])
            .arg(&flat)
            .arg("--output")
            .arg(&bad));
        assert_clean_failure(&out, &stderr, "flat.xyz");
        assert!(stderr.contains("plane"), "{sampler}: {stderr}");
        assert!(!bad.exists());
    };
    refuse_flat("poisson");

    // IGR, a network fitted to the scan alone, and DiffCD, the same fit with the
    // surface-to-scan term (a few steps of a small one here: the file and its report, not
    // the fit's quality, which BENCHMARKS.md measures).
    let igr = dir.path().join("igr.ply");
    let fit = |sampler: &str, extra: &[&str]| -> (String, serde_json::Value) {
        let (out, stdout, stderr) = run(ggl()
            .args(["reconstruct", "--sampler", sampler, "--steps", "20"])
            .args([
                "--igr-layers",
                "2",
                "--igr-width",
                "32",
                "--igr-points",
                "256",
            ])
            .args(["--resolution", "32"])
            .args(extra)
            .arg("--input")
            .arg(&scan)
            .arg("--output")
            .arg(&igr)
            .arg("--json")
            .arg(&report));
        assert!(out.status.success(), "{sampler}: {stderr}");
        assert!(!read_mesh(&igr).unwrap().triangles.is_empty());
        let r = serde_json::from_slice(&std::fs::read(&report).unwrap()).unwrap();
        (stdout, r)
    };
    let (stdout, r) = fit("igr", &[]);
    assert!(stdout.contains("IGR fit"), "{stdout}");
    assert_eq!(r["settings"]["steps"], 20);
    assert_eq!(r["settings"]["net"]["width"], 32);
    assert_eq!(r["settings"]["surface_to_scan"], 0.0);
    // IGR's normal term on estimated normals unless told otherwise; DiffCD's on the input's.
    assert_eq!(r["settings"]["normals"], "estimate");
    let from = r["report"]["normals"].as_str().unwrap();
    assert!(from == "estimated" || from == "input", "{from}");
    let (_, r) = fit("igr", &["--igr-normals", "off"]);
    assert_eq!(r["report"]["normals"], "none");
    // A normal term of weight 0 is no normal term.
    let (_, r) = fit("igr", &["--igr-tau", "0"]);
    assert_eq!(r["settings"]["tau"], 0.0);
    assert_eq!(r["report"]["normals"], "none");
    refuse_flat("igr");
    let (stdout, r) = fit("diffcd", &["--diffcd-weight", "0.5"]);
    assert!(stdout.contains("DiffCD fit"), "{stdout}");
    assert_eq!(r["settings"]["surface_to_scan"], 0.5);
    assert_eq!(r["settings"]["normals"], "input");
    let traced = r["report"]["surface_to_scan"].as_array().unwrap();
    assert!(!traced.is_empty() && traced.iter().all(|d| d.as_f64().unwrap() >= 0.0));
    refuse_flat("diffcd");
}

#[test]
fn help_lists_the_preset_table_of_each_command() {
    use ggl_core::sampler::Preset;
    use ggl_core::scan::ScanMode;
    for command in ["reconstruct", "demo", "bench"] {
        let (out, stdout, stderr) = run(ggl().args([command, "--help"]));
        assert!(out.status.success(), "{stderr}");
        let help = stdout.split_whitespace().collect::<Vec<_>>().join(" ");
        for preset in Preset::ALL {
            for mode in [ScanMode::Sparse, ScanMode::Incomplete] {
                let d = preset.defaults(mode);
                let row = format!("{} steps, sigma {}", d.steps, d.sigma);
                assert!(
                    help.contains(&row),
                    "{command} --help lacks `{row}`: {help}"
                );
                let lambda = format!("lr {}, lambda {}", d.lr, d.lambda);
                assert!(help.contains(&lambda), "{command} --help lacks `{lambda}`");
            }
        }
    }
}

/// `ggl normals` writes the scan with unit normals that point out of the torus (its highest
/// point's normal points up, and the rest follow); a flat cloud is refused with the file's
/// name and nothing written.
#[test]
fn normals_of_a_torus_scan_point_outward_and_a_flat_cloud_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let scan = torus_scan(dir.path());
    let with = dir.path().join("with-normals.ply");
    let normals = |input: &Path, output: &Path| {
        run(ggl()
            .args(["normals", "--input"])
            .arg(input)
            .arg("--output")
            .arg(output))
    };
    let (out, stdout, stderr) = normals(&scan, &with);
    assert!(out.status.success(), "{stderr}");
    assert!(stdout.contains("oriented normals"), "{stdout}");
    let cloud = ggl_core::io::read_point_cloud(&with).unwrap();
    let found = cloud.normals.as_ref().expect("normals written");
    // The torus asset: the circle of radius 0.6 in the xz-plane, a tube of radius 0.25.
    let outward = cloud
        .points
        .iter()
        .zip(found)
        .filter(|(p, n)| {
            assert!(
                (n.norm() - 1.0).abs() < 1e-4,
                "normal of length {}",
                n.norm()
            );
            let ring = ggl_core::math::Vector3::new(p.x, 0.0, p.z).normalize() * 0.6;
            n.dot(&(p.coords - ring)) > 0.0
        })
        .count();
    let share = outward as f32 / cloud.len() as f32;
    assert!(share > 0.97, "{share} of the normals point outward");

    let flat = flat_cloud(dir.path());
    let bad = dir.path().join("bad.ply");
    let (out, _, stderr) = normals(&flat, &bad);
    assert_clean_failure(&out, &stderr, "flat.xyz");
    assert!(stderr.contains("plane"), "{stderr}");
    assert!(!bad.exists(), "nothing written for a refused cloud");
}
