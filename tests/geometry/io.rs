use std::path::Path;

use ggl_core::io::{
    PlyEncoding, Shape, read_mesh, read_point_cloud, read_shape, write_atomically, write_mesh,
    write_mesh_ply, write_point_cloud, write_point_cloud_ply,
};
use ggl_core::math::{Point3, Vector3};
use ggl_core::{PointCloud, TriMesh};

use crate::shapes::torus_mesh;

fn cloud() -> PointCloud {
    let p: Vec<Point3> = (0..100)
        .map(|i| Point3::new(i as f32 * 0.1, (i as f32).sin(), -1.5))
        .collect();
    let n: Vec<Vector3> = (0..100)
        .map(|i| Vector3::new(0.0, (i as f32).cos(), 1.0))
        .collect();
    PointCloud::new(p, Some(n)).unwrap()
}

#[test]
fn ply_round_trips_in_every_encoding() {
    let dir = tempfile::tempdir().unwrap();
    let mesh = torus_mesh(0.5, 0.2, 16);
    for enc in [
        PlyEncoding::Ascii,
        PlyEncoding::BinaryLittleEndian,
        PlyEncoding::BinaryBigEndian,
    ] {
        let path = dir.path().join(format!("{enc:?}.ply"));
        write_mesh_ply(&path, &mesh, enc).unwrap();
        let back = read_mesh(&path).unwrap();
        assert_eq!(back.triangles, mesh.triangles, "{enc:?}");
        for (a, b) in back.vertices.iter().zip(&mesh.vertices) {
            assert!((a - b).norm() < 1e-6, "{enc:?}");
        }
        let cpath = dir.path().join(format!("{enc:?}-cloud.ply"));
        write_point_cloud_ply(&cpath, &cloud(), enc).unwrap();
        let c = read_point_cloud(&cpath).unwrap();
        assert_eq!(c.len(), 100);
        assert!((c.normals.unwrap()[7] - cloud().normals.unwrap()[7]).norm() < 1e-6);
    }
}

#[test]
fn ply_polygons_with_vertex_index_are_triangulated() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("quad.ply");
    std::fs::write(
        &path,
        "ply\nformat ascii 1.0\nelement vertex 5\nproperty double x\nproperty double y\nproperty double z\n\
         element face 2\nproperty list uchar uint vertex_index\nend_header\n\
         0 0 0\n1 0 0\n1 1 0\n0 1 0\n0.5 0.5 1\n4 0 1 2 3\n3 0 1 4\n",
    )
    .unwrap();
    let m = read_mesh(&path).unwrap();
    assert_eq!(m.triangles, vec![[0, 1, 2], [0, 2, 3], [0, 1, 4]]);
}

#[test]
fn obj_xyz_and_npy_round_trip() {
    let dir = tempfile::tempdir().unwrap();
    let mesh = torus_mesh(0.5, 0.2, 12);
    let obj = dir.path().join("m.obj");
    write_mesh(&obj, &mesh).unwrap();
    let back = read_mesh(&obj).unwrap();
    assert_eq!(back.triangles.len(), mesh.triangles.len());
    assert!(matches!(read_shape(&obj).unwrap(), Shape::Mesh(_)));
    for ext in ["xyz", "npy", "ply"] {
        let p = dir.path().join(format!("c.{ext}"));
        write_point_cloud(&p, &cloud()).unwrap();
        let c = read_point_cloud(&p).unwrap();
        assert_eq!(c.len(), 100, "{ext}");
        assert!((c.points[42] - cloud().points[42]).norm() < 1e-5, "{ext}");
        assert!(c.normals.is_some(), "{ext}");
    }
}

#[test]
fn npy_f64_is_read() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("pts.npy");
    let data: Vec<f64> = (0..30).map(|i| i as f64 * 0.5).collect();
    let mut bytes = Vec::new();
    {
        use npyz::WriterBuilder;
        let mut w = npyz::WriteOptions::<f64>::new()
            .default_dtype()
            .shape(&[10, 3])
            .writer(&mut bytes)
            .begin_nd()
            .unwrap();
        w.extend(data.iter().copied()).unwrap();
        w.finish().unwrap();
    }
    std::fs::write(&p, bytes).unwrap();
    let c = read_point_cloud(&p).unwrap();
    assert_eq!(c.len(), 10);
    assert_eq!(c.points[1], Point3::new(1.5, 2.0, 2.5));
}

