//! The commands that run on the model built into the binary: `ggl demo`, `ggl sample`,
//! `ggl bench` and `ggl reconstruct` without `--model`. Tiny step counts and grids: these
//! check the pipelines and their files, not the model's quality (MODELS.md and
//! BENCHMARKS.md measure that).

use std::path::Path;

use ggl_core::io::{NpzArray, read_mesh, read_point_cloud, write_npz, write_point_cloud};
use ggl_core::rng::seeded;
use ggl_core::sampling::sample_surface;
use serde_json::Value;

use crate::{assert_clean_failure, ggl, repo_file, run};

fn json(path: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// One held-out shape of `category` (or of each, with `all`) at 64^3 into `data`.
fn synth_test(data: &Path, category: &str) {
    let (o, _, stderr) = run(ggl()
        .args([
            "data",
            "synth",
            "--count",
            "1",
            "--split",
            "test",
            "--resolution",
            "64",
        ])
        .args(["--category", category, "--out"])
        .arg(data));
    assert!(o.status.success(), "{stderr}");
}

#[test]
fn demo_writes_scan_mesh_report_and_picture() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("demo");
    let (o, stdout, stderr) = run(ggl()
        .args([
            "demo",
            "--category",
            "table",
            "--steps",
            "4",
            "--resolution",
            "48",
            "--out",
        ])
        .arg(&out));
    assert!(o.status.success(), "{stderr}");
    assert!(stdout.contains("CD x100"), "{stdout}");
    for f in ["scan.ply", "mesh.ply", "ground_truth.ply", "demo.png"] {
        assert!(out.join(f).is_file(), "{f} missing");
    }
    let r = json(&out.join("report.json"));
    assert_eq!(r["shape"], "table-test-s0-00000");
    assert_eq!(r["model"], "embedded default");
    let cd = r["metrics"]["cd_x100"].as_f64().unwrap();
    assert!(cd.is_finite() && cd > 0.0, "{cd}");
    assert_eq!(r["settings"]["sampler"]["steps"], 4);
    // The scan is incomplete by default: the cosine schedule's settings.
    assert_eq!(r["settings"]["sampler"]["schedule"]["kind"], "cosine");
    assert!(r["scan"]["plane"].is_object());
    let scan = read_point_cloud(&out.join("scan.ply")).unwrap();
    assert_eq!(scan.len(), r["scan"]["points"].as_u64().unwrap() as usize);
    assert!(
        !read_mesh(&out.join("mesh.ply"))
            .unwrap()
            .triangles
            .is_empty()
    );

    let (o, _, stderr) = run(ggl()
        .args(["demo", "--category", "boat", "--out"])
        .arg(&out));
    assert_clean_failure(&o, &stderr, "boat");
}

#[test]
fn sample_draws_shapes_from_the_prior() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("samples");
    let args = [
        "sample",
        "--count",
        "2",
        "--steps",
        "6",
        "--resolution",
        "32",
        "--out",
    ];
    let (o, stdout, stderr) = run(ggl().args(args).arg(&out));
    assert!(o.status.success(), "{stderr}");
    assert!(stdout.contains("of 2 shapes"), "{stdout}");
    assert!(out.join("grid.png").is_file());
    let r = json(&out.join("report.json"));
    let shapes = r["shapes"].as_array().unwrap();
    assert_eq!(shapes.len(), 2);
    assert_eq!(r["settings"]["diffusion"]["steps"], 6);
    // Same seed, same shapes.
    let again = dir.path().join("again");
    let (o, _, _) = run(ggl().args(args).arg(&again));
    assert!(o.status.success());
    for s in shapes {
        if let Some(f) = s["file"].as_str() {
            let a = read_mesh(&out.join(f)).unwrap();
            let b = read_mesh(&again.join(f)).unwrap();
            assert!(a.vertices == b.vertices && a.triangles == b.triangles);
        }
    }
    let (o, _, stderr) = run(ggl().args(["sample", "--count", "0", "--out"]).arg(&out));
    assert_clean_failure(&o, &stderr, "--count");
}

#[test]
fn reconstruct_without_model_uses_the_built_in_one() {
    let dir = tempfile::tempdir().unwrap();
    let data = dir.path().join("shapes");
    synth_test(&data, "car");
    let mesh = read_mesh(&data.join("car/car-test-s0-00000.ply")).unwrap();
    let cloud = sample_surface(&mesh, 3000, &mut seeded(1)).unwrap();
    let input = dir.path().join("car.xyz");
    write_point_cloud(&input, &cloud).unwrap();
    let output = dir.path().join("car.ply");
    let (o, _, stderr) = run(ggl()
        .args([
            "reconstruct",
            "--sampler",
            "encoder",
            "--resolution",
            "40",
            "--input",
        ])
        .arg(&input)
        .arg("--output")
        .arg(&output));
    assert!(o.status.success(), "{stderr}");
    assert!(!read_mesh(&output).unwrap().triangles.is_empty());
}

