use crate::{assert_clean_failure, ggl, repo_file, run};

#[test]
fn scan_writes_points_and_a_record_of_what_was_drawn() {
    let dir = tempfile::tempdir().unwrap();
    let mesh = repo_file("assets/meshes/torus.ply");
    for mode in ["sparse", "incomplete"] {
        let cloud = dir.path().join(format!("{mode}.ply"));
        let json = dir.path().join(format!("{mode}.json"));
        let (out, stdout, stderr) = run(ggl()
            .args(["scan", "--mode", mode, "--seed", "3", "--input"])
            .arg(&mesh)
            .arg("--out")
            .arg(&cloud)
            .arg("--json")
            .arg(&json));
        assert!(out.status.success(), "{stderr}");
        assert!(stdout.contains("points from 5 viewpoints"), "{stdout}");
        let rec: serde_json::Value =
            serde_json::from_slice(&std::fs::read(&json).unwrap()).unwrap();
        let n = ggl_core::io::read_point_cloud(&cloud).unwrap().len();
        assert_eq!(rec["points"].as_u64(), Some(n as u64));
        assert_eq!(rec["viewpoints"].as_array().unwrap().len(), 5);
        assert_eq!(rec["plane"].is_null(), mode == "sparse");
    }
    // Same seed, same bytes.
    let again = dir.path().join("again.ply");
    run(ggl()
        .args(["scan", "--mode", "incomplete", "--seed", "3", "--input"])
        .arg(&mesh)
        .arg("--out")
        .arg(&again));
    assert!(
        std::fs::read(&again).unwrap() == std::fs::read(dir.path().join("incomplete.ply")).unwrap(),
        "same seed, different bytes"
    );
}

#[test]
fn scan_of_a_bad_mesh_fails_cleanly() {
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("bad.obj");
    std::fs::write(&bad, "v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n").unwrap();
    let out_file = dir.path().join("s.ply");
    let (out, _, stderr) = run(ggl()
        .args(["scan", "--mode", "sparse", "--input"])
        .arg(&bad)
        .arg("--out")
        .arg(&out_file));
    assert_clean_failure(&out, &stderr, "bad.obj");
    assert!(!out_file.exists());
    let (out, _, stderr) = run(ggl()
        .args(["scan", "--mode", "sparse", "--input"])
        .arg(dir.path().join("no.ply"))
        .arg("--out")
        .arg(&out_file));
    assert_clean_failure(&out, &stderr, "no.ply");
}

#[test]
fn render_writes_a_png_of_the_asked_size() {
    let dir = tempfile::tempdir().unwrap();
    let png = dir.path().join("r.png");
    let (out, _, stderr) = run(ggl()
        .args(["render", "--size", "96", "--views", "2", "--grid"])
        .arg(repo_file("assets/meshes/torus.ply"))
        .arg(repo_file("assets/meshes/rounded_box.ply"))
        .args(["--labels", "a,b", "--out"])
        .arg(&png));
    assert!(out.status.success(), "{stderr}");
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(&png).unwrap()));
    let info = decoder.read_info().unwrap().info().clone();
    assert_eq!(info.width, 2 * 96);
    assert!(info.height > 2 * 96);
    let (out, _, stderr) = run(ggl()
        .args(["render", "--out"])
        .arg(&png)
        .arg("--mesh")
        .arg(dir.path().join("missing.ply")));
    assert_clean_failure(&out, &stderr, "missing.ply");
    let (out, _, stderr) = run(ggl()
        .args(["render", "--labels", "only-one", "--out"])
        .arg(&png)
        .arg("--grid")
        .arg(repo_file("assets/meshes/torus.ply"))
        .arg(repo_file("assets/meshes/torus.ply")));
    assert_clean_failure(&out, &stderr, "--labels has 1 names for 2 files");
}

/// A reader that closes standard output early (`ggl scan ... | head -0`) is not an error: the
/// scan is still written, the exit status is success and nothing panics.
#[test]
fn a_closed_standard_output_does_not_stop_a_command() {
    let dir = tempfile::tempdir().unwrap();
    let cloud = dir.path().join("scan.ply");
    let mut child = ggl()
        .args(["scan", "--mode", "sparse", "--input"])
        .arg(repo_file("assets/meshes/torus.ply"))
        .arg("--out")
        .arg(&cloud)
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("ggl runs");
    // Close the reading end before ggl has scanned anything, so its one line meets a closed pipe.
    drop(child.stdout.take());
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert!(ggl_core::io::read_point_cloud(&cloud).unwrap().len() > 100);
}
