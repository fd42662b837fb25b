use std::path::Path;

use burn::tensor::Device;
use ggl_core::PointCloud;
use ggl_core::io::{read_mesh, write_point_cloud};
use ggl_core::math::{Point3, Vector3};
use ggl_model::denoiser::{Denoiser, DenoiserConfig};
use ggl_model::latent::LatentModel;
use ggl_model::reconstruct::{InputFrame, ReconstructConfig, Sampler, initial_latent};
use ggl_model::run::save_run;
use ggl_model::vae::Vae;
use ggl_model::vae::testing::{
    deterministic_encoder, field_median, randomise_sdf_head, shift_sdf_bias,
};

use crate::{assert_clean_failure, ggl, run, torus_scan};

/// A small untrained model folder for `cloud`: its encoder is deterministic and its field,
/// for the latent that reconstruction starts from (seed 0), has a surface through the middle of
/// the box. Enough to test the pipeline (frames, samplers, reports), not its quality.
fn model(dir: &Path, prior_tokens: usize, cloud: &Path) {
    let device = Device::flex();
    // Burn's random stream is one for the process, shared by threads: hold it while the
    // fixture draws its weights.
    let _stream = ggl_model::seeding::seeded_stream(&device, 11);
    let vc = ggl_model::vae::testing::tiny_vecset(16);
    let dc = DenoiserConfig {
        tokens: 16,
        channels: 4,
        width: 32,
        heads: 2,
        blocks: 1,
        noise_embedding: 16,
        ..Default::default()
    };
    let vae = deterministic_encoder(randomise_sdf_head(Vae::new(&vc, &device), 3));
    let lm = LatentModel {
        vae_config: vc.clone(),
        vae,
        denoiser_config: dc.clone(),
        denoiser: Denoiser::new(&dc, &device),
        device: device.clone(),
        prior_trained: true,
        encoder_points: 2048,
    };
    let cfg = ReconstructConfig {
        sampler: Sampler::Encoder,
        igr: Default::default(),
        seed: 0,
        samples: 1,
        resolution: 24,
        encoder_points: Some(2048),
        frame: InputFrame::Auto,
        partial: false,
        smooth_iterations: 0,
    };
    let u0 = initial_latent(
        &lm,
        &ggl_core::io::read_point_cloud(cloud).unwrap(),
        &cfg,
        0,
    )
    .unwrap()
    .u0;
    let median = field_median(&lm.vae, lm.vae_latent(&u0));
    save_run(&dir.join("vae"), &vc, &shift_sdf_bias(lm.vae, -median)).unwrap();
    let dc = DenoiserConfig {
        tokens: prior_tokens,
        ..dc
    };
    save_run(&dir.join("prior"), &dc, &Denoiser::new(&dc, &device)).unwrap();
}

fn shifted_scan(dir: &Path) -> std::path::PathBuf {
    let scan = torus_scan(dir);
    // Move it far from the origin: the output must come back in this frame. Keep as many
    // points as the encoder takes, so that every sample encodes the same set (the fixture's
    // field has a surface for that latent only).
    let mut c = ggl_core::io::read_point_cloud(&scan).unwrap();
    c.points.truncate(2048);
    for p in &mut c.points {
        *p += Vector3::new(5.0, 0.0, 0.0);
    }
    write_point_cloud(&scan, &c).unwrap();
    scan
}

fn reconstruct(
    input: &Path,
    output: &Path,
    model: &Path,
    extra: &[&str],
) -> (std::process::Output, String, String) {
    run(ggl()
        .args([
            "reconstruct",
            "--steps",
            "4",
            "--resolution",
            "24",
            "--input",
        ])
        .arg(input)
        .arg("--output")
        .arg(output)
        .arg("--model")
        .arg(model)
        .args(extra))
}

