//! Geometric queries: closest points, signed distance, winding numbers and ray casts.

mod mesh_sdf;
mod point_triangle;
mod ray_triangle;

pub use mesh_sdf::{ClosestPoint, MeshSdf, RayHit, SignMode};
pub use point_triangle::{
    TriangleFeature, closest_point_on_segment, closest_point_on_triangle,
    point_triangle_squared_distance,
};
pub use ray_triangle::{ray_triangle, triangle_solid_angle, triangle_solid_angle_f64};
