use crate::{assert_clean_failure, ggl, repo_file, run};

#[test]
fn train_vae_and_prior_write_run_folders_and_resume() {
    let dir = tempfile::tempdir().unwrap();
    let prepared = dir.path().join("prepared");
    let (out, _, stderr) = run(ggl()
        .args([
            "data",
            "prepare",
            "--surface",
            "3000",
            "--volume",
            "3000",
            "--near",
            "3000",
            "--meshes",
        ])
        .arg(repo_file("assets/meshes"))
        .arg("--out")
        .arg(&prepared));
    assert!(out.status.success(), "{stderr}");
    let config = dir.path().join("tiny.json");
    std::fs::write(
        &config,
        r#"{"model": {"tokens": 16, "channels": 4, "width": 32, "heads": 2, "encoder_blocks": 1, "decoder_blocks": 1},
            "train": {"batch": 2, "data": {"input_points": 256, "volume_points": 128, "near_points": 128, "surface_points": 64, "eikonal_points": 32}}}"#,
    )
    .unwrap();
    let vae = dir.path().join("vae");
    let train = |extra: &[&str]| {
        run(ggl()
            .args(["train", "vae", "--data"])
            .arg(&prepared)
            .arg("--out")
            .arg(&vae)
            .arg("--config")
            .arg(&config)
            .args(extra))
    };
    let (out, stdout, stderr) = train(&["--steps", "2"]);
    assert!(out.status.success(), "{stderr}");
    assert!(stdout.contains("trained the VAE for 2 steps"), "{stdout}");
    for f in [
        "config.json",
        "train.json",
        "model.bpk",
        "loss.csv",
        "loss.png",
        "checkpoint/state.json",
    ] {
        assert!(vae.join(f).exists(), "{f} missing");
    }
    let (out, _, stderr) = train(&["--steps", "3"]);
    assert_clean_failure(&out, &stderr, "--resume");
    let (out, stdout, stderr) = train(&["--steps", "3", "--resume"]);
    assert!(out.status.success(), "{stderr}");
    assert!(stdout.contains("for 3 steps"), "{stdout}");

    let prior_cfg = dir.path().join("prior.json");
    std::fs::write(&prior_cfg, r#"{"model": {"tokens": 16, "channels": 4, "width": 32, "heads": 2, "blocks": 1, "noise_embedding": 16}, "train": {"batch": 2, "input_points": 256}}"#).unwrap();
    let (out, stdout, stderr) = run(ggl()
        .args(["train", "prior", "--steps", "2", "--vae"])
        .arg(&vae)
        .arg("--data")
        .arg(&prepared)
        .arg("--out")
        .arg(dir.path().join("prior"))
        .arg("--config")
        .arg(&prior_cfg));
    assert!(out.status.success(), "{stderr}");
    assert!(stdout.contains("trained the prior for 2 steps"), "{stdout}");
    // What a config leaves out takes the defaults of a new run: the noise level embedded as
    // ln(sigma) / 4 (a model folder's config without the field is an older model's, 1000), and
    // the batch in two shards.
    let read = |p: std::path::PathBuf| -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap()
    };
    let prior = read(dir.path().join("prior/config.json"));
    assert_eq!(prior["noise_scale"].as_f64(), Some(1.0), "{prior}");
    assert_eq!(prior["width"], 32);
    assert_eq!(read(vae.join("train.json"))["shards"], 2);
}

#[test]
fn train_rejects_missing_data_and_bad_configs() {
    let dir = tempfile::tempdir().unwrap();
    let (out, _, stderr) = run(ggl()
        .args(["train", "vae", "--steps", "1", "--data"])
        .arg(dir.path())
        .arg("--out")
        .arg(dir.path().join("r")));
    assert_clean_failure(&out, &stderr, "no .npz training samples");
    let bad = dir.path().join("bad.json");
    std::fs::write(&bad, r#"{"model": {"tokenz": 3}}"#).unwrap();
    let (out, _, stderr) = run(ggl()
        .args(["train", "vae", "--data"])
        .arg(dir.path())
        .arg("--out")
        .arg(dir.path().join("r"))
        .arg("--config")
        .arg(&bad));
    assert_clean_failure(&out, &stderr, "bad.json: invalid config");
    let (out, _, stderr) = run(ggl()
        .args(["train", "vae", "--shards", "0", "--data"])
        .arg(dir.path())
        .arg("--out")
        .arg(dir.path().join("r")));
    assert_clean_failure(&out, &stderr, "--shards must be at least 1");
    let (out, _, stderr) = run(ggl()
        .args(["train", "prior", "--vae"])
        .arg(dir.path().join("novae"))
        .arg("--data")
        .arg(dir.path())
        .arg("--out")
        .arg(dir.path().join("p")));
    assert_clean_failure(&out, &stderr, "not a model folder");
}