#[test]
fn reconstruct_writes_mesh_report_preview_and_spread() {
    let dir = tempfile::tempdir().unwrap();
    let scan = shifted_scan(dir.path());
    model(&dir.path().join("model"), 16, &scan);
    let out_mesh = dir.path().join("rec.ply");
    let json = dir.path().join("rec.json");
    let png = dir.path().join("rec.png");
    let (out, stdout, stderr) = reconstruct(
        &scan,
        &out_mesh,
        &dir.path().join("model"),
        // A tiny sigma and no guidance keep the latent at the fixture's (an untrained model's
        // field is too sensitive to its latent to keep a surface otherwise).
        &[
            "--samples",
            "2",
            "--json",
            json.to_str().unwrap(),
            "--preview",
            png.to_str().unwrap(),
            "--sigma",
            "0.0001",
            "--lr",
            "0",
        ],
    );
    assert!(out.status.success(), "{stderr}");
    assert!(stdout.contains("s/step"), "{stdout}");
    let mesh = read_mesh(&out_mesh).unwrap();
    // Watertight and manifold once welded by position, as mesh tools load it.
    let report = mesh.welded().edge_report();
    assert!(report.is_closed(), "{report:?}");
    let cx = mesh.vertices.iter().map(|v| v.x).sum::<f32>() / mesh.vertices.len() as f32;
    assert!(
        (cx - 5.0).abs() < 1.5,
        "mesh not mapped back to the input frame (mean x {cx})"
    );
    // Two samples: the preview's third panel shows the spread (each panel 320 pixels wide).
    let header = std::fs::read(&png).unwrap();
    let width = u32::from_be_bytes(header[16..20].try_into().unwrap());
    assert!(width >= 3 * 320, "preview {width} pixels wide");
    assert!(
        png.exists()
            && dir.path().join("rec-spread.ply").exists()
            && dir.path().join("rec-sample1.ply").exists()
    );
    let r: serde_json::Value = serde_json::from_slice(&std::fs::read(&json).unwrap()).unwrap();
    assert_eq!(r["seed"], 0);
    // A complete cloud far from the origin: the auto frame centres it on its box.
    assert_eq!(r["settings"]["frame"], "auto");
    assert_eq!(r["settings"]["partial"], false);
    let points = ggl_core::io::read_point_cloud(&scan).unwrap().points;
    let (lo, hi) = points.iter().fold((f32::MAX, f32::MIN), |(lo, hi), p| {
        (lo.min(p.x), hi.max(p.x))
    });
    let centre = r["frame"]["center"][0].as_f64().unwrap() as f32;
    assert!(
        (centre - 0.5 * (lo + hi)).abs() < 1e-4,
        "frame centre x {centre}, box {lo}..{hi}"
    );
    assert_eq!(r["settings"]["sampler"]["name"], "gg-langevin");
    assert_eq!(r["settings"]["sampler"]["schedule"]["kind"], "constant");
    assert_eq!(r["settings"]["sampler"]["steps"], 4);
    assert_eq!(r["preset"], "tuned");
    assert_eq!(
        r["settings"]["igr"]["lambda"].as_f64().unwrap() as f32,
        ggl_core::sampler::preset::TUNED_SPARSE.lambda
    );
    assert_eq!(r["settings"]["sampler"]["final_denoise"], false);
    assert_eq!(r["samples"].as_array().unwrap().len(), 2);
    // The spread's summary splits the first sample's vertices by whether the input covers them.
    let counted = r["spread"]["covered_vertices"].as_u64().unwrap()
        + r["spread"]["uncovered_vertices"].as_u64().unwrap();
    assert_eq!(counted as usize, mesh.vertices.len());
    assert!(r["spread"]["covered"].as_f64().unwrap() >= 0.0);
    assert!(!r["samples"][0]["loss_trace"].as_array().unwrap().is_empty());
    assert!(r["samples"][0]["timings"]["per_step_s"].as_f64().unwrap() > 0.0);
    // Same seed, same output.
    let again = dir.path().join("again.ply");
    let (out, _, stderr) = reconstruct(
        &scan,
        &again,
        &dir.path().join("model"),
        &["--sigma", "0.0001", "--lr", "0"],
    );
    assert!(out.status.success(), "{stderr}");
    assert!(
        std::fs::read(&again).unwrap() == std::fs::read(&out_mesh).unwrap(),
        "same seed, different bytes"
    );
    // The options beyond the paper, on the same near-still chain: the mesh and its report.
    let still = |name: &str, extra: &[&str]| {
        let (mesh, json) = (
            dir.path().join(format!("{name}.ply")),
            dir.path().join(format!("{name}.json")),
        );
        let mut args = vec![
            "--sigma",
            "0.0001",
            "--lr",
            "0",
            "--json",
            json.to_str().unwrap(),
        ];
        args.extend_from_slice(extra);
        let (out, _, stderr) = reconstruct(&scan, &mesh, &dir.path().join("model"), &args);
        assert!(out.status.success(), "{stderr}");
        let r: serde_json::Value = serde_json::from_slice(&std::fs::read(&json).unwrap()).unwrap();
        (mesh, r)
    };
    // The optional final denoising runs and is recorded.
    let (_, r) = still("fd", &["--final-denoise"]);
    assert_eq!(r["settings"]["sampler"]["final_denoise"], true);
    // (What it computes is tested in tests/geometry/sampler.rs: with this untrained prior and
    // sigma, it moves the latent by about sigma^2 |z|, too little to change the mesh.)
    // Smoothing keeps the triangles and moves the vertices; the report records it.
    let (sm_mesh, r) = still("smooth", &["--smooth", "5"]);
    assert_eq!(r["settings"]["smooth_iterations"], 5);
    let (raw, smooth) = (read_mesh(&again).unwrap(), read_mesh(&sm_mesh).unwrap());
    assert_eq!(raw.triangles, smooth.triangles);
    assert!(raw.vertices != smooth.vertices, "smoothing moved nothing");
    // Every sampler runs. Those that move the latent may leave this untrained field without a
    // surface: then they must say so cleanly.
    for s in ["map", "dps", "daps", "encoder"] {
        let o = dir.path().join(format!("{s}.ply"));
        let (out, _, stderr) = reconstruct(&scan, &o, &dir.path().join("model"), &["--sampler", s]);
        if s != "encoder" && !out.status.success() {
            assert_clean_failure(&out, &stderr, "no zero level set");
            assert!(!o.exists());
        } else {
            assert!(out.status.success(), "{s}: {stderr}");
            assert!(!read_mesh(&o).unwrap().triangles.is_empty());
        }
    }
}

