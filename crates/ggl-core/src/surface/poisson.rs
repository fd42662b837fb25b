//! Screened Poisson surface reconstruction of a bare point cloud (Kazhdan and Hoppe 2013): the
//! classical method a user with a scan and no learned model reaches for, as in Open3D,
//! MeshLab and CGAL.
//!
//! Normals are estimated and oriented from the points ([`crate::surface::normals`]) unless the
//! cloud carries them. The indicator function is solved coarse to fine: densely on a grid of
//! `2^coarse_depth` cells, then on each finer grid (up to `2^depth` cells across the box) only
//! on the nodes within a few cells of a sample, the rest held at the coarser solution, which
//! is the adaptivity an octree gives. The surface is the level set at the function's mean
//! over the samples, meshed by marching cubes on the finest grid (watertight: the box's faces
//! close it). Optionally the parts far from any sample are trimmed, as Open3D users do with
//! its density output.

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::marching_cubes::{GridSpec, polygonize_grid};
use crate::math::{Point3, Real, Vector3};
use crate::metrics::NearestNeighbors;
use crate::shape::{PointCloud, TriMesh};
use crate::surface::normals::{check_cloud, estimate_normals, knn_graph, orient_normals};
use crate::surface::poisson_level::{Lattice, Samples, System};
use crate::surface::visibility::{VisibilityConfig, flip_by_visibility, median_spacing};

/// What the indicator function does at the faces of the box (PoissonRecon's `--bType`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
#[serde(rename_all = "kebab-case")]
pub enum PoissonBoundary {
    /// The faces are outside: the function is held there at the outside value (+1/2, the
    /// samples being at 0 and the inside at -1/2; -1/2 when the normals point inward on the
    /// whole). Where the points leave a region open (the underside of a table a scan does not
    /// see), the surface closes it inside the box instead of running out to the box's faces.
    #[default]
    Dirichlet,
    /// The function's normal derivative is zero at the faces (free values there): a surface
    /// whose normals disagree in an open region may reach the box, where marching cubes caps
    /// it with the box's faces.
    Neumann,
}

/// The settings of [`poisson_reconstruct`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PoissonConfig {
    /// The finest grid has `2^depth` cells across the box (Open3D's and PoissonRecon's
    /// `depth`). Default 8; at most 9.
    pub depth: usize,
    /// The box is this many times the points' largest extent, about their bounding box's
    /// centre (Open3D's `scale`). Default 1.1.
    pub scale: Real,
    /// Weight of the screening term, which pulls the surface to the samples (PoissonRecon's
    /// point weight); 0 is unscreened Poisson. Default 4.
    pub screening: Real,
    /// Neighbours of each point for its normal, its orientation and the area it stands for.
    /// Default 30.
    pub neighbors: usize,
    /// Penalty on an edge of the orientation's spanning tree whose neighbour lies off the
    /// tangent planes ([`crate::surface::normals::orient_normals`]): it keeps the two sides
    /// of a thin part from taking each other's orientation. 0 is Hoppe's weight alone.
    /// Default 1.
    pub off_plane_penalty: Real,
    /// The orientation's views from around the cloud, which flip estimated normals seen from
    /// their other side ([`crate::surface::visibility::flip_by_visibility`]; `views` 0 turns
    /// it off). Default 64 views.
    pub visibility: VisibilityConfig,
    /// Use the cloud's own normals where it has them, as they are. Default true.
    pub use_input_normals: bool,
    /// Remove the mesh's vertices whose sample density is below this quantile of all
    /// vertices' densities (0 keeps the whole, watertight surface; Open3D users often take
    /// 0.01 to 0.1). Default 0.
    pub trim_quantile: Real,
    /// What the function does at the box's faces. Default Dirichlet.
    pub boundary: PoissonBoundary,
    /// The dense grid's depth before the band-limited ones. Default 5.
    pub coarse_depth: usize,
    /// Nodes within this many cells of a sample are solved at each finer depth. Default 3.
    pub band: usize,
    /// Conjugate-gradient iterations at most per depth. Default 200.
    pub max_iterations: usize,
    /// Relative residual at which a depth is solved. Default 1e-4.
    pub tolerance: Real,
}

