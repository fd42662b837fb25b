"""Open3D's screened Poisson on a point cloud, for comparison with `ggl reconstruct --sampler poisson`.

    python scripts/open3d_poisson.py SCAN.ply MESH.ply [DEPTH]

Normals as Open3D users estimate them (PCA over 30 neighbours, oriented along a spanning
tree of 30 neighbours), then `create_from_point_cloud_poisson` at DEPTH (default 8). Prints
the seconds of each stage. Needs `pip install open3d` (and, on Debian, libusb-1.0-0 and
libgomp1); ggl itself does not use it.
"""
import sys
import time

import open3d as o3d


def main():
    src, out = sys.argv[1], sys.argv[2]
    depth = int(sys.argv[3]) if len(sys.argv) > 3 else 8
    o3d.utility.set_verbosity_level(o3d.utility.VerbosityLevel.Error)
    cloud = o3d.io.read_point_cloud(src)
    t = time.time()
    cloud.estimate_normals(o3d.geometry.KDTreeSearchParamKNN(30))
    cloud.orient_normals_consistent_tangent_plane(30)
    normals_s = time.time() - t
    t = time.time()
    mesh, _ = o3d.geometry.TriangleMesh.create_from_point_cloud_poisson(cloud, depth=depth)
    poisson_s = time.time() - t
    o3d.io.write_triangle_mesh(out, mesh)
    print(f"{len(cloud.points)} points: normals {normals_s:.2f} s, poisson {poisson_s:.2f} s, "
          f"{len(mesh.triangles)} triangles, watertight {mesh.is_watertight()}")


if __name__ == "__main__":
    main()
