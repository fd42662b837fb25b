use std::path::Path;

use ggl_core::io::{read_mesh, write_mesh_obj};
use ggl_core::math::{Point3, Vector3};

use crate::{assert_clean_failure, ggl, repo_file, run};

/// A chair of two overlapping closed parts: the rounded box of `assets/meshes/`, and a copy
/// at 0.4 of its size that sticks out along +y.
fn two_part_chair() -> ggl_core::TriMesh {
    let part = read_mesh(&repo_file("assets/meshes/rounded_box.ply")).unwrap();
    let h = part
        .vertices
        .iter()
        .map(|v| v.coords.amax())
        .fold(0.0f32, f32::max);
    let n = part.vertices.len() as u32;
    let mut vertices = part.vertices.clone();
    vertices.extend(
        part.vertices
            .iter()
            .map(|v| Point3::from(v.coords * 0.4 + Vector3::new(0.8 * h, h, 0.0))),
    );
    let mut triangles = part.triangles.clone();
    triangles.extend(part.triangles.iter().map(|t| t.map(|v| v + n)));
    ggl_core::TriMesh::new(vertices, triangles).unwrap()
}

/// A small Sweet Home 3D library: a chair of two overlapping boxes (lying on its side, turned
/// upright by its model rotation), a table that is an open sheet, a washbasin (no known
/// category), a stool whose model is broken, and a door.
fn library(root: &Path) {
    let catalog = "\
# a test library
id=Test#Library
name=Test catalog
license=Creative Commons Attribution 3.0 license

id#1=Test#chair1
name#1=Caf\\u00e9 chair
category#1=Kitchen
model#1=/models/chair1.obj
creator#1=Someone
modelRotation#1=1 0 0 0 0 1 0 -1 0

id#2=Test#sheet
name#2=Table
category#2=Kitchen
model#2=/models/sheet.obj
creator#2=Someone

id#3=Test#basin
name#3=Washbasin
category#3=Bathroom
model#3=/models/chair1.obj
creator#3=Someone

id#4=Test#stool
name#4=Bar stool
category#4=Kitchen
model#4=/models/missing.obj
creator#4=Someone

id#5=Test#door
name#5=Door
category#5=Doors and windows
model#5=/models/chair1.obj
doorOrWindow#5=true
";
    std::fs::create_dir_all(root.join("models")).unwrap();
    std::fs::write(root.join("PluginFurnitureCatalog.properties"), catalog).unwrap();
    write_mesh_obj(&root.join("models/chair1.obj"), &two_part_chair()).unwrap();
    std::fs::write(
        root.join("models/sheet.obj"),
        "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n",
    )
    .unwrap();
}

#[test]
fn import_files_models_by_category_with_licences_and_reasons() {
    let dir = tempfile::tempdir().unwrap();
    let lib = dir.path().join("lib");
    library(&lib);
    let out = dir.path().join("out");
    let (status, stdout, stderr) = run(ggl()
        .args(["data", "import-furniture", "--library"])
        .arg(format!("Test={}", lib.display()))
        .arg("--out")
        .arg(&out));
    assert!(status.status.success(), "{stdout}\n{stderr}");
    assert!(
        stdout.contains("imported 1, skipped 2, 2 models of no known category"),
        "{stdout}"
    );
    assert!(stderr.contains("missing.obj"), "{stderr}");
    assert!(stderr.contains("open surface"), "{stderr}");
    let mesh = read_mesh(&out.join("chair/test-chair1.ply")).unwrap();
    // Normalised to the unit sphere, and turned by the model rotation (y' = z, z' = -y).
    let r = mesh
        .vertices
        .iter()
        .map(|v| v.coords.norm())
        .fold(0.0f32, f32::max);
    assert!((r - 1.0).abs() < 1e-5, "radius {r}");
    // The small box sticks out along +y in the file, along -z once turned: the extent along z
    // is the larger one.
    let extent = |k: usize| {
        let (lo, hi) = mesh
            .vertices
            .iter()
            .fold((f32::MAX, f32::MIN), |(a, b), v| (a.min(v[k]), b.max(v[k])));
        hi - lo
    };
    assert!(
        extent(2) > extent(1) + 0.1,
        "y {} z {}",
        extent(1),
        extent(2)
    );
    let index: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("index.json")).unwrap()).unwrap();
    let model = &index["models"][0];
    assert_eq!(model["name"], "Caf\u{e9} chair");
    assert_eq!(model["license"], "Creative Commons Attribution 3.0 license");
    assert_eq!(model["collection"], "Test");
    assert_eq!(model["source"], "models/chair1.obj");
    assert_eq!(index["skipped"].as_array().unwrap().len(), 2);
    // What was imported prepares as it is.
    let (status, stdout, stderr) = run(ggl()
        .args([
            "data",
            "prepare",
            "--surface",
            "500",
            "--volume",
            "500",
            "--near",
            "500",
        ])
        .arg("--meshes")
        .arg(out.join("chair"))
        .arg("--out")
        .arg(dir.path().join("prepared")));
    assert!(status.status.success(), "{stdout}\n{stderr}");
    assert!(stdout.contains("prepared 1 of 1"), "{stdout}");
}

#[test]
fn import_rejects_a_folder_without_a_catalog() {
    let dir = tempfile::tempdir().unwrap();
    let (status, _, stderr) = run(ggl()
        .args(["data", "import-furniture", "--library"])
        .arg(format!("Test={}", dir.path().display()))
        .arg("--out")
        .arg(dir.path().join("out")));
    assert_clean_failure(&status, &stderr, "PluginFurnitureCatalog.properties");
}

#[test]
fn signs_reports_agreement_on_a_mesh() {
    let dir = tempfile::tempdir().unwrap();
    let lib = dir.path().join("lib");
    library(&lib);
    let json = dir.path().join("signs.json");
    let (status, stdout, stderr) = run(ggl()
        .args(["data", "signs", "--volume", "500", "--near", "500"])
        .arg(lib.join("models/chair1.obj"))
        .arg("--json")
        .arg(&json));
    assert!(status.status.success(), "{stdout}\n{stderr}");
    assert!(stdout.contains("winding-number"), "{stdout}");
    let doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let check = &doc["meshes"][0]["check"];
    assert_eq!(check["components"], 2);
    assert!(
        check["default"]["volume"].as_f64().unwrap() > 0.99,
        "{check}"
    );
}
