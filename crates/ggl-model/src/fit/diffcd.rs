//! DiffCD's surface-to-scan term (Härenstam-Nielsen et al. 2024): the half of the symmetric
//! Chamfer distance that IGR's `mean |f(x_i)|` leaves out, the mean distance from points on the
//! zero set to the nearest scan point,
//!
//! `L_surf = mean_j |y_j - nn(y_j)|`,   `y_j` on `{f = 0}`.
//!
//! The points `y_j` come from the eikonal points (jittered scan points and uniform ones) moved
//! onto the zero set by Newton steps `y = x - f(x) grad f(x) / |grad f(x)|^2`. A point of the zero set moves with the weights
//! as `dy/dθ = -grad f(y) / |grad f(y)|^2 · df(y)/dθ` (the implicit function theorem, taken
//! along the normal), so the term's gradient is that of `mean_j c_j f(y_j)` with the fixed
//! weights
//!
//! `c_j = -(y_j - nn(y_j)) / |y_j - nn(y_j)| · grad f(y_j) / |grad f(y_j)|^2`:
//!
//! where the surface has no scan point near it, `f` is pushed to grow there, and the zero set
//! recedes towards the scan: the spurious sheets that IGR leaves in empty space go away.

use burn::tensor::{Device, Tensor, TensorData};
use ggl_core::math::{Point3, Real, Vector3};
use ggl_core::metrics::NearestNeighbors;

use crate::fit::net::SdfNet;

/// Gradients shorter than this give no Newton step (the point stays, and gets no weight).
const MIN_GRADIENT: Real = 1e-3;

/// Points as the `[N, 3]` tensor a network takes.
pub(crate) fn tensor2(points: &[Point3], device: &Device) -> Tensor<2> {
    let flat: Vec<f32> = points.iter().flat_map(|p| [p.x, p.y, p.z]).collect();
    Tensor::from_data(TensorData::new(flat, [points.len(), 3]), device)
}

fn to_vec<const D: usize>(t: Tensor<D>) -> Vec<f32> {
    t.into_data().try_to_vec::<f32>().expect("f32 tensor")
}

/// One Newton step of each point towards the zero set, `x - f grad f / |grad f|^2`, from the
/// values `f` and gradients `grad` (flat, 3 a point) at `x`; kept inside `[-1, 1]^3`.
pub fn newton_step(x: &[Point3], f: &[f32], grad: &[f32]) -> Vec<Point3> {
    x.iter()
        .enumerate()
        .map(|(i, p)| {
            let g = Vector3::new(grad[3 * i], grad[3 * i + 1], grad[3 * i + 2]);
            let g2 = g.norm_squared();
            if g2 < MIN_GRADIENT * MIN_GRADIENT || !f[i].is_finite() {
                return *p;
            }
            let y = p - g * (f[i] / g2);
            Point3::new(
                y.x.clamp(-1.0, 1.0),
                y.y.clamp(-1.0, 1.0),
                y.z.clamp(-1.0, 1.0),
            )
        })
        .collect()
}

/// Move `x` onto the zero set of `net` (a copy on the plain device) by `steps` Newton steps.
pub fn project_to_zero_set(
    net: &SdfNet,
    x: &[Point3],
    steps: usize,
    device: &Device,
) -> Vec<Point3> {
    let mut y = x.to_vec();
    for _ in 0..steps {
        let (f, g) = net.forward_with_gradient(tensor2(&y, device));
        y = newton_step(&y, &to_vec(f), &to_vec(g));
    }
    y
}

/// The weights `c_j` of the surrogate `mean_j c_j f(y_j)` (module docs) from the values `f`
/// and gradients `grad` at the zero-set points `y`, and the term's value `mean_j |y_j -
/// nn(y_j)|`; `nn` indexes the scan's `points`. A point whose Newton residual `|f| / |grad f|`
/// is above `tolerance` is not on the surface yet and gets weight 0 (its distance still
/// counts in the value).
pub fn surface_to_scan_weights(
    y: &[Point3],
    f: &[f32],
    grad: &[f32],
    tolerance: f32,
    points: &[Point3],
    nn: &NearestNeighbors,
) -> (Vec<f32>, f32) {
    let mut total = 0.0;
    let weights = y
        .iter()
        .zip(nn.nearest(y))
        .enumerate()
        .map(|(j, (p, (i, d)))| {
            total += d;
            let g = Vector3::new(grad[3 * j], grad[3 * j + 1], grad[3 * j + 2]);
            let g2 = g.norm_squared();
            let residual = f[j].abs();
            if g2 < MIN_GRADIENT * MIN_GRADIENT
                || d <= 1e-9
                || residual.is_nan()
                || residual > tolerance * g2.sqrt()
            {
                return 0.0;
            }
            -(p - points[i]).dot(&g) / (d * g2)
        })
        .collect();
    (weights, total / y.len().max(1) as f32)
}
