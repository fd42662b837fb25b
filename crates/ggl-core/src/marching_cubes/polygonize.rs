use rayon::prelude::*;

use crate::marching_cubes::GridSpec;
use crate::math::{Point3, Real, Vector3};
use crate::shape::TriMesh;

/// Corner `c` of a cell is at offset `(c & 1, (c >> 1) & 1, (c >> 2) & 1)`.
const CORNER: [[usize; 3]; 8] = [
    [0, 0, 0],
    [1, 0, 0],
    [0, 1, 0],
    [1, 1, 0],
    [0, 0, 1],
    [1, 0, 1],
    [0, 1, 1],
    [1, 1, 1],
];

/// The 12 cell edges as (lower corner, upper corner, axis).
const EDGES: [(usize, usize, usize); 12] = [
    (0, 1, 0),
    (2, 3, 0),
    (4, 5, 0),
    (6, 7, 0),
    (0, 2, 1),
    (1, 3, 1),
    (4, 6, 1),
    (5, 7, 1),
    (0, 4, 2),
    (1, 5, 2),
    (2, 6, 2),
    (3, 7, 2),
];

/// The six faces, corners counter-clockwise seen from outside the cell.
const FACES: [[usize; 4]; 6] = [
    [0, 4, 6, 2],
    [1, 3, 7, 5],
    [0, 1, 5, 4],
    [2, 6, 7, 3],
    [0, 2, 3, 1],
    [4, 5, 7, 6],
];

const fn edge_between(a: usize, b: usize) -> usize {
    let (lo, hi) = if a < b { (a, b) } else { (b, a) };
    let mut e = 0;
    while e < 12 {
        if EDGES[e].0 == lo && EDGES[e].1 == hi {
            return e;
        }
        e += 1;
    }
    usize::MAX
}

/// For each face, the cell edge under each of its four sides (corner k to corner k+1).
const FACE_EDGES: [[usize; 4]; 6] = {
    let mut out = [[0; 4]; 6];
    let mut f = 0;
    while f < 6 {
        let mut k = 0;
        while k < 4 {
            out[f][k] = edge_between(FACES[f][k], FACES[f][(k + 1) % 4]);
            k += 1;
        }
        f += 1;
    }
    out
};

/// For each cell edge, the two faces it borders.
const EDGE_FACES: [[usize; 2]; 12] = {
    let mut out = [[usize::MAX; 2]; 12];
    let mut f = 0;
    while f < 6 {
        let mut k = 0;
        while k < 4 {
            let e = FACE_EDGES[f][k];
            if out[e][0] == usize::MAX {
                out[e][0] = f;
            } else {
                out[e][1] = f;
            }
            k += 1;
        }
        f += 1;
    }
    out
};

fn share_face(a: usize, b: usize) -> bool {
    let (fa, fb) = (EDGE_FACES[a], EDGE_FACES[b]);
    fa[0] == fb[0] || fa[0] == fb[1] || fa[1] == fb[0] || fa[1] == fb[1]
}

/// The first corner of a loop from which a fan uses no diagonal between two vertices on a
/// common cell face: such a diagonal could also be made by the neighbouring cell and give an
/// edge of four triangles. `None` when every fan has one (then the loop gets a centre vertex).
fn fan_apex(edges: &[u8]) -> Option<usize> {
    let l = edges.len();
    (0..l)
        .find(|&s| (2..l - 1).all(|k| !share_face(edges[s] as usize, edges[(s + k) % l] as usize)))
}

/// How close to a grid point, as a fraction of the edge, a vertex may lie. A value of exactly
/// zero (or one so small that the crossing rounds onto the point) would otherwise put the
/// vertices of every crossed edge at that point at one position: distinct vertices that mesh
/// tools weld on load into an edge of four triangles. Kept off the ends, the vertices of
/// different edges never coincide; the surface moves by at most this fraction of a cell.
const EDGE_MARGIN: Real = 1e-3;

/// Marks a vertex index as local to a cell layer's extra (centre) vertices.
const EXTRA: u32 = 1 << 31;