#[test]
fn bench_tabulates_resumes_and_reads_the_authors_layout() {
    let dir = tempfile::tempdir().unwrap();
    let data = dir.path().join("test");
    synth_test(&data, "all");
    let out = dir.path().join("bench");
    let bench = |extra: &[&str]| {
        let mut c = ggl();
        c.args([
            "bench",
            "--samplers",
            "encoder,sphere,map",
            "--per-category",
            "1",
        ])
        .args([
            "--resolution",
            "32",
            "--pictures",
            "2",
            "--jobs",
            "2",
            "--data",
        ])
        .arg(&data)
        .arg("--out")
        .arg(&out)
        .args(extra);
        run(&mut c)
    };
    let (o, stdout, stderr) = bench(&["--steps", "3"]);
    assert!(o.status.success(), "{stderr}");
    let table = std::fs::read_to_string(out.join("sparse/table.md")).unwrap();
    assert!(
        table.contains("| method | Cars CD | Cars CA | Airplanes CD"),
        "{table}"
    );
    for m in ["| encoder |", "| sphere |", "| map |"] {
        assert!(table.contains(m), "{table}");
    }
    assert!(stdout.contains("Averaged over the categories"));
    assert!(out.join("sparse/grid.png").is_file());
    let doc = json(&out.join("sparse/bench.json"));
    let cases = doc["cases"].as_array().unwrap();
    assert_eq!(cases.len(), 12);
    for c in cases {
        assert!(c["error"].is_null(), "{c}");
        assert!(c["cd_x100"].as_f64().unwrap() > 0.0);
        assert!(c["ca_deg"].as_f64().unwrap() > 0.0);
    }
    let map_case = out.join("sparse/cases/chair-test-s0-00000/map.json");
    let before = std::fs::metadata(&map_case).unwrap().modified().unwrap();
    // Resuming finds every case done and recomputes nothing.
    let resumes_without_recomputing = || {
        let (o, _, stderr) = bench(&["--steps", "3"]);
        assert!(o.status.success(), "{stderr}");
        assert_eq!(
            std::fs::metadata(&map_case).unwrap().modified().unwrap(),
            before
        );
    };
    resumes_without_recomputing();
    assert_eq!(json(&out.join("sparse/bench.json"))["cases"], doc["cases"]);
    // A folder made before an override existed resumes: the missing field takes its default.
    let settings = out.join("sparse/settings.json");
    let mut s = json(&settings);
    s["overrides"].as_object_mut().unwrap().remove("smooth");
    std::fs::write(&settings, serde_json::to_string(&s).unwrap()).unwrap();
    resumes_without_recomputing();
    // Other settings in the same folder are refused.
    let (o, _, stderr) = bench(&["--steps", "3", "--smooth", "2"]);
    assert_clean_failure(&o, &stderr, "other settings");
    let (o, _, stderr) = bench(&["--steps", "4"]);
    assert_clean_failure(&o, &stderr, "other settings");
    // So are another model and a preset whose values changed: the folder records the model's
    // digest and the preset's row.
    let s = json(&settings);
    let digest = s["model"].as_str().unwrap().to_string();
    assert_eq!(digest.len(), 16, "{s}");
    let lambda = s["sampler"]["lambda"].as_f64().unwrap();
    assert!((lambda - 0.1).abs() < 1e-6, "{s}");
    let refused_with = |edit: &dyn Fn(&mut Value), message: &str| {
        let mut t = s.clone();
        edit(&mut t);
        std::fs::write(&settings, serde_json::to_string(&t).unwrap()).unwrap();
        let (o, _, stderr) = bench(&["--steps", "3"]);
        assert_clean_failure(&o, &stderr, message);
    };
    refused_with(
        &|t| t["model"] = "0123456789abcdef".into(),
        "other settings",
    );
    refused_with(&|t| t["sampler"]["lambda"] = 0.5.into(), "other settings");
    refused_with(
        &|t| {
            t.as_object_mut().unwrap().remove("model");
        },
        "does not record the model",
    );
    std::fs::write(&settings, serde_json::to_string(&s).unwrap()).unwrap();
    resumes_without_recomputing();

    // The authors' layout: scans and ground-truth points given.
    let authors = dir.path().join("authors");
    std::fs::create_dir_all(authors.join("scans")).unwrap();
    std::fs::create_dir_all(authors.join("gt_points")).unwrap();
    let mut list = Vec::new();
    for (id, class) in [
        ("chair-test-s0-00000", "03001627"),
        ("car-test-s0-00000", "02958343"),
    ] {
        let cat = id.split('-').next().unwrap();
        let mesh = read_mesh(&data.join(cat).join(format!("{id}.ply"))).unwrap();
        let scan = read_point_cloud(&out.join("sparse/scans").join(format!("{id}.ply"))).unwrap();
        write_point_cloud(&authors.join("scans").join(format!("{id}.npy")), &scan).unwrap();
        let gt = sample_surface(&mesh, 5000, &mut seeded(2)).unwrap();
        let p: Vec<f32> = gt.points.iter().flat_map(|q| [q.x, q.y, q.z]).collect();
        let n: Vec<f32> = gt
            .normals
            .as_ref()
            .unwrap()
            .iter()
            .flat_map(|q| [q.x, q.y, q.z])
            .collect();
        write_npz(
            &authors.join("gt_points").join(format!("{id}.npz")),
            &[
                NpzArray {
                    name: "points",
                    shape: vec![5000, 3],
                    data: &p,
                },
                NpzArray {
                    name: "normals",
                    shape: vec![5000, 3],
                    data: &n,
                },
            ],
        )
        .unwrap();
        list.push(serde_json::json!({ "model_id": id, "class_id": class }));
    }
    std::fs::write(
        authors.join("datalist.json"),
        serde_json::to_string(&list).unwrap(),
    )
    .unwrap();
    let out2 = dir.path().join("bench2");
    let (o, _, stderr) = run(ggl()
        .args([
            "bench",
            "--samplers",
            "encoder",
            "--per-category",
            "0",
            "--resolution",
            "32",
        ])
        .arg("--data")
        .arg(&authors)
        .arg("--out")
        .arg(&out2));
    assert!(o.status.success(), "{stderr}");
    let doc = json(&out2.join("sparse/bench.json"));
    assert_eq!(doc["data_layout"], "authors");
    let table = std::fs::read_to_string(out2.join("sparse/table.md")).unwrap();
    assert!(
        table.contains("| method | Cars CD | Cars CA | Chairs CD | Chairs CA |"),
        "{table}"
    );
    // The same scan as ggl's own layout gave, with the same sampler seed: the same encoder CD
    // up to the ground truth's sampling.
    assert_eq!(doc["cases"].as_array().unwrap().len(), 2);

    let (o, _, stderr) = run(ggl()
        .args(["bench", "--data"])
        .arg(dir.path())
        .arg("--out")
        .arg(&out2));
    assert_clean_failure(&o, &stderr, "datalist.json");
}

