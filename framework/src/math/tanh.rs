//! The hyperbolic tangent, the smooth sign of sliding-mode laws, called several times per agent
//! and evaluation; glibc's costs about 16 ns here. This one is within 2 ulp of the exact value
//! (checked against 40-digit arithmetic while it was fitted) and within 3 ulp of glibc's, itself
//! up to 2 ulp off (`tests` sweeps the whole range), at a fraction of the cost.

use crate::lane::{Lane, Mask};

/// The hyperbolic tangent in every lane, within 2 ulp.
///
/// - |x| < 0.55: tanh x = x + x z P(z), z = x², with P of degree 9 fitted (Chebyshev, on
///   [0, 0.3025]) to (tanh √z − √z)/(z √z); the correction is below 0.1 |x|, so the fit's
///   relative error of 1e-15 leaves the result within the final rounding.
/// - 0.55 ≤ |x| < 22: tanh |x| = 1 − 2 / (e^{2|x|} + 1) with [`super::exp`], whose value is at
///   least 0.5, so the subtraction loses nothing.
/// - |x| ≥ 22: ±1 (tanh 22 = 1 − 1.6e-19 rounds to 1); ±0 and NaN are returned as they are.
#[inline(always)]
pub(crate) fn tanh<L: Lane>(x: L) -> L {
    let a = x.abs();
    // ±0 keeps its sign (the series would give +0 for −0)
    let zero = a.le(L::zero());
    if zero.all() {
        return x;
    }
    // NaN goes to the exponential, which gives NaN
    let small = a.lt(L::splat(0.55));
    let t = choose!(L, small, series(x), saturated_or_exponential(x, a, small));
    if zero.any() { L::select(zero, x, t) } else { t }
}

/// tanh x = x + x z P(z) for |x| < 0.55.
#[inline(always)]
fn series<L: Lane>(x: L) -> L {
    let z = x * x;
    // Estrin's scheme: a shorter dependency chain than Horner's. Plain products and sums
    // (not `mul_add`, which is a library call where the target has no FMA).
    let z2 = z * z;
    let z4 = z2 * z2;
    let p01 = z * P[1] + P[0];
    let p23 = z * P[3] + P[2];
    let p45 = z * P[5] + P[4];
    let p67 = z * P[7] + P[6];
    let p89 = z * P[9] + P[8];
    let p0123 = p23 * z2 + p01;
    let p4567 = p67 * z2 + p45;
    let p = p89 * (z4 * z4) + (p4567 * z4 + p0123);
    x + (x * z) * p
}

/// ±1 for |x| ≥ 22, else ±(1 − 2 / (e^(2|x|) + 1)), with the sign of x (a = |x|; the lanes
/// where `small` holds are not used).
#[inline(always)]
fn saturated_or_exponential<L: Lane>(x: L, a: L, small: L::Mask) -> L {
    let large = a.ge(L::splat(22.0));
    // lanes outside [0.55, 22) take e⁰ here, so that no lane costs exp's slow path
    let twice = L::select(small | large, L::zero(), a * 2.0);
    choose!(L, large, L::one(), L::one() - L::splat(2.0) / (super::exp::exp(twice) + 1.0)).copysign(x)
}

/// P(z) of [`tanh`], lowest degree first.
const P: [f64; 10] = [
    -0.3333333333333331,
    0.13333333333315647,
    -0.05396825394889914,
    0.021869487712363182,
    -0.008863217663269123,
    0.003591904413192802,
    -0.0014541180436174583,
    0.0005817724407868131,
    -0.00021454222089075102,
    5.390642014172177e-05,
];

#[cfg(test)]
mod tests {
    use super::super::ulps;
    use super::*;

    #[test]
    fn tanh_is_within_three_ulp_of_the_c_library() {
        let mut worst = (0, 0.0);
        // a dense sweep of each branch and of the boundaries between them, both signs
        let mut check = |x: f64| {
            let (ours, libm) = (tanh(x), x.tanh());
            let d = ulps(ours, libm);
            if d > worst.0 {
                worst = (d, x);
            }
        };
        for k in 0..2_000_000 {
            let x = k as f64 * 1.2e-5; // 0 to 24
            check(x);
            check(-x);
        }
        for x in [0.55, 0.55 - 1e-16, 22.0, 22.0 - 1e-14, 1e-300, 5e-324, 1e-8, 700.0, f64::MAX] {
            check(x);
            check(-x);
        }
        // 2 ulp of our own error and 1 of glibc's (it is 2 ulp off at 0.497 in the worst case
        // seen, where ours is 1 ulp off the other way)
        assert!(worst.0 <= 3, "{} ulp at x = {}", worst.0, worst.1);
    }

    #[test]
    fn tanh_keeps_the_sign_of_zero_and_passes_nan_and_infinities() {
        assert!(tanh(0.0) == 0.0 && tanh(0.0).is_sign_positive());
        assert!(tanh(-0.0) == 0.0 && tanh(-0.0).is_sign_negative());
        assert!(tanh(f64::NAN).is_nan());
        assert_eq!(tanh(f64::INFINITY), 1.0);
        assert_eq!(tanh(f64::NEG_INFINITY), -1.0);
    }
}