impl Default for PoissonConfig {
    fn default() -> Self {
        PoissonConfig {
            depth: 8,
            scale: 1.1,
            screening: 4.0,
            neighbors: 30,
            off_plane_penalty: 1.0,
            visibility: VisibilityConfig::default(),
            use_input_normals: true,
            trim_quantile: 0.0,
            boundary: PoissonBoundary::Dirichlet,
            coarse_depth: 5,
            band: 3,
            max_iterations: 200,
            tolerance: 1e-4,
        }
    }
}

impl PoissonConfig {
    /// Check the settings.
    pub fn validate(&self) -> Result<()> {
        let bad = |m: String| Err(Error::InvalidArgument(m));
        if !(2..=9).contains(&self.depth) {
            return bad(format!("Poisson depth must be 2 to 9, got {}", self.depth));
        }
        if !(self.scale >= 1.0 && self.scale.is_finite()) {
            return bad(format!(
                "Poisson scale must be at least 1, got {}",
                self.scale
            ));
        }
        if !(self.screening >= 0.0 && self.screening.is_finite()) {
            return bad(format!("screening must be >= 0, got {}", self.screening));
        }
        if self.neighbors < 3 {
            return bad(format!(
                "neighbors must be at least 3, got {}",
                self.neighbors
            ));
        }
        if !(self.off_plane_penalty >= 0.0 && self.off_plane_penalty.is_finite()) {
            return bad(format!(
                "the off-plane penalty must be >= 0, got {}",
                self.off_plane_penalty
            ));
        }
        self.visibility.validate()?;
        if !(0.0..1.0).contains(&self.trim_quantile) {
            return bad(format!(
                "the trim quantile must be in [0, 1), got {}",
                self.trim_quantile
            ));
        }
        if self.band == 0 || self.max_iterations == 0 || self.tolerance.is_nan() {
            return bad("band and iterations must be at least 1".into());
        }
        Ok(())
    }
}

/// What [`poisson_reconstruct`] did besides the mesh.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PoissonReport {
    /// Whether the normals were estimated (true) or the cloud's own.
    pub estimated_normals: bool,
    /// Per depth: the depth, nodes solved, conjugate-gradient iterations.
    pub levels: Vec<(usize, usize, usize)>,
    /// Vertices removed by the trim.
    pub trimmed_vertices: usize,
    /// Whether the normals pointed inward on the whole, so that the function was flipped.
    pub flipped: bool,
}