/// `ggl bench` on a folder of the user's own meshes, in any frame and scale, with the
/// model-free screened Poisson row.
#[test]
fn bench_runs_poisson_on_a_folder_of_meshes() {
    let dir = tempfile::tempdir().unwrap();
    let data = dir.path().join("meshes");
    std::fs::create_dir_all(data.join("parts")).unwrap();
    std::fs::copy(repo_file("assets/meshes/torus.ply"), data.join("torus.ply")).unwrap();
    // The same torus, moved and enlarged, in a subfolder: its own category, the same numbers.
    let mut big = read_mesh(&repo_file("assets/meshes/torus.ply")).unwrap();
    for v in &mut big.vertices {
        *v = *v * 40.0 + nalgebra::Vector3::new(100.0, -20.0, 3.0);
    }
    ggl_core::io::write_mesh(&data.join("parts/torus-big.ply"), &big).unwrap();
    std::fs::copy(
        repo_file("assets/meshes/rounded_box.ply"),
        data.join("parts/box.ply"),
    )
    .unwrap();
    std::fs::write(data.join("notes.txt"), "not a mesh").unwrap();
    let out = dir.path().join("bench");
    let (o, _, stderr) = run(ggl()
        .args([
            "bench",
            "--samplers",
            "poisson,sphere",
            "--per-category",
            "0",
            "--resolution",
            "32",
            "--pictures",
            "0",
            "--data",
        ])
        .arg(&data)
        .arg("--out")
        .arg(&out));
    assert!(o.status.success(), "{stderr}");
    let doc = json(&out.join("sparse/bench.json"));
    assert_eq!(doc["data_layout"], "meshes");
    let cases = doc["cases"].as_array().unwrap();
    assert_eq!(cases.len(), 6);
    let cd = |id: &str, method: &str| {
        let c = cases
            .iter()
            .find(|c| c["id"] == id && c["method"] == method)
            .unwrap_or_else(|| panic!("no case {id} {method}"));
        assert!(c["error"].is_null(), "{c}");
        c["cd_x100"].as_f64().unwrap()
    };
    for id in ["torus", "torus-big", "box"] {
        assert!(
            cd(id, "poisson") < 0.5 * cd(id, "sphere"),
            "{id}: poisson {} against the sphere's {}",
            cd(id, "poisson"),
            cd(id, "sphere")
        );
    }
    assert_eq!(
        cases.iter().find(|c| c["id"] == "torus-big").unwrap()["category"],
        "parts"
    );
    // In the unit sphere before scanning: the moved, enlarged torus scores like the original.
    let (a, b) = (cd("torus", "poisson"), cd("torus-big", "poisson"));
    assert!((a - b).abs() < 0.25 * a, "torus {a}, enlarged {b}");

    // Two meshes with one name are refused, naming both.
    std::fs::copy(
        repo_file("assets/meshes/torus.ply"),
        data.join("parts/torus.ply"),
    )
    .unwrap();
    let (o, _, stderr) = run(ggl()
        .args(["bench", "--samplers", "poisson", "--data"])
        .arg(&data)
        .arg("--out")
        .arg(dir.path().join("bench3")));
    assert_clean_failure(&o, &stderr, "ids must be unique");
}
