use std::path::{Path, PathBuf};

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::bounding_volume::Aabb;
use crate::dataset::TrainingSample;
use crate::error::{Error, Result};
use crate::io::{is_mesh_file, read_mesh};
use crate::math::{Point3, Real};
use crate::query::MeshSdf;
use crate::rng::{derive_seed, seeded};
use crate::sampling::{
    NarrowSampling, NarrowSide, SurfaceSampler, sample_narrow_near_surface, sample_near_surface,
    sample_uniform_box,
};
use crate::shape::TriMesh;

/// How many training points of each kind to make per mesh.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct PrepareConfig {
    /// Surface points (with normals). Training draws its 2048 input points from these.
    /// Default 32768.
    pub surface: usize,
    /// Uniform points in `[-1, 1]^3` with their signed distance. Default 32768.
    pub volume: usize,
    /// Near-surface points with their signed distance. Default 32768.
    pub near: usize,
    /// Standard deviation (per axis, unit-sphere frame) of the near-surface offsets.
    /// Default 0.01.
    pub near_std: Real,
    /// Base seed; each mesh gets its own stream, derived from this and its file name.
    pub seed: u64,
    /// Points in the narrow gaps between parts (between a chair's slats, its legs and
    /// stretchers), just outside the surface; drawn after the points above, so that those do
    /// not depend on it. Default 0: none.
    #[serde(default)]
    pub gap: usize,
    /// Points in the thin parts (slats, legs, thin plates), just inside the surface; drawn
    /// after the gap points. Default 0: none.
    #[serde(default)]
    pub thin: usize,
    /// Standard deviation of the gap and thin-part points' offsets. Default 0.02.
    #[serde(default = "default_narrow_std")]
    pub narrow_std: Real,
    /// A gap or part narrower than about twice this counts
    /// ([`crate::sampling::is_narrow_at`]). Default 0.04 (in the unit-sphere frame).
    #[serde(default = "default_narrow_radius")]
    pub narrow_radius: Real,
}

fn default_narrow_std() -> Real {
    0.02
}

fn default_narrow_radius() -> Real {
    0.04
}

/// Candidates drawn per gap or thin-part point asked for before a mesh's search ends.
const NARROW_TRIES_PER_POINT: usize = 16;

impl Default for PrepareConfig {
    fn default() -> Self {
        PrepareConfig {
            surface: 32_768,
            volume: 32_768,
            near: 32_768,
            near_std: 0.01,
            seed: 0,
            gap: 0,
            thin: 0,
            narrow_std: default_narrow_std(),
            narrow_radius: default_narrow_radius(),
        }
    }
}

/// Make one mesh's training sample (the mesh in any frame; it is normalised here).
pub fn prepare_mesh(mesh: &TriMesh, config: &PrepareConfig, seed: u64) -> Result<TrainingSample> {
    if config.surface == 0 || config.volume == 0 || config.near == 0 {
        return Err(Error::InvalidArgument(
            "surface, volume and near counts must be positive".into(),
        ));
    }
    let (unit, normalization) = mesh.normalized()?;
    let sdf = MeshSdf::new(&unit)?;
    let sampler = SurfaceSampler::new(&unit)?;
    let mut rng = seeded(seed);
    let surface = sampler.sample(config.surface, &mut rng);
    let box_ = Aabb::new(Point3::new(-1.0, -1.0, -1.0), Point3::new(1.0, 1.0, 1.0));
    let volume_points = sample_uniform_box(&box_, config.volume, &mut rng);
    let near_points = sample_near_surface(&sampler, config.near, config.near_std, &mut rng)?;
    let volume_sdf = sdf.signed_distances(&volume_points);
    let near_sdf = sdf.signed_distances(&near_points);
    let mut narrow = |side: NarrowSide, n: usize| -> Result<(Vec<Point3>, Vec<Real>)> {
        if n == 0 {
            return Ok((Vec::new(), Vec::new()));
        }
        let config = NarrowSampling {
            side,
            std: config.narrow_std,
            radius: config.narrow_radius,
            tries_per_point: NARROW_TRIES_PER_POINT,
        };
        let points = sample_narrow_near_surface(&sampler, &sdf, n, &config, &mut rng)?;
        let distances = sdf.signed_distances(&points);
        Ok((points, distances))
    };
    let (gap_points, gap_sdf) = narrow(NarrowSide::Outside, config.gap)?;
    let (thin_points, thin_sdf) = narrow(NarrowSide::Inside, config.thin)?;
    Ok(TrainingSample {
        surface_points: surface.points,
        surface_normals: surface.normals.unwrap_or_default(),
        volume_points,
        volume_sdf,
        near_points,
        near_sdf,
        gap_points,
        gap_sdf,
        thin_points,
        thin_sdf,
        normalization,
    })
}

/// The mesh files (PLY, OBJ) directly inside `dir`, sorted by name.
pub fn list_mesh_files(dir: &Path) -> Result<Vec<PathBuf>> {
    let entries = std::fs::read_dir(dir).map_err(|e| Error::io(dir, e))?;
    let mut files = Vec::new();
    for entry in entries {
        let path = entry.map_err(|e| Error::io(dir, e))?.path();
        if path.is_file() && is_mesh_file(&path) {
            files.push(path);
        }
    }
    files.sort();
    Ok(files)
}

/// What happened to one mesh of [`prepare_directory`].
#[derive(Debug)]
pub struct PrepareOutcome {
    /// The mesh file.
    pub input: PathBuf,
    /// The `.npz` written, or why none was.
    pub result: Result<PathBuf>,
}

/// Prepare every mesh file of `meshes` into `out/<stem>.npz`, in parallel. A mesh that fails
/// is reported in its outcome and the others still finish. `on_done` is called once per mesh.
pub fn prepare_directory(
    meshes: &Path,
    out: &Path,
    config: &PrepareConfig,
    on_done: &(dyn Fn(&PrepareOutcome) + Sync),
) -> Result<Vec<PrepareOutcome>> {
    let files = list_mesh_files(meshes)?;
    std::fs::create_dir_all(out).map_err(|e| Error::io(out, e))?;
    let outcomes = files
        .par_iter()
        .map(|input| {
            let stem = input
                .file_stem()
                .and_then(|s| s.to_str())
                .unwrap_or("mesh")
                .to_string();
            let target = out.join(format!("{stem}.npz"));
            let result = read_mesh(input)
                .and_then(|m| {
                    prepare_mesh(&m, config, derive_seed(config.seed, &stem))
                        .map_err(|e| e.in_file(input))
                })
                .and_then(|s| s.write_npz(&target))
                .map(|_| target);
            let outcome = PrepareOutcome {
                input: input.clone(),
                result,
            };
            on_done(&outcome);
            outcome
        })
        .collect();
    Ok(outcomes)
}
