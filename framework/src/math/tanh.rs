//! The hyperbolic tangent, the smooth sign of sliding-mode laws, called several times per agent
//! and evaluation; glibc's costs about 16 ns here. This one is within 2 ulp of the exact value
//! (checked against 40-digit arithmetic while it was fitted) and within 3 ulp of glibc's, itself
//! up to 2 ulp off (`tests` sweeps the whole range), at a fraction of the cost.

/// The hyperbolic tangent, within 2 ulp.
///
/// - |x| < 0.55: tanh x = x + x z P(z), z = x², with P of degree 9 fitted (Chebyshev, on
///   [0, 0.3025]) to (tanh √z − √z)/(z √z); the correction is below 0.1 |x|, so the fit's
///   relative error of 1e-15 leaves the result within the final rounding.
/// - 0.55 ≤ |x| < 22: tanh |x| = 1 − 2 / (e^{2|x|} + 1), whose value is at least 0.5, so the
///   subtraction loses nothing.
/// - |x| ≥ 22: ±1 (tanh 22 = 1 − 1.6e-19 rounds to 1).
#[inline]
pub fn tanh(x: f64) -> f64 {
    let a = x.abs();
    if a == 0.0 {
        x // ±0, keeping its sign
    } else if a < 0.55 {
        let z = x * x;
        // Estrin's scheme: a shorter dependency chain than Horner's. Plain products and sums
        // (not `mul_add`, which is a library call where the target has no FMA).
        let z2 = z * z;
        let z4 = z2 * z2;
        let p01 = P[1] * z + P[0];
        let p23 = P[3] * z + P[2];
        let p45 = P[5] * z + P[4];
        let p67 = P[7] * z + P[6];
        let p89 = P[9] * z + P[8];
        let p0123 = p23 * z2 + p01;
        let p4567 = p67 * z2 + p45;
        let p = p89 * (z4 * z4) + (p4567 * z4 + p0123);
        x + (x * z) * p
    } else if a < 22.0 {
        let t = 1.0 - 2.0 / ((2.0 * a).exp() + 1.0);
        t.copysign(x)
    } else if a.is_nan() {
        x
    } else {
        1.0f64.copysign(x)
    }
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
