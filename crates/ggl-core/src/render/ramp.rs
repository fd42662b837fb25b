//! A colour ramp for per-vertex scalars (uncertainty, error): dark blue through teal and
//! yellow to red, ordered by lightness up to yellow so that it reads in greyscale too.

use crate::math::Real;

/// The ramp's stops, evenly spaced over [0, 1].
const STOPS: [[Real; 3]; 5] = [
    [40.0, 50.0, 140.0],
    [35.0, 130.0, 160.0],
    [120.0, 195.0, 100.0],
    [250.0, 215.0, 50.0],
    [215.0, 40.0, 35.0],
];

/// The colour of `t` in [0, 1] (clamped; NaN takes the low end).
pub fn ramp(t: Real) -> [u8; 3] {
    let t = if t.is_nan() { 0.0 } else { t.clamp(0.0, 1.0) };
    let x = t * (STOPS.len() - 1) as Real;
    let i = (x.floor() as usize).min(STOPS.len() - 2);
    let f = x - i as Real;
    let (a, b) = (STOPS[i], STOPS[i + 1]);
    [0, 1, 2].map(|c| (a[c] + f * (b[c] - a[c])).round() as u8)
}

/// The colours of `values` on the ramp, 0 at the bottom and `top` at the top.
pub fn ramp_colors(values: &[Real], top: Real) -> Vec<[u8; 3]> {
    let top = if top > 0.0 && top.is_finite() {
        top
    } else {
        1.0
    };
    values.iter().map(|&v| ramp(v / top)).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ends_and_clamping() {
        assert_eq!(ramp(0.0), [40, 50, 140]);
        assert_eq!(ramp(1.0), [215, 40, 35]);
        assert_eq!(ramp(-3.0), ramp(0.0));
        assert_eq!(ramp(7.0), ramp(1.0));
        assert_eq!(ramp(Real::NAN), ramp(0.0));
        assert_eq!(ramp(0.125), [38, 90, 150]);
        assert_eq!(ramp_colors(&[0.0, 2.0, 4.0], 4.0)[1], ramp(0.5));
    }
}
