use crate::{assert_clean_failure, ggl, run};

fn synth(out: &std::path::Path, extra: &[&str]) -> (std::process::Output, String, String) {
    run(ggl()
        .args([
            "data",
            "synth",
            "--count",
            "2",
            "--resolution",
            "48",
            "--out",
        ])
        .arg(out)
        .args(extra))
}

#[test]
fn synth_writes_meshes_and_an_index_and_is_deterministic() {
    let dir = tempfile::tempdir().unwrap();
    let a = dir.path().join("a");
    let (out, stdout, stderr) = synth(&a, &["--seed", "7"]);
    assert!(out.status.success(), "{stderr}");
    assert!(stdout.contains("wrote 8 shapes"), "{stdout}");
    let index: serde_json::Value =
        serde_json::from_slice(&std::fs::read(a.join("index.json")).unwrap()).unwrap();
    let shapes = index["shapes"].as_array().unwrap();
    assert_eq!(shapes.len(), 8);
    for s in shapes {
        let file = a.join(s["file"].as_str().unwrap());
        assert!(file.exists(), "{}", file.display());
        assert_eq!(s["split"], "train");
        assert_eq!(s["seed"], 7);
        assert!(s["params"].as_object().unwrap().len() > 5);
        ggl_core::io::read_mesh(&file).unwrap();
    }
    // A second run into the same folder adds to the index; the same shapes keep their bytes.
    let (out, _, stderr) = synth(&a, &["--seed", "7", "--split", "test", "--category", "car"]);
    assert!(out.status.success(), "{stderr}");
    let index: serde_json::Value =
        serde_json::from_slice(&std::fs::read(a.join("index.json")).unwrap()).unwrap();
    assert_eq!(index["shapes"].as_array().unwrap().len(), 10);
    let b = dir.path().join("b");
    synth(&b, &["--seed", "7"]);
    let f = "chair/chair-train-s7-00001.ply";
    assert!(
        std::fs::read(a.join(f)).unwrap() == std::fs::read(b.join(f)).unwrap(),
        "same seed, different bytes"
    );
}

#[test]
fn synth_rejects_bad_arguments() {
    let dir = tempfile::tempdir().unwrap();
    let (out, _, stderr) = synth(dir.path(), &["--category", "sofa"]);
    assert_clean_failure(&out, &stderr, "unknown category 'sofa'");
    let (out, _, stderr) = synth(dir.path(), &["--split", "holdout"]);
    assert_clean_failure(&out, &stderr, "invalid value 'holdout' for '--split");
    std::fs::write(dir.path().join("index.json"), "{ not json").unwrap();
    let (out, _, stderr) = synth(dir.path(), &[]);
    assert_clean_failure(&out, &stderr, "index.json: not valid JSON");
}
