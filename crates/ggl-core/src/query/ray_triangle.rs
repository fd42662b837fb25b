use crate::math::{Point3, Real, Vector3};

/// Where the ray `origin + t * dir` meets triangle `abc`: `(t, u, v)` with the hit at
/// `a + u (b - a) + v (c - a)`, for `t` in `(0, t_max]` (Möller–Trumbore; both sides count).
#[inline]
pub fn ray_triangle(
    origin: &Point3,
    dir: &Vector3,
    [a, b, c]: &[Point3; 3],
    t_max: Real,
) -> Option<(Real, Real, Real)> {
    let e1 = b - a;
    let e2 = c - a;
    let pv = dir.cross(&e2);
    let det = e1.dot(&pv);
    if det.abs() < 1e-12 {
        return None;
    }
    let inv = 1.0 / det;
    let tv = origin - a;
    let u = tv.dot(&pv) * inv;
    if !(0.0..=1.0).contains(&u) {
        return None;
    }
    let qv = tv.cross(&e1);
    let v = dir.dot(&qv) * inv;
    if v < 0.0 || u + v > 1.0 {
        return None;
    }
    let t = e2.dot(&qv) * inv;
    (t > 0.0 && t <= t_max).then_some((t, u, v))
}

/// Signed solid angle of triangle `abc` seen from `p` (Van Oosterom and Strackee, 1983):
/// positive when `p` is behind the triangle's counter-clockwise side, summing to `4 pi` over
/// a closed outward-oriented surface around `p`.
#[inline]
pub fn triangle_solid_angle(p: &Point3, tri: &[Point3; 3]) -> Real {
    solid_angle(p, tri)
}

/// [`triangle_solid_angle`] in double precision, for reference computations.
pub fn triangle_solid_angle_f64(
    p: &nalgebra::Point3<f64>,
    tri: &[nalgebra::Point3<f64>; 3],
) -> f64 {
    solid_angle(p, tri)
}

#[inline]
fn solid_angle<T: nalgebra::RealField + Copy>(
    p: &nalgebra::Point3<T>,
    [a, b, c]: &[nalgebra::Point3<T>; 3],
) -> T {
    let a = a - p;
    let b = b - p;
    let c = c - p;
    let (la, lb, lc) = (a.norm(), b.norm(), c.norm());
    let num = a.dot(&b.cross(&c));
    let den = la * lb * lc + a.dot(&b) * lc + a.dot(&c) * lb + b.dot(&c) * la;
    (num.atan2(den)) * (T::one() + T::one())
}