/// Trace the iso-contour of one cell with corner values `v` (none NaN, signs mixed) as
/// closed loops of cell-edge indices, oriented so that fans `(l[0], l[k+1], l[k])` face
/// towards positive values. Returns the number of loops written into `loops`.
fn cell_loops(v: &[Real; 8], loops: &mut [[u8; 12]; 4], lens: &mut [usize; 4]) -> usize {
    let inside = |c: usize| v[c] < 0.0;
    // next[e] = the edge that follows e on the contour, 255 = none.
    let mut next = [255u8; 12];
    for f in 0..6 {
        let c = FACES[f];
        // Crossings where the boundary walk leaves the inside ("out") and enters it ("in").
        let mut outs = [0usize; 2];
        let mut ins = [0usize; 2];
        let (mut no, mut ni) = (0, 0);
        for k in 0..4 {
            let (a, b) = (inside(c[k]), inside(c[(k + 1) % 4]));
            if a && !b {
                outs[no] = k;
                no += 1;
            } else if !a && b {
                ins[ni] = k;
                ni += 1;
            }
        }
        match no {
            0 => {}
            1 => next[FACE_EDGES[f][outs[0]]] = FACE_EDGES[f][ins[0]] as u8,
            _ => {
                // Four crossings: the asymptotic decider says whether the inside corners
                // connect through the face centre (saddle value below zero).
                let (a, b, cc, d) = (v[c[0]], v[c[1]], v[c[2]], v[c[3]]);
                let den = a + cc - b - d;
                let saddle = if den != 0.0 {
                    (a * cc - b * d) / den
                } else {
                    0.0
                };
                let connect_inside = saddle < 0.0;
                for &o in &outs {
                    // The crossing after `o` (counter-clockwise) closes off the outside corner
                    // between them; the one before closes off the inside corner.
                    let target = if connect_inside {
                        (o + 1) % 4
                    } else {
                        (o + 3) % 4
                    };
                    debug_assert!(ins.contains(&target));
                    next[FACE_EDGES[f][o]] = FACE_EDGES[f][target] as u8;
                }
            }
        }
    }
    let mut count = 0;
    let mut used = [false; 12];
    for start in 0..12 {
        if next[start] == 255 || used[start] {
            continue;
        }
        let mut len = 0;
        let mut e = start;
        while !used[e] {
            used[e] = true;
            loops[count][len] = e as u8;
            len += 1;
            e = next[e] as usize;
            if e == 255 {
                break;
            }
        }
        lens[count] = len;
        count += 1;
    }
    count
}

/// Crossed edges owned by the points of one z-plane: sorted keys `(j * n + i) * 3 + axis`
/// and their vertex positions.
struct PlaneVertices {
    keys: Vec<u32>,
    points: Vec<Point3>,
}

