//! Furniture models from Sweet Home 3D libraries (the Debian package `sweethome3d-furniture`):
//! read a library's catalog, sort its models into shape categories, and write them as
//! unit-sphere meshes that `ggl data prepare` takes as they are.

mod catalog;
mod category;
mod import;

pub use catalog::{Catalog, CatalogEntry};
pub use category::{FURNITURE_CATEGORIES, furniture_category};
pub use import::{ImportConfig, ImportReport, ImportedModel, SkippedModel, import_catalog};