fn error_of(path: &Path) -> String {
    let e = read_shape(path).unwrap_err().to_string();
    assert!(
        e.contains(&path.display().to_string()),
        "error does not name the file: {e}"
    );
    e
}

#[test]
fn bad_files_give_errors_that_name_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let write = |name: &str, bytes: &[u8]| {
        let p = d.join(name);
        std::fs::write(&p, bytes).unwrap();
        p
    };
    assert!(error_of(&write("empty.ply", b"")).contains("empty"));
    assert!(error_of(&write("junk.ply", b"this is not a ply file\n")).contains("not a valid PLY"));
    let header = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n";
    let e = error_of(&write(
        "range.ply",
        format!("{header}0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n").as_bytes(),
    ));
    assert!(e.contains("face 0 refers to vertex 7"), "{e}");
    // NaN can only be stored in binary PLY.
    let nan_mesh = TriMesh {
        vertices: vec![
            Point3::origin(),
            Point3::new(f32::NAN, 0.0, 0.0),
            Point3::new(0.0, 1.0, 0.0),
        ],
        triangles: vec![[0, 1, 2]],
    };
    let nan_path = d.join("nan.ply");
    write_mesh_ply(&nan_path, &nan_mesh, PlyEncoding::BinaryBigEndian).unwrap();
    let e = error_of(&nan_path);
    assert!(e.contains("vertex 1 has a non-finite coordinate"), "{e}");
    let e = error_of(&write("inf.xyz", b"0 0 0\n1 inf 0\n"));
    assert!(e.contains("non-finite"), "{e}");
    let e = error_of(&write(
        "short.ply",
        format!("{header}0 0 0\n1 0 0\n").as_bytes(),
    ));
    assert!(e.contains("truncated"), "{e}");
    // A binary file cut in the middle.
    let full = d.join("full.ply");
    write_mesh_ply(
        &full,
        &torus_mesh(0.5, 0.2, 12),
        PlyEncoding::BinaryLittleEndian,
    )
    .unwrap();
    let bytes = std::fs::read(&full).unwrap();
    let e = error_of(&write("cut.ply", &bytes[..bytes.len() / 2]));
    assert!(e.contains("truncated"), "{e}");
    assert!(error_of(&write("cols.xyz", b"0 0 0\n1 2\n")).contains("line 2"));
    assert!(error_of(&write("bad.npy", b"\x93NUMPY garbage")).contains("not a valid .npy"));
    assert!(error_of(&write("empty.obj", b"")).contains("empty"));
    let e = error_of(&write("range.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n"));
    assert!(e.contains("OBJ") || e.contains("refers to vertex"), "{e}");
    let e = read_mesh(&d.join("missing.ply")).unwrap_err().to_string();
    assert!(e.contains("missing.ply"), "{e}");
    let e = read_point_cloud(&write("cloud.abc", b"1 2 3"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("unsupported file type"), "{e}");
}

#[test]
fn a_failed_write_leaves_nothing_behind() {
    let dir = tempfile::tempdir().unwrap();
    let target = dir.path().join("out.ply");
    let r = write_atomically(&target, |w| {
        use std::io::Write;
        w.write_all(b"half a file")?;
        Err(std::io::Error::other("disk on fire"))
    });
    assert!(r.is_err());
    assert!(!target.exists());
    assert_eq!(
        std::fs::read_dir(dir.path()).unwrap().count(),
        0,
        "temporary file left behind"
    );
    // Writing into a folder that does not exist fails cleanly too.
    let mesh = TriMesh::new(vec![Point3::origin(); 3], vec![[0, 1, 2]]).unwrap();
    assert!(write_mesh(&dir.path().join("no/such/dir/m.ply"), &mesh).is_err());
}