/// Extract the zero level set of `values` (one per grid point, x fastest; NaN marks a point
/// that was not evaluated, and cells touching one are skipped). Points on the grid's outer
/// faces count as outside, so a surface that reaches the box is closed there by a cap on the
/// box's face and the mesh stays watertight.
pub fn polygonize_grid(grid: &GridSpec, values: &[Real]) -> TriMesh {
    let n = grid.points_per_axis();
    assert_eq!(values.len(), n * n * n, "one value per grid point");
    let last = n - 1;
    let value = |i: usize, j: usize, k: usize| {
        let v = values[(k * n + j) * n + i];
        let border = i == 0 || j == 0 || k == 0 || i == last || j == last || k == last;
        if border { v.max(Real::MIN_POSITIVE) } else { v }
    };
    let crossed = |a: Real, b: Real| !a.is_nan() && !b.is_nan() && ((a < 0.0) != (b < 0.0));
    let lerp = |p: Point3, q: Point3, a: Real, b: Real| {
        let t = (a / (a - b)).clamp(EDGE_MARGIN, 1.0 - EDGE_MARGIN);
        p + (q - p) * t
    };

    // Pass 1: one vertex per crossed edge, owned by the edge's lower end point.
    let planes: Vec<PlaneVertices> = (0..n)
        .into_par_iter()
        .map(|k| {
            let mut pv = PlaneVertices {
                keys: Vec::new(),
                points: Vec::new(),
            };
            for j in 0..n {
                for i in 0..n {
                    let a = value(i, j, k);
                    if a.is_nan() {
                        continue;
                    }
                    let p = grid.point(i, j, k);
                    let base = ((j * n + i) * 3) as u32;
                    let nb = [(i + 1, j, k), (i, j + 1, k), (i, j, k + 1)];
                    for (axis, &(x, y, z)) in nb.iter().enumerate() {
                        if x >= n || y >= n || z >= n {
                            continue;
                        }
                        let b = value(x, y, z);
                        if crossed(a, b) {
                            pv.keys.push(base + axis as u32);
                            pv.points.push(lerp(p, grid.point(x, y, z), a, b));
                        }
                    }
                }
            }
            pv
        })
        .collect();
    let mut offsets = Vec::with_capacity(n + 1);
    let mut total = 0u32;
    for p in &planes {
        offsets.push(total);
        total += p.keys.len() as u32;
    }
    let vertex_id = |i: usize, j: usize, k: usize, axis: usize| -> u32 {
        let key = ((j * n + i) * 3 + axis) as u32;
        let plane = &planes[k];
        let idx = plane
            .keys
            .binary_search(&key)
            .expect("every crossed edge of a polygonised cell has a vertex");
        offsets[k] + idx as u32
    };

    // Pass 2: polygonise every cell layer.
    let layers: Vec<(Vec<[u32; 3]>, Vec<Point3>)> = (0..n - 1)
        .into_par_iter()
        .map(|k| {
            let mut tris = Vec::new();
            let mut extra = Vec::new();
            let mut loops = [[0u8; 12]; 4];
            let mut lens = [0usize; 4];
            for j in 0..n - 1 {
                for i in 0..n - 1 {
                    let mut v = [0.0; 8];
                    let mut neg = 0;
                    let mut nan = false;
                    for c in 0..8 {
                        let [dx, dy, dz] = CORNER[c];
                        v[c] = value(i + dx, j + dy, k + dz);
                        nan |= v[c].is_nan();
                        neg += (v[c] < 0.0) as u32;
                    }
                    if nan || neg == 0 || neg == 8 {
                        continue;
                    }
                    let count = cell_loops(&v, &mut loops, &mut lens);
                    for l in 0..count {
                        let edges = &loops[l][..lens[l]];
                        let ids: Vec<u32> = edges
                            .iter()
                            .map(|&e| {
                                let (lo, _, axis) = EDGES[e as usize];
                                let [dx, dy, dz] = CORNER[lo];
                                vertex_id(i + dx, j + dy, k + dz, axis)
                            })
                            .collect();
                        let len = ids.len();
                        match fan_apex(edges) {
                            Some(s) => {
                                for t in 1..len - 1 {
                                    tris.push([ids[s], ids[(s + t + 1) % len], ids[(s + t) % len]]);
                                }
                            }
                            None => {
                                let mut c = Vector3::zeros();
                                for &e in edges {
                                    let (lo, hi, _) = EDGES[e as usize];
                                    let p = |c: usize| {
                                        let [dx, dy, dz] = CORNER[c];
                                        grid.point(i + dx, j + dy, k + dz)
                                    };
                                    c += lerp(p(lo), p(hi), v[lo], v[hi]).coords;
                                }
                                let centre = EXTRA | extra.len() as u32;
                                extra.push(Point3::from(c / len as Real));
                                for t in 0..len {
                                    tris.push([centre, ids[(t + 1) % len], ids[t]]);
                                }
                            }
                        }
                    }
                }
            }
            (tris, extra)
        })
        .collect();

    let mut vertices: Vec<Point3> = planes.into_iter().flat_map(|p| p.points).collect();
    let mut triangles = Vec::with_capacity(layers.iter().map(|l| l.0.len()).sum());
    for (tris, extra) in layers {
        let base = vertices.len() as u32;
        triangles.extend(tris.into_iter().map(|t| {
            t.map(|v| {
                if v & EXTRA != 0 {
                    base + (v & !EXTRA)
                } else {
                    v
                }
            })
        }));
        vertices.extend(extra);
    }
    TriMesh {
        vertices,
        triangles,
    }
}
