//! Generalised winding numbers of a [`MeshSdf`]: exact near the query point, first-order
//! dipoles of the BVH's nodes far from it.

use crate::math::{Point3, Real, Vector3};
use crate::partitioning::{Bvh, TRAVERSAL_STACK};
use crate::query::mesh_sdf::MeshSdf;
use crate::query::ray_triangle::{triangle_solid_angle, triangle_solid_angle_f64};

/// Far-field summary of a BVH node for winding numbers: its area vector, centre and radius.
#[derive(Clone, Copy, Debug)]
pub(super) struct Dipole {
    area_vector: Vector3,
    area: Real,
    center: Point3,
    radius: Real,
}

/// Accuracy of the far-field approximation: a node is summarised when the query point is
/// farther than `BETA` times its radius from its centre.
const BETA: Real = 2.0;

impl MeshSdf {
    /// The generalised winding number at `p`: about 1 inside, 0 outside (2 where two closed
    /// parts overlap, -1 inside an inverted part). Far-away triangles are summed by first-order
    /// dipoles, which puts the value up to about 0.05 off
    /// [`MeshSdf::exact_winding_number`]; near ones exactly.
    pub fn winding_number(&self, p: &Point3) -> Real {
        let nodes = &self.bvh.nodes;
        let mut sum = 0.0;
        let mut stack = [0u32; TRAVERSAL_STACK];
        let mut top = 1;
        while top > 0 {
            top -= 1;
            let n = stack[top] as usize;
            let dip = &self.dipoles[n];
            let d = dip.center - p;
            let r = d.norm();
            if r > BETA * dip.radius {
                sum += dip.area_vector.dot(&d) / (r * r * r);
                continue;
            }
            let node = &nodes[n];
            if node.is_leaf() {
                let s = node.start as usize;
                for t in s..s + node.count as usize {
                    sum += triangle_solid_angle(p, &self.tris[t]);
                }
            } else {
                stack[top] = node.start;
                stack[top + 1] = node.start + 1;
                top += 2;
            }
        }
        sum / (4.0 * std::f32::consts::PI)
    }

    /// The generalised winding number at `p` summed exactly over every triangle in double
    /// precision: the reference that [`MeshSdf::winding_number`] approximates. Linear in the
    /// number of triangles; meant for checks.
    pub fn exact_winding_number(&self, p: &Point3) -> f64 {
        let p = p.cast::<f64>();
        let sum: f64 = self
            .tris
            .iter()
            .map(|t| triangle_solid_angle_f64(&p, &t.map(|v| v.cast::<f64>())))
            .sum();
        sum / (4.0 * std::f64::consts::PI)
    }
}

pub(super) fn build_dipoles(bvh: &Bvh, tris: &[[Point3; 3]]) -> Vec<Dipole> {
    let mut dip = vec![
        Dipole {
            area_vector: Vector3::zeros(),
            area: 0.0,
            center: Point3::origin(),
            radius: 0.0,
        };
        bvh.nodes.len()
    ];
    // Children always come after their parent, so a reverse sweep is bottom-up.
    for n in (0..bvh.nodes.len()).rev() {
        let node = &bvh.nodes[n];
        if node.is_leaf() {
            let range = node.start as usize..(node.start + node.count) as usize;
            let mut area_vector = Vector3::zeros();
            let mut weighted = Vector3::zeros();
            let mut area_sum = 0.0;
            for t in range.clone() {
                let [a, b, c] = &tris[t];
                let cross = (b - a).cross(&(c - a)) * 0.5;
                let area = cross.norm();
                area_vector += cross;
                weighted += (a.coords + b.coords + c.coords) / 3.0 * area;
                area_sum += area;
            }
            let center = if area_sum > 0.0 {
                Point3::from(weighted / area_sum)
            } else {
                node.aabb.center()
            };
            let radius = range
                .flat_map(|t| tris[t].iter().map(move |v| (v - center).norm()))
                .fold(0.0, Real::max);
            dip[n] = Dipole {
                area_vector,
                area: area_sum,
                center,
                radius,
            };
        } else {
            let (l, r) = (dip[node.start as usize], dip[node.start as usize + 1]);
            let (wl, wr) = (l.area.max(1e-30), r.area.max(1e-30));
            let center = Point3::from((l.center.coords * wl + r.center.coords * wr) / (wl + wr));
            let radius =
                ((l.center - center).norm() + l.radius).max((r.center - center).norm() + r.radius);
            dip[n] = Dipole {
                area_vector: l.area_vector + r.area_vector,
                area: l.area + r.area,
                center,
                radius,
            };
        }
    }
    dip
}
