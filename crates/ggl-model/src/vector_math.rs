//! `exp`, `erfc`, `sin` and `cos` for f32 written without branches or calls, so that the compiler
//! vectorises the loops that use them (the C library's are one element per call). Both are
//! within a few units in the last place of the exact values over the ranges ggl's kernels
//! feed them (the tests measure it against f64).

/// `e^x` for `x < 88`: `x = n ln 2 + r` with `|r| ≤ ln 2 / 2` (ln 2 in two parts, so that
/// `n ln 2` is exact), `e^r` by its Taylor series to `r^7` (relative error below 10⁻⁸
/// there), and `2^n` built in the exponent bits. Inputs below −87 give `e^−87`, about
/// 10⁻³⁸ (zero as a softmax weight or a tail probability); `NaN` stays `NaN`.
#[inline(always)]
pub fn exp(x: f32) -> f32 {
    const LN2_HI: f32 = 0.693_359_4; // 0.693359375, 11 significant bits
    const LN2_LO: f32 = -2.121_944_4e-4;
    const SHIFT: f32 = 12_582_912.0; // 1.5 · 2^23: adding it rounds to an integer
    let x = if x < -87.0 { -87.0 } else { x };
    let t = x * std::f32::consts::LOG2_E + SHIFT;
    let n = t - SHIFT;
    let r = x - n * LN2_HI - n * LN2_LO;
    let p = 1.0
        + r * (1.0
            + r * (1.0 / 2.0
                + r * (1.0 / 6.0
                    + r * (1.0 / 24.0
                        + r * (1.0 / 120.0 + r * (1.0 / 720.0 + r * (1.0 / 5040.0)))))));
    let k = t.to_bits() as i32 - SHIFT.to_bits() as i32;
    p * f32::from_bits(((k + 127) << 23) as u32)
}

/// The complementary error function for `z ≥ 0`, `erfc z = t e^(−z² + P(t))` with
/// `t = 1 / (1 + z/2)` and `P` the degree-9 Chebyshev fit of Numerical Recipes (`erfcc`,
/// fractional error below 1.2·10⁻⁷ for every `z ≥ 0`).
#[inline(always)]
pub fn erfc_non_negative(z: f32) -> f32 {
    let t = 1.0 / (1.0 + 0.5 * z);
    let p = -1.265_512_2
        + t * (1.000_023_7
            + t * (0.374_091_96
                + t * (0.096_784_18
                    + t * (-0.186_288_06
                        + t * (0.278_868_07
                            + t * (-1.135_204
                                + t * (1.488_515_9 + t * (-0.822_152_26 + t * 0.170_872_77))))))));
    t * exp(-z * z + p)
}