/// A surface through the points of `cloud` by screened Poisson reconstruction, in the cloud's
/// own frame. Errors on too few points (fewer than `neighbors + 1`), non-finite ones, or a
/// cloud that is a single point, a line or a plane.
pub fn poisson_reconstruct(
    cloud: &PointCloud,
    config: &PoissonConfig,
) -> Result<(TriMesh, PoissonReport)> {
    config.validate()?;
    let points = &cloud.points;
    check_cloud(points, config.neighbors + 1)?;
    let graph = knn_graph(points, config.neighbors)?;
    let (normals, estimated) = match (&cloud.normals, config.use_input_normals) {
        (Some(n), true) => (normalized(n)?, false),
        _ => {
            let mut n = estimate_normals(points, &graph);
            orient_normals(points, &mut n, &graph, config.off_plane_penalty);
            flip_by_visibility(points, &mut n, median_spacing(&graph), &config.visibility)?;
            (n, true)
        }
    };
    // The area each sample stands for: a disc reaching its k-th neighbour, shared by k.
    let k = config.neighbors as Real;
    let areas: Vec<Real> = graph
        .iter()
        .map(|nbrs| {
            let r = nbrs.last().map_or(0.0, |&(_, d)| d);
            std::f32::consts::PI * r * r / k
        })
        .collect();
    let samples = Samples {
        points,
        normals: &normals,
        areas: &areas,
    };

    let (lo, hi) = bounds(points);
    let centre = Point3::from((lo.coords + hi.coords) / 2.0);
    let extent = (0..3).map(|a| hi[a] - lo[a]).fold(0.0, Real::max) * config.scale;
    let origin = centre - Vector3::repeat(extent / 2.0);
    let lattice = |d: usize| Lattice {
        n: (1 << d) + 1,
        h: extent / (1 << d) as Real,
        origin,
    };

    let coarse = config.coarse_depth.clamp(2, config.depth);
    let mut levels = Vec::new();
    let mut x: Vec<Real> = Vec::new();
    for d in coarse..=config.depth {
        let lat = lattice(d);
        let system = System::assemble(lat, &samples, config.screening);
        let active: Vec<u32> = if d == coarse {
            x = vec![0.0; lat.n.pow(3)];
            (0..lat.n.pow(3) as u32).collect()
        } else {
            x = prolong(&x, lat.n);
            band_nodes(&lat, points, config.band)
        };
        let mut it = system.solve(&mut x, &active, config.tolerance, config.max_iterations);
        if d == coarse && config.boundary == PoissonBoundary::Dirichlet {
            it += hold_faces_outside(&system, &mut x, config);
        }
        levels.push((d, active.len(), it));
    }
    let fine = lattice(config.depth);
    // The level set through the samples: the function's mean there (PoissonRecon's iso-value).
    let at: Vec<Real> = points
        .iter()
        .filter_map(|p| fine.interpolate(&x, p))
        .collect();
    let iso = at.iter().map(|&v| v as f64).sum::<f64>() / at.len().max(1) as f64;
    // Outward normals make the function rise outward: negative inside, as marching cubes
    // takes. Where the orientation came out inward on the whole, the far field (the box's
    // faces, which are outside whatever the shape) lies below the level: flip the function.
    let sign = if border_mean(&x, fine.n) < iso {
        -1.0
    } else {
        1.0
    };
    let values: Vec<Real> = x.iter().map(|&v| sign * (v - iso as Real)).collect();
    let grid = GridSpec {
        resolution: fine.n - 1,
        min: origin,
        max: origin + Vector3::repeat(extent),
    };
    let mesh = polygonize_grid(&grid, &values);
    if mesh.triangles.is_empty() {
        return Err(Error::InvalidGeometry(
            "screened Poisson found no surface in the points (are the normals consistent?)".into(),
        ));
    }
    let (mesh, trimmed) = if config.trim_quantile > 0.0 {
        trim(&mesh, points, config.trim_quantile)?
    } else {
        (mesh, 0)
    };
    Ok((
        mesh,
        PoissonReport {
            estimated_normals: estimated,
            levels,
            trimmed_vertices: trimmed,
            flipped: sign < 0.0,
        },
    ))
}

fn normalized(n: &[Vector3]) -> Result<Vec<Vector3>> {
    n.iter()
        .enumerate()
        .map(|(i, v)| {
            let len = v.norm();
            if len.is_finite() && len > 0.0 {
                Ok(v / len)
            } else {
                Err(Error::InvalidGeometry(format!(
                    "normal {i} is zero or not finite"
                )))
            }
        })
        .collect()
}

/// Dirichlet boundary on the dense level, solved first with free faces (`x`): the faces take the
/// outside value, +1/2 or -1/2 by the sign of the free solution's median there (which side the
/// normals made outside), and the interior is solved again. The finer levels' bands stay
/// inside the box's margin, so they keep the faces where this sets them. Returns the
/// iterations made.
fn hold_faces_outside(system: &System, x: &mut [Real], config: &PoissonConfig) -> usize {
    let n = system.lattice.n;
    let mut faces: Vec<Real> = (0..x.len())
        .filter(|&c| on_face(c, n))
        .map(|c| x[c])
        .collect();
    let mid = faces.len() / 2;
    let (_, median, _) = faces.select_nth_unstable_by(mid, |a, b| a.total_cmp(b));
    let outside = if *median < 0.0 { -0.5 } else { 0.5 };
    let mut interior = Vec::with_capacity(x.len());
    for (c, v) in x.iter_mut().enumerate() {
        if on_face(c, n) {
            *v = outside;
        } else {
            interior.push(c as u32);
        }
    }
    system.solve(x, &interior, config.tolerance, config.max_iterations)
}

/// The mean of a node function over the nodes on the faces of its grid of `n^3` nodes.
fn border_mean(x: &[Real], n: usize) -> f64 {
    let (mut sum, mut count) = (0f64, 0usize);
    for (c, &v) in x.iter().enumerate() {
        if on_face(c, n) {
            sum += v as f64;
            count += 1;
        }
    }
    sum / count.max(1) as f64
}

