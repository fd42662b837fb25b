//! Procedural training shapes: four parametric families (chairs, tables, airplanes, cars)
//! standing in for ShapeNet's categories, built as CSG signed distance functions and meshed
//! with marching cubes.
//!
//! A shape is named by its category, split, base seed and index; its parameters come from a
//! stream seeded by all four, so the same name always gives the same shape and the splits
//! never share one.

mod airplane;
mod car;
mod chair;
pub mod csg;
mod draw;
mod index;
mod parts;
mod table;

use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::marching_cubes::{GridSpec, HierarchicalConfig, MeshingStats, extract_hierarchical};
use crate::math::{Point3, Real, Vector3};
use crate::rng::derive_seed;
use crate::shape::TriMesh;

pub use csg::Csg;
pub use draw::Draw;
pub use index::{INDEX_FILE, SynthEntry, SynthIndex};

/// A shape family.
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Category {
    /// Chairs.
    Chair,
    /// Tables.
    Table,
    /// Airplanes.
    Airplane,
    /// Cars.
    Car,
}

impl Category {
    /// All four, in the paper's order of its tables' columns is not fixed; this is ggl's.
    pub const ALL: [Category; 4] = [
        Category::Chair,
        Category::Table,
        Category::Airplane,
        Category::Car,
    ];

    /// The lowercase name.
    pub fn name(self) -> &'static str {
        match self {
            Category::Chair => "chair",
            Category::Table => "table",
            Category::Airplane => "airplane",
            Category::Car => "car",
        }
    }
}

impl fmt::Display for Category {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Category {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        Category::ALL
            .into_iter()
            .find(|c| c.name() == s)
            .ok_or_else(|| {
                Error::InvalidArgument(format!(
                    "unknown category '{s}' (chair, table, airplane, car)"
                ))
            })
    }
}

/// A data split.
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Split {
    /// Training shapes.
    Train,
    /// Validation shapes.
    Val,
    /// Held-out test shapes.
    Test,
}

impl Split {
    /// The lowercase name.
    pub fn name(self) -> &'static str {
        match self {
            Split::Train => "train",
            Split::Val => "val",
            Split::Test => "test",
        }
    }
}

impl FromStr for Split {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "train" => Ok(Split::Train),
            "val" => Ok(Split::Val),
            "test" => Ok(Split::Test),
            _ => Err(Error::InvalidArgument(format!(
                "unknown split '{s}' (train, val, test)"
            ))),
        }
    }
}

/// Which shape to make.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct ShapeKey {
    /// Its family.
    pub category: Category,
    /// Its split.
    pub split: Split,
    /// The base seed.
    pub seed: u64,
    /// Its index within the split.
    pub index: usize,
}

impl ShapeKey {
    /// A name unique across categories, splits, seeds and indices: `chair-train-s0-00042`.
    pub fn id(&self) -> String {
        format!(
            "{}-{}-s{}-{:05}",
            self.category,
            self.split.name(),
            self.seed,
            self.index
        )
    }

    /// The seed of this shape's parameter stream.
    pub fn stream_seed(&self) -> u64 {
        derive_seed(
            self.seed,
            &format!(
                "synth/{}/{}/{}",
                self.category,
                self.split.name(),
                self.index
            ),
        )
    }
}

/// Settings of shape synthesis.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct SynthConfig {
    /// Marching-cubes cells per axis over the working box. Default 256.
    pub resolution: usize,
}

impl Default for SynthConfig {
    fn default() -> Self {
        SynthConfig { resolution: 256 }
    }
}

/// The CSG solid of a shape, scaled into the sphere of radius 0.9 (so it stays inside the
/// meshing box), and the parameters drawn for it.
pub fn build(key: &ShapeKey) -> (Csg, serde_json::Value) {
    let mut d = Draw::new(key.stream_seed());
    let solid = match key.category {
        Category::Chair => chair::chair(&mut d),
        Category::Table => table::table(&mut d),
        Category::Airplane => airplane::airplane(&mut d),
        Category::Car => car::car(&mut d),
    };
    (solid, d.into_params())
}

/// A synthetic shape, meshed and normalised to the unit sphere.
#[derive(Clone, Debug)]
pub struct SynthShape {
    /// What it is.
    pub key: ShapeKey,
    /// The parameters drawn.
    pub params: serde_json::Value,
    /// The mesh, in the unit-sphere frame.
    pub mesh: TriMesh,
    /// What meshing did.
    pub stats: MeshingStats,
}

/// Make one shape.
pub fn synthesize(key: &ShapeKey, config: &SynthConfig) -> Result<SynthShape> {
    let (solid, params) = build(key);
    let b = solid.aabb();
    let center = b.center();
    let radius = (b.extents() * 0.5).norm();
    let scale = 0.9 / radius;
    // Uniform scaling keeps the field a distance: f(p) = s * g(c + p / s).
    let oracle = |pts: &[Point3]| -> Vec<Real> {
        pts.iter()
            .map(|p| scale * solid.distance(&(center + Vector3::from(p.coords / scale))))
            .collect()
    };
    let hier = HierarchicalConfig {
        coarse_resolution: 32,
        band: 1.5,
        dilation: 1,
    };
    let (mesh, stats) = extract_hierarchical(&GridSpec::cube(config.resolution), &oracle, &hier)?;
    let (mesh, _) = mesh.normalized().map_err(|_| {
        Error::InvalidGeometry(format!(
            "shape {} came out empty at resolution {}",
            key.id(),
            config.resolution
        ))
    })?;
    Ok(SynthShape {
        key: *key,
        params,
        mesh,
        stats,
    })
}
