use crate::{assert_clean_failure, ggl, repo_file, run};

#[test]
fn eval_prints_and_writes_the_three_metrics() {
    let dir = tempfile::tempdir().unwrap();
    let json = dir.path().join("m.json");
    let (out, stdout, stderr) = run(ggl()
        .arg("eval")
        .arg("--pred")
        .arg(repo_file("assets/meshes/torus.ply"))
        .arg("--gt")
        .arg(repo_file("assets/meshes/rounded_box.ply"))
        .args(["--samples", "5000", "--seed", "3", "--json"])
        .arg(&json));
    assert!(out.status.success(), "{stderr}");
    assert!(stdout.contains("CD x100") && stdout.contains("CA deg") && stdout.contains("F@0.02"));
    let v: serde_json::Value = serde_json::from_slice(&std::fs::read(&json).unwrap()).unwrap();
    let cd = v["cd_x100"].as_f64().unwrap();
    let ca = v["ca_deg"].as_f64().unwrap();
    let f = v["fscore"].as_f64().unwrap();
    // Two different shapes: far apart.
    assert!(cd > 5.0 && ca > 10.0 && f < 0.5, "{v}");
    assert_eq!(v["fscore_threshold"].as_f64(), Some(0.02));
}

#[test]
fn eval_of_a_mesh_against_itself_is_near_zero_and_repeatable() {
    let mesh = repo_file("assets/meshes/torus.ply");
    let go = || {
        let (out, stdout, stderr) = run(ggl()
            .arg("eval")
            .arg("--pred")
            .arg(&mesh)
            .arg("--gt")
            .arg(&mesh));
        assert!(out.status.success(), "{stderr}");
        stdout
    };
    let a = go();
    assert_eq!(a, go(), "same seed, same output");
    let cd: f64 = a
        .lines()
        .next()
        .unwrap()
        .split_whitespace()
        .last()
        .unwrap()
        .parse()
        .unwrap();
    assert!(cd < 1.0, "{a}");
}

#[test]
fn eval_with_a_bad_file_fails_cleanly_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("bad.ply");
    std::fs::write(
        &bad,
        "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\n",
    )
    .unwrap();
    let json = dir.path().join("m.json");
    let (out, _, stderr) = run(ggl()
        .arg("eval")
        .arg("--pred")
        .arg(&bad)
        .arg("--gt")
        .arg(repo_file("assets/meshes/torus.ply"))
        .arg("--json")
        .arg(&json));
    assert_clean_failure(&out, &stderr, "bad.ply");
    assert!(!json.exists());
    // A point cloud with fewer points than the samples asked for.
    let few = dir.path().join("few.xyz");
    std::fs::write(&few, "0 0 0\n1 0 0\n0 1 0\n").unwrap();
    let (out, _, stderr) = run(ggl()
        .arg("eval")
        .arg("--pred")
        .arg(&few)
        .arg("--gt")
        .arg(&few));
    assert_clean_failure(&out, &stderr, "fewer than the 30000 samples");
    let (out, _, stderr) = run(ggl()
        .arg("eval")
        .arg("--pred")
        .arg(dir.path().join("none.ply"))
        .arg("--gt")
        .arg(&few));
    assert_clean_failure(&out, &stderr, "none.ply");
}
