"""How well estimated normals are oriented: the share of points whose normal points the way
the true surface's does, for ggl's orientation and for Open3D's, on the same scans.

    GGL=target/release/ggl python scripts/orientation_vs_truth.py SCANS_DIR MESHES_DIR [PENALTY[:VIEWS] ...]

SCANS_DIR holds scans `<id>.ply` (e.g. runs/bench/out/sparse/scans after `ggl bench`),
MESHES_DIR the ground truth `<category>/<id>.ply` (the `ggl data synth` folder). For each
scan: ggl's normals by `ggl normals --off-plane-penalty PENALTY --visibility-views VIEWS` at
each setting (VIEWS 0 when left out; default 0:0, 1:0 and 1:64), Open3D 0.20's `estimate_normals(KNN 30)` and
`orient_normals_consistent_tangent_plane(30)`; the true normal of a point is that of the
nearest triangle of the mesh. A whole flipped cloud counts as agreeing (Poisson flips an
inward field). Prints one line per scan and the means. Needs open3d (see
scripts/open3d_poisson.py); ggl itself does not use it.
"""
import glob
import os
import subprocess
import sys
import tempfile

import numpy as np
import open3d as o3d


def true_normals(mesh_path, points):
    mesh = o3d.t.geometry.TriangleMesh.from_legacy(o3d.io.read_triangle_mesh(mesh_path))
    scene = o3d.t.geometry.RaycastingScene()
    scene.add_triangles(mesh)
    hit = scene.compute_closest_points(o3d.core.Tensor(points.astype(np.float32)))
    return hit["primitive_normals"].numpy()


def agreement(normals, truth):
    f = float(((normals * truth).sum(1) > 0).mean())
    return max(f, 1.0 - f)


def main():
    scans, meshes = sys.argv[1], sys.argv[2]
    settings = [a if ":" in a else a + ":0" for a in sys.argv[3:]] or ["0:0", "1:0", "1:64"]
    o3d.utility.set_verbosity_level(o3d.utility.VerbosityLevel.Error)
    ggl = os.environ.get("GGL", os.path.join("target", "release", "ggl"))
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for scan in sorted(glob.glob(os.path.join(scans, "*.ply"))):
            sid = os.path.basename(scan)[:-4]
            cloud = o3d.io.read_point_cloud(scan)
            points = np.asarray(cloud.points)
            truth = true_normals(os.path.join(meshes, sid.split("-")[0], sid + ".ply"), points)
            row = []
            for setting in settings:
                p, views = setting.split(":")
                out = os.path.join(tmp, f"{sid}-{p}-{views}.ply")
                subprocess.run([ggl, "normals", "--input", scan, "--output", out,
                                "--off-plane-penalty", p, "--visibility-views", views],
                               check=True, stdout=subprocess.DEVNULL)
                ours = o3d.io.read_point_cloud(out)
                assert np.allclose(np.asarray(ours.points), points, atol=1e-5)
                row.append(agreement(np.asarray(ours.normals), truth))
            cloud.estimate_normals(o3d.geometry.KDTreeSearchParamKNN(30))
            cloud.orient_normals_consistent_tangent_plane(30)
            row.append(agreement(np.asarray(cloud.normals), truth))
            rows.append(row)
            print(sid, len(points), " ".join(f"{v:.3f}" for v in row))
    names = [f"ggl penalty {s.replace(':', ' views ')}" for s in settings] + ["open3d"]
    means = np.mean(rows, axis=0)
    print("mean over", len(rows), "scans:", ", ".join(f"{n} {m:.3f}" for n, m in zip(names, means)))


if __name__ == "__main__":
    main()