#[test]
fn reconstruct_rejects_bad_clouds_and_models_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let m = dir.path().join("model");
    let scan = shifted_scan(dir.path());
    model(&m, 16, &scan);
    let out_mesh = dir.path().join("rec.ply");
    let few = dir.path().join("few.xyz");
    let pts: String = (0..50)
        .map(|i| format!("{} {} 0\n", i as f32 * 0.01, (i as f32).sin()))
        .collect();
    std::fs::write(&few, pts).unwrap();
    let (out, _, stderr) = reconstruct(&few, &out_mesh, &m, &[]);
    assert_clean_failure(&out, &stderr, "at least 100");
    let nan = dir.path().join("nan.xyz");
    std::fs::write(&nan, "0 0 0\nnan 1 2\n").unwrap();
    let (out, _, stderr) = reconstruct(&nan, &out_mesh, &m, &[]);
    assert_clean_failure(&out, &stderr, "non-finite");
    let empty = dir.path().join("empty.xyz");
    std::fs::write(&empty, "").unwrap();
    let (out, _, stderr) = reconstruct(&empty, &out_mesh, &m, &[]);
    assert_clean_failure(&out, &stderr, "empty.xyz");
    let cloud = dir.path().join("ok.npy");
    let pts: Vec<Point3> = (0..500)
        .map(|i| {
            Point3::new(
                (i as f32 * 0.1).sin(),
                (i as f32 * 0.37).cos(),
                (i as f32 * 0.05).sin(),
            )
        })
        .collect();
    write_point_cloud(&cloud, &PointCloud::new(pts, None).unwrap()).unwrap();
    let bad = dir.path().join("bad_model");
    model(&bad, 8, &scan);
    let (out, _, stderr) = reconstruct(&cloud, &out_mesh, &bad, &[]);
    assert_clean_failure(&out, &stderr, "do not match the VAE's");
    let (out, _, stderr) = reconstruct(&cloud, &out_mesh, &dir.path().join("nothing"), &[]);
    assert_clean_failure(&out, &stderr, "not a model folder");
    let (out, _, stderr) = run(ggl()
        .args([
            "reconstruct",
            "--schedule",
            "constant",
            "--sigma-end",
            "0.01",
            "--input",
        ])
        .arg(&cloud)
        .arg("--output")
        .arg(&out_mesh));
    assert_clean_failure(&out, &stderr, "cosine schedule only");
    let (out, _, stderr) = reconstruct(
        &cloud,
        &out_mesh,
        &m,
        &["--sampler", "map", "--final-denoise"],
    );
    assert_clean_failure(&out, &stderr, "gg-langevin sampler only");
    let (out, _, stderr) = reconstruct(&cloud, &out_mesh, &m, &["--frame", "sideways"]);
    assert_clean_failure(&out, &stderr, "sideways");
    assert!(!out_mesh.exists());
}
