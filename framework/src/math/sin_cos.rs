//! The sine and cosine of one angle together: every vehicle evaluates three of them (its Euler
//! angles) at every evaluation. glibc's `sincos` costs about 100 instructions a call here, and
//! saves and restores the rounding mode; this one costs about half.
//!
//! x = k π/2 + r with k the nearest integer to 2x/π and |r| ≤ π/4 (Cody–Waite: π/2 in three
//! parts of 33, 33 and 53 bits, so that k times either of the first two is exact for
//! |k| < 2²⁰); then sin r and cos r by their Taylor series, which on |r| ≤ π/4 leave out less
//! than 1e-19 (sin: up to r¹⁷, cos: up to r¹⁶), and the quadrant k mod 4 swaps and negates them.

use std::f64::consts::FRAC_2_PI;

use crate::lane::{Lane, Mask, Real};

/// The first 33 bits of π/2.
const PIO2_1: f64 = 1.5707963267341256;
/// The next 33 bits of π/2.
const PIO2_2: f64 = 6.077100506303966e-11;
/// π/2 − PIO2_1 − PIO2_2, rounded.
const PIO2_3: f64 = 2.0222662487959506e-21;
/// 1.5·2⁵²: adding it rounds a number below 2⁵¹ in magnitude to an integer (without `round`,
/// a library call on baseline x86-64).
const ROUND_SHIFT: f64 = 6_755_399_441_055_744.0;
/// Below 2⁻²⁷, sin x = x and cos x = 1 once rounded.
const TINY: f64 = 7.450_580_596_923_828e-9;
/// The largest |x| reduced here (k < 2¹⁶); beyond it, and for NaN and infinities, the C library.
const REDUCED_BELOW: f64 = 1.0e5;

/// The odd series: sin r = r + r z S(z), z = r², S's coefficients (−1)ⁿ/(2n+1)!, n = 1 … 8.
const S: [f64; 8] = [
    -0.16666666666666666,
    0.008333333333333333,
    -0.0001984126984126984,
    2.7557319223985893e-06,
    -2.505210838544172e-08,
    1.6059043836821613e-10,
    -7.647163731819816e-13,
    2.8114572543455206e-15,
];

/// The even series: cos r = 1 − z/2 + z² C(z), C's coefficients (−1)ⁿ/(2n)!, n = 2 … 8.
const C: [f64; 7] = [
    0.041666666666666664,
    -0.001388888888888889,
    2.48015873015873e-05,
    -2.755731922398589e-07,
    2.08767569878681e-09,
    -1.1470745597729725e-11,
    4.779477332387385e-14,
];

/// (sin x, cos x) in every lane: within 1.5 ulp of the exact values for |x| ≤ 10 and within 2
/// ulp below 10⁵ (measured against 150-bit arithmetic); the C library's beyond.
#[inline(always)]
pub(crate) fn sin_cos<L: Lane>(x: L) -> (L, L) {
    let a = x.abs();
    // |x| ≥ 10⁵ or NaN (which compares false)
    let rare = !a.lt(L::splat(REDUCED_BELOW));
    // every lane (a scalar) out of the reduced range: the C library alone, at once
    if rare.all() {
        return (x.map(f64::sin), x.map(f64::cos));
    }
    // below 2⁻²⁷, sin x = x and cos x = 1 once rounded, and x keeps the sign of a zero (which the
    // series would lose: −0 + 0 = +0)
    let tiny = a.lt(L::splat(TINY));
    if tiny.all() {
        return (x, L::one());
    }
    // shifted = 2⁵² + (2⁵¹ + k) exactly, whose mantissa is 2⁵¹ + k: its last two bits are k mod 4
    // (without a float-to-integer conversion)
    let shifted = x * FRAC_2_PI + ROUND_SHIFT;
    let k = shifted - ROUND_SHIFT;
    let r = ((x - k * PIO2_1) - k * PIO2_2) - k * PIO2_3;
    let z = r * r;
    let z2 = z * z;
    let z4 = z2 * z2;
    // Estrin's scheme for both series, which share z's powers; plain products and sums (no
    // `mul_add`, a library call where the target has no FMA, and a different rounding where it
    // has one)
    let s = (z * S[1] + S[0]) + z2 * (z * S[3] + S[2]) + z4 * ((z * S[5] + S[4]) + z2 * (z * S[7] + S[6]));
    let c = (z * C[1] + C[0]) + z2 * (z * C[3] + C[2]) + z4 * ((z * C[5] + C[4]) + z2 * C[6]);
    let sin = r + (r * z) * s;
    // 1 − z/2 loses up to half an ulp of a number near 0.7; its rounding error, recovered
    // exactly as (1 − w) − z/2, goes back in with the small terms
    let half_z = z * 0.5;
    let w = L::one() - half_z;
    let cos = w + (((L::one() - w) - half_z) + z2 * c);
    let (sin, cos) = L::turn_by_quadrant((sin, cos), shifted.to_bits());
    let (sin, cos) = if tiny.any() { (L::select(tiny, x, sin), L::select(tiny, L::one(), cos)) } else { (sin, cos) };
    if rare.any() { (L::select(rare, x.map(f64::sin), sin), L::select(rare, x.map(f64::cos), cos)) } else { (sin, cos) }
}