/// `(sin x, cos x)` for `|x| < 8192`: `x = n π/2 + r` with `|r| ≤ π/4` (π/2 in three parts,
/// the first two short enough that `n` times them is exact), the Taylor series of `sin r` to
/// `r^9` and of `cos r` to `r^10` (truncation below 2·10⁻⁹ there), and the quadrant `n mod 4`
/// choosing which of them, with which sign, is each result. Within two units in the last
/// place of the exact values of the (rounded) argument; `NaN` gives `NaN`.
#[inline(always)]
pub fn sin_cos(x: f32) -> (f32, f32) {
    const PI_2_HI: f32 = 1.570_312_5; // 8 significant bits
    const PI_2_MID: f32 = 4.837_513e-4; // 4.837512969970703125e-4, 12 significant bits
    const PI_2_LO: f32 = 7.549_79e-8;
    const SHIFT: f32 = 12_582_912.0; // 1.5 · 2^23: adding it rounds to an integer
    let t = x * std::f32::consts::FRAC_2_PI + SHIFT;
    let n = t - SHIFT;
    let r = x - n * PI_2_HI - n * PI_2_MID - n * PI_2_LO;
    let r2 = r * r;
    let s = r
        * (1.0
            + r2 * (-1.0 / 6.0
                + r2 * (1.0 / 120.0 + r2 * (-1.0 / 5040.0 + r2 * (1.0 / 362_880.0)))));
    let c = 1.0
        + r2 * (-0.5
            + r2 * (1.0 / 24.0
                + r2 * (-1.0 / 720.0 + r2 * (1.0 / 40_320.0 + r2 * (-1.0 / 3_628_800.0)))));
    let q = t.to_bits().wrapping_sub(SHIFT.to_bits());
    // Quadrant 1 and 3 swap sin and cos; sin is negative in 2 and 3, cos in 1 and 2.
    let swap = q & 1 == 1;
    let (sin, cos) = if swap { (c, s) } else { (s, c) };
    let sin_sign = (q & 2) << 30;
    let cos_sign = ((q ^ (q >> 1)) & 1) << 31;
    (
        f32::from_bits(sin.to_bits() ^ sin_sign),
        f32::from_bits(cos.to_bits() ^ cos_sign),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn worst_relative_error(f: impl Fn(f32) -> f32, exact: impl Fn(f64) -> f64, xs: &[f32]) -> f64 {
        xs.iter()
            .map(|&x| {
                let e = exact(x as f64);
                ((f(x) as f64) - e).abs() / e.abs()
            })
            .fold(0.0, f64::max)
    }

    /// `exp` against f64's over softmax's range and a little above 0.
    #[test]
    fn exp_is_within_two_ulp() {
        let xs: Vec<f32> = (0..=200_000)
            .map(|i| -87.0 + 90.0 * i as f32 / 200_000.0)
            .collect();
        let worst = worst_relative_error(exp, f64::exp, &xs);
        assert!(worst < 2e-7, "relative error {worst}");
        assert_eq!(exp(0.0), 1.0);
        assert!(exp(-1e4) < 1e-37);
        assert!(exp(f32::NAN).is_nan());
    }

    /// `sin_cos` against f64's over the arguments of the Fourier embedding (up to 2^7 π) and
    /// beyond, absolute error (the values are at most 1 in size).
    #[test]
    fn sin_cos_is_within_two_ulp() {
        let mut worst = (0f64, 0f64);
        for i in 0..=400_000 {
            let x = -1000.0 + 2000.0 * i as f32 / 400_000.0;
            let (s, c) = sin_cos(x);
            let (se, ce) = (x as f64).sin_cos();
            worst.0 = worst.0.max((s as f64 - se).abs());
            worst.1 = worst.1.max((c as f64 - ce).abs());
        }
        assert!(worst.0 < 1.2e-7 && worst.1 < 1.2e-7, "errors {worst:?}");
        assert_eq!(sin_cos(0.0), (0.0, 1.0));
        let (s, c) = sin_cos(f32::NAN);
        assert!(s.is_nan() && c.is_nan());
    }

    /// `erfc` against f64 (1 − erf by its Taylor series below 2, the continued fraction
    /// `erfc z = e^(−z²)/√π / (z + (1/2)/(z + 1/(z + (3/2)/(z + …))))` above), over the
    /// range GELU's `|x|/√2` takes.
    #[test]
    fn erfc_is_within_its_fit() {
        fn erfc64(z: f64) -> f64 {
            if z < 2.0 {
                let (mut term, mut sum) = (z, z);
                for n in 1..100 {
                    term *= -z * z / n as f64;
                    sum += term / (2 * n + 1) as f64;
                }
                1.0 - 2.0 / std::f64::consts::PI.sqrt() * sum
            } else {
                let mut k = z;
                for n in (1..400).rev() {
                    k = z + (n as f64 / 2.0) / k;
                }
                (-z * z).exp() / std::f64::consts::PI.sqrt() / k
            }
        }
        // Below z = 1 the f32 sum of the fit's terms shows (its value is near 0 there, its
        // terms are not); above, the rounding of z² in f32 (the
        // exponent's error is its ulp, so the relative error grows as z²), which is also how
        // far a change of the input's last bit moves erfc.
        for (lo, hi, bound) in [(0.0, 1.0, 6e-7), (1.0, 4.0, 2e-6), (4.0, 9.0, 1e-5)] {
            let xs: Vec<f32> = (0..=50_000)
                .map(|i| lo + (hi - lo) * i as f32 / 50_000.0)
                .collect();
            let worst = worst_relative_error(erfc_non_negative, erfc64, &xs);
            eprintln!("erfc on [{lo}, {hi}]: relative error {worst:.2e}");
            assert!(worst < bound, "on [{lo}, {hi}]: relative error {worst}");
        }
    }
}
