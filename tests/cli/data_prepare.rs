use ggl_core::dataset::TrainingSample;

use crate::{assert_clean_failure, ggl, repo_file, run};

fn prepare(
    meshes: &std::path::Path,
    out: &std::path::Path,
) -> (std::process::Output, String, String) {
    run(ggl()
        .args([
            "data",
            "prepare",
            "--surface",
            "2000",
            "--volume",
            "3000",
            "--near",
            "1000",
            "--meshes",
        ])
        .arg(meshes)
        .arg("--out")
        .arg(out))
}

#[test]
fn prepare_writes_one_sample_per_mesh_and_skips_bad_ones() {
    let dir = tempfile::tempdir().unwrap();
    let meshes = dir.path().join("meshes");
    std::fs::create_dir(&meshes).unwrap();
    for name in ["torus.ply", "rounded_box.ply"] {
        std::fs::copy(
            repo_file(&format!("assets/meshes/{name}")),
            meshes.join(name),
        )
        .unwrap();
    }
    std::fs::write(meshes.join("broken.obj"), "v 0 0 0\nv 1 0 0\nf 1 2 3\n").unwrap();
    std::fs::write(meshes.join("notes.txt"), "not a mesh").unwrap();
    let out = dir.path().join("prepared");
    let (status, stdout, stderr) = prepare(&meshes, &out);
    assert!(
        !status.status.success(),
        "a failed mesh makes the exit code non-zero"
    );
    assert!(stderr.contains("broken.obj"), "{stderr}");
    assert!(stdout.contains("prepared 2 of 3 meshes"), "{stdout}");
    assert!(!out.join("broken.npz").exists());
    let s = TrainingSample::read_npz(&out.join("torus.npz")).unwrap();
    assert_eq!(
        (
            s.surface_points.len(),
            s.volume_points.len(),
            s.near_points.len()
        ),
        (2000, 3000, 1000)
    );
    // In the unit-sphere frame: surface points within the unit ball, volume points in the box.
    assert!(
        s.surface_points
            .iter()
            .all(|p| p.coords.norm() <= 1.0 + 1e-5)
    );
    assert!(s.volume_points.iter().all(|p| p.coords.amax() <= 1.0));
    // A torus of tube radius 0.25/0.85 of its bounding radius: a few tens of percent inside its box.
    let inside = s.volume_sdf.iter().filter(|&&d| d < 0.0).count() as f64 / 3000.0;
    assert!(inside > 0.1 && inside < 0.25, "inside fraction {inside}");
    assert!((s.normalization.scale - 0.85).abs() < 0.01);
    let manifest: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("manifest.json")).unwrap()).unwrap();
    assert_eq!(manifest["failed"].as_array().unwrap().len(), 1);
    assert_eq!(manifest["samples"].as_array().unwrap().len(), 2);

    // Same seed, same bytes.
    let again = dir.path().join("again");
    prepare(&meshes, &again);
    assert!(
        std::fs::read(out.join("torus.npz")).unwrap()
            == std::fs::read(again.join("torus.npz")).unwrap(),
        "same seed, different bytes"
    );
}

#[test]
fn prepare_rejects_folders_without_meshes_and_bad_arguments() {
    let dir = tempfile::tempdir().unwrap();
    let (out, _, stderr) = prepare(dir.path(), &dir.path().join("o"));
    assert_clean_failure(&out, &stderr, "no mesh files");
    let (out, _, stderr) = prepare(&dir.path().join("missing"), &dir.path().join("o"));
    assert_clean_failure(&out, &stderr, "not a folder");
    let (out, _, stderr) = run(ggl()
        .args(["data", "prepare", "--near-std=-1", "--meshes"])
        .arg(repo_file("assets/meshes"))
        .arg("--out")
        .arg(dir.path().join("o")));
    assert_clean_failure(&out, &stderr, "--near-std");
    let (out, _, stderr) = run(ggl()
        .args([
            "data",
            "prepare",
            "--gap",
            "10",
            "--narrow-radius=0",
            "--meshes",
        ])
        .arg(repo_file("assets/meshes"))
        .arg("--out")
        .arg(dir.path().join("o")));
    assert_clean_failure(&out, &stderr, "--narrow-radius");
}

#[test]
fn prepare_adds_gap_points_when_asked() {
    let dir = tempfile::tempdir().unwrap();
    let meshes = dir.path().join("meshes");
    std::fs::create_dir(&meshes).unwrap();
    std::fs::copy(
        repo_file("assets/meshes/torus.ply"),
        meshes.join("torus.ply"),
    )
    .unwrap();
    let out = dir.path().join("prepared");
    // The torus (axis y) has a hole 0.82 across in the unit-sphere frame: a gap at radius 0.45
    // only from the ring's inner side, a few percent of the surface, so the 16 candidates per
    // point run out before 300 are found.
    let (status, _, stderr) = run(ggl()
        .args(["data", "prepare", "--surface", "2000", "--volume", "2000"])
        .args(["--near", "2000", "--gap", "300", "--narrow-radius", "0.45"])
        .arg("--meshes")
        .arg(&meshes)
        .arg("--out")
        .arg(&out));
    assert!(status.status.success(), "{stderr}");
    let s = TrainingSample::read_npz(&out.join("torus.npz")).unwrap();
    let n = s.gap_points.len();
    assert!(n > 20 && n < 300, "{n} gap points");
    assert_eq!(s.gap_sdf.len(), n);
    // They face the hole: nearer the axis than 0.5 (the tube's centre line is at 0.71, its
    // inner equator at 0.41), and outside the ring.
    assert!(
        s.gap_points
            .iter()
            .all(|p| (p.x * p.x + p.z * p.z).sqrt() < 0.5)
    );
    assert!(s.gap_sdf.iter().filter(|&&d| d > 0.0).count() >= n * 9 / 10);
}