/// (sin(θ + kπ/2), cos(θ + kπ/2)) from (sin θ, cos θ), exactly (no new rounding): the quadrants
/// of [`super::sin_cos`]'s reduction, and the k-th derivatives of sin and cos at θ, since
/// d/dθ (sin θ, cos θ) = (cos θ, −sin θ).
#[inline]
pub fn quarter_turns<R: Real>((sin, cos): (R, R), k: usize) -> (R, R) {
    match k % 4 {
        0 => (sin, cos),
        1 => (cos, -sin),
        2 => (-sin, -cos),
        _ => (-cos, sin),
    }
}

#[cfg(test)]
mod tests {
    use super::super::{scatter, ulps};
    use super::*;

    /// The largest distance in ulp from the C library's values over `xs`, for sine and cosine,
    /// leaving out values below 1e-8 (near a zero, where the C library's own ulp shrinks).
    fn worst_against_libm(xs: impl Iterator<Item = f64>) -> (u64, u64) {
        let mut worst = (0, 0);
        for x in xs {
            let ((s, c), (s0, c0)) = (sin_cos(x), x.sin_cos());
            if s0.abs() > 1e-8 {
                assert_eq!(s.signum(), s0.signum(), "sin {x}");
                worst.0 = worst.0.max(ulps(s, s0));
            } else {
                assert!((s - s0).abs() < 1e-24, "sin {x}: {s} against {s0}");
            }
            if c0.abs() > 1e-8 {
                assert_eq!(c.signum(), c0.signum(), "cos {x}");
                worst.1 = worst.1.max(ulps(c, c0));
            } else {
                assert!((c - c0).abs() < 1e-24, "cos {x}: {c} against {c0}");
            }
        }
        worst
    }

    #[test]
    fn within_one_ulp_of_the_c_library_on_the_angles_of_vehicles() {
        // every 1e-6 rad of [−10, 10]
        let worst = worst_against_libm((0..20_000_001).map(|k| k as f64 * 1e-6 - 10.0));
        assert!(worst.0 <= 1 && worst.1 <= 1, "{worst:?} ulp");
    }

    #[test]
    fn within_two_ulp_of_the_c_library_up_to_the_reduction_limit() {
        // a deterministic scatter over (−10⁵, 10⁵) and a dense one near zero
        let mut next = scatter(0x9E37_79B9_7F4A_7C15);
        let xs: Vec<f64> = (0..2_000_000).flat_map(|_| [next() * 2e5, next() * 1e-3]).collect();
        let worst = worst_against_libm(xs.into_iter());
        assert!(worst.0 <= 2 && worst.1 <= 2, "{worst:?} ulp");
    }

    #[test]
    fn exact_values_and_the_quadrants() {
        // correctly rounded values (150-bit arithmetic)
        let cases = [
            (1.0, 0.8414709848078965, 0.5403023058681398),
            (0.5, 0.479425538604203, 0.8775825618903728),
            (std::f64::consts::PI, 1.2246467991473532e-16, -1.0),
            (std::f64::consts::FRAC_PI_2, 1.0, 6.123233995736766e-17),
            (7.0, 0.6569865987187891, 0.7539022543433046),
            (-2.5, -0.5984721441039565, -0.8011436155469337),
            (1000.0, 0.8268795405320025, 0.5623790762907029),
            (12345.678, -0.7040813137533816, 0.7101193587160628),
        ];
        for (x, s, c) in cases {
            let (s1, c1) = sin_cos(x);
            assert!(ulps(s1, s) <= 1 && ulps(c1, c) <= 1, "sin_cos({x}) = ({s1}, {c1}), exact ({s}, {c})");
        }
    }

    /// Against sin and cos of θ + kπ/2, which differ only by the rounding of the shifted angle.
    #[test]
    fn quarter_turns_are_the_shifted_sine_and_cosine() {
        for theta in [-7.3, -1.0, 0.0, 0.4, 2.9, 11.0] {
            for k in 0..9 {
                let (s, c) = quarter_turns(f64::sin_cos(theta), k);
                let (es, ec) = (theta + k as f64 * std::f64::consts::FRAC_PI_2).sin_cos();
                let tol = 8.0 * f64::EPSILON * (theta.abs() + k as f64 * 2.0 + 1.0);
                assert!(
                    (s - es).abs() <= tol && (c - ec).abs() <= tol,
                    "θ = {theta}, k = {k}: ({s}, {c}) vs ({es}, {ec})"
                );
            }
        }
    }

    #[test]
    fn zeros_keep_their_sign_and_the_rest_goes_to_the_c_library() {
        assert!(sin_cos(0.0).0.is_sign_positive() && sin_cos(-0.0).0.is_sign_negative());
        assert_eq!(sin_cos(-0.0).1, 1.0);
        assert!(sin_cos(f64::NAN).0.is_nan() && sin_cos(f64::NAN).1.is_nan());
        assert!(sin_cos(f64::INFINITY).0.is_nan());
        assert_eq!(sin_cos(1e300), 1e300f64.sin_cos());
        assert_eq!(sin_cos(-2e5), (-2e5f64).sin_cos());
        assert_eq!(sin_cos(5e-324), (5e-324, 1.0));
    }
}