/// Whether node `c` of a grid of `n^3` nodes lies on one of the grid's faces.
fn on_face(c: usize, n: usize) -> bool {
    let (i, j, k) = (c % n, (c / n) % n, c / (n * n));
    [i, j, k].iter().any(|&v| v == 0 || v == n - 1)
}

fn bounds(points: &[Point3]) -> (Point3, Point3) {
    let mut lo = points[0];
    let mut hi = points[0];
    for p in points {
        for a in 0..3 {
            lo[a] = lo[a].min(p[a]);
            hi[a] = hi[a].max(p[a]);
        }
    }
    (lo, hi)
}

/// Trilinear prolongation of a node function from `(n + 1) / 2` to `n` nodes per axis.
fn prolong(coarse: &[Real], n: usize) -> Vec<Real> {
    let m = n.div_ceil(2);
    let at = |i: usize, j: usize, k: usize| coarse[(k * m + j) * m + i];
    let mut out = vec![0.0; n * n * n];
    use rayon::prelude::*;
    out.par_chunks_mut(n * n)
        .enumerate()
        .for_each(|(k, plane)| {
            for j in 0..n {
                for i in 0..n {
                    let mut s = 0.0;
                    let mut c = 0.0;
                    for &kk in &[k / 2, k.div_ceil(2)] {
                        for &jj in &[j / 2, j.div_ceil(2)] {
                            for &ii in &[i / 2, i.div_ceil(2)] {
                                s += at(ii, jj, kk);
                                c += 1.0;
                            }
                        }
                    }
                    plane[j * n + i] = s / c;
                }
            }
        });
    out
}

/// The nodes within `band` cells (per axis) of a sample, sorted.
fn band_nodes(lat: &Lattice, points: &[Point3], band: usize) -> Vec<u32> {
    let n = lat.n;
    let mut mark = vec![false; n * n * n];
    let b = band as i64;
    for p in points {
        let c: Vec<i64> = (0..3)
            .map(|a| ((p[a] - lat.origin[a]) / lat.h).floor() as i64)
            .collect();
        let range = |v: i64| (v - b + 1).max(0)..=(v + b).min(n as i64 - 1);
        for k in range(c[2]) {
            for j in range(c[1]) {
                for i in range(c[0]) {
                    mark[lat.index(i as usize, j as usize, k as usize)] = true;
                }
            }
        }
    }
    (0..mark.len() as u32)
        .filter(|&i| mark[i as usize])
        .collect()
}

/// Remove the vertices whose sample density (the inverse cube of the distance to their 8th
/// nearest sample) is below the `q` quantile, with their triangles and unused vertices.
fn trim(mesh: &TriMesh, points: &[Point3], q: Real) -> Result<(TriMesh, usize)> {
    use rayon::prelude::*;
    let nn = NearestNeighbors::new(points)?;
    let reach: Vec<Real> = mesh
        .vertices
        .par_iter()
        .map(|v| {
            nn.nearest_k(v, 8)
                .last()
                .map_or(Real::INFINITY, |&(_, d)| d)
        })
        .collect();
    let mut sorted = reach.clone();
    sorted.sort_by(|a, b| b.total_cmp(a));
    // Low density is a long reach: keep the vertices below the (1 - q) quantile of reach.
    let cut = sorted[((q * sorted.len() as Real) as usize).min(sorted.len() - 1)];
    let keep: Vec<bool> = reach.iter().map(|&r| r < cut).collect();
    let mut map = vec![u32::MAX; mesh.vertices.len()];
    let mut vertices = Vec::new();
    let mut triangles = Vec::new();
    for t in &mesh.triangles {
        if t.iter().all(|&i| keep[i as usize]) {
            let mut out = [0u32; 3];
            for (o, &i) in out.iter_mut().zip(t) {
                if map[i as usize] == u32::MAX {
                    map[i as usize] = vertices.len() as u32;
                    vertices.push(mesh.vertices[i as usize]);
                }
                *o = map[i as usize];
            }
            triangles.push(out);
        }
    }
    let removed = mesh.vertices.len() - vertices.len();
    if triangles.is_empty() {
        return Err(Error::InvalidGeometry(format!(
            "trimming at the {q} density quantile leaves no surface"
        )));
    }
    Ok((TriMesh::new(vertices, triangles)?, removed))
}
