//! The four-quadrant arctangent: the attitude resolution takes a yaw or a pitch from one at every
//! evaluation of every vehicle. glibc's costs about 130 instructions a call here; this one about
//! a third.
//!
//! With a = min(|x|, |y|) and b = max(|x|, |y|), atan(a/b) ∈ [0, π/4] is
//! - atan t with t = a/b, when a/b ≤ tan(π/8);
//! - π/4 + atan t with t = (a − b)/(a + b) otherwise (the tangent of a difference),
//!
//! so that |t| ≤ tan(π/8) and z = t² ≤ 0.172; there atan t = t + t z P(z), with P of degree 10
//! fitted (Chebyshev, 120-bit arithmetic) to (atan √z − √z)/(z √z) within 1.4e-16 of its value.
//! The octant then follows from which of |x|, |y| is larger and from the signs of x and y.

use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI};

use crate::lane::{Lane, Mask};

/// tan(π/8) = √2 − 1.
const TAN_PI_8: f64 = std::f64::consts::SQRT_2 - 1.0;

/// P(z), lowest degree first.
const P: [f64; 11] = [
    -0.3333333333333333,
    0.1999999999999552,
    -0.14285714284666542,
    0.11111111015256361,
    -0.09090904578123903,
    0.07692183190826087,
    -0.06664511447381948,
    0.0585814891280221,
    -0.0508544973794026,
    0.03923165829558719,
    -0.01917688711906226,
];

/// atan t for |t| ≤ tan(π/8).
#[inline(always)]
fn atan_reduced<L: Lane>(t: L) -> L {
    let z = t * t;
    let z2 = z * z;
    let z4 = z2 * z2;
    // Estrin's scheme, plain products and sums (see `tanh`)
    let low = (z * P[1] + P[0]) + z2 * (z * P[3] + P[2]);
    let mid = (z * P[5] + P[4]) + z2 * (z * P[7] + P[6]);
    let high = (z * P[9] + P[8]) + z2 * P[10];
    let p = low + z4 * (mid + z4 * high);
    t + (t * z) * p
}

/// atan2(y, x), the angle of (x, y) in (−π, π], in every lane: within 2 ulp of the exact value
/// (measured against 150-bit arithmetic). Zeros, infinities, NaN and magnitudes beyond 1e±300
/// (where a/b or a + b could underflow or overflow) go to the C library.
#[inline(always)]
pub(crate) fn atan2<L: Lane>(y: L, x: L) -> L {
    let (ax, ay) = (x.abs(), y.abs());
    let steep = ay.gt(ax);
    let (a, b) = (L::select(steep, ax, ay), L::select(steep, ay, ax));
    // a ≤ 1e-300, b ≥ 1e300 or either NaN (which compares false)
    let rare = !a.gt(L::splat(1e-300)) | !b.lt(L::splat(1e300));
    // every lane (a scalar) out of the reduced range: the C library alone, at once
    if rare.all() {
        return y.zip_map(x, f64::atan2);
    }
    let near = a.le(b * TAN_PI_8);
    // the polynomial on each side, so that a scalar branches rather than dividing twice
    let angle = choose!(L, near, atan_reduced(a / b), atan_reduced((a - b) / (a + b)) + FRAC_PI_4);
    let angle = L::select(steep, L::splat(FRAC_PI_2) - angle, angle);
    let angle = L::select(x.lt(L::zero()), L::splat(PI) - angle, angle);
    let angle = angle.copysign(y);
    if rare.any() { L::select(rare, y.zip_map(x, f64::atan2), angle) } else { angle }
}

#[cfg(test)]
mod tests {
    use super::super::{scatter, ulps};
    use super::*;

    #[test]
    fn within_two_ulp_of_the_c_library_all_round() {
        // the unit circle every 1e-6 rad, and points scattered over many magnitudes
        let mut worst = (0, 0.0, 0.0);
        let mut check = |y: f64, x: f64| {
            let (ours, libm) = (atan2(y, x), y.atan2(x));
            assert_eq!(ours.is_sign_negative(), libm.is_sign_negative(), "atan2({y}, {x})");
            let d = ulps(ours, libm);
            if d > worst.0 {
                worst = (d, y, x);
            }
        };
        for k in 0..6_283_186 {
            let (s, c) = (k as f64 * 1e-6 - std::f64::consts::PI).sin_cos();
            check(s, c);
        }
        let mut next = scatter(0x2545_F491_4F6C_DD1D);
        for _ in 0..2_000_000 {
            let (y, x, e) = (next(), next(), (next() * 40.0) as i32);
            check(y * 10f64.powi(e), x);
            check(y, x * 10f64.powi(e));
        }
        assert!(worst.0 <= 2, "{} ulp at atan2({}, {})", worst.0, worst.1, worst.2);
    }

    #[test]
    fn exact_values() {
        // correctly rounded values (150-bit arithmetic), on both sides of the tan(π/8) split
        let cases = [
            (1.0, 1.0, FRAC_PI_4),
            (1.0, 2.0, 0.4636476090008061),
            (0.3, -0.7, 2.7367008673047097),
            (-2.0, -1e-3, -1.57129632675323),
            (1e-5, 1.0, 9.999999999666668e-06),
            (0.41421356237309503, 1.0, std::f64::consts::FRAC_PI_8),
            (1.0, 0.41421356237309503, 1.1780972450961724),
        ];
        for (y, x, exact) in cases {
            let ours = atan2(y, x);
            assert!(ulps(ours, exact) <= 1, "atan2({y}, {x}) = {ours}, exact {exact}");
        }
    }

    #[test]
    fn the_edges_are_the_c_library_s() {
        let specials = [0.0, -0.0, 1.0, -1.0, f64::INFINITY, f64::NEG_INFINITY, f64::NAN, 1e-310, 1e305, -1e305];
        for y in specials {
            for x in specials {
                if y.abs() == 1.0 && x.abs() == 1.0 {
                    continue; // the diagonals, which are reduced here
                }
                let (ours, libm) = (atan2(y, x), y.atan2(x));
                assert!(ours.to_bits() == libm.to_bits() || (ours.is_nan() && libm.is_nan()), "atan2({y}, {x})");
            }
        }
        // the signs of the axes' angles
        assert_eq!(atan2(0.0, -1.0), PI);
        assert_eq!(atan2(-0.0, -1.0), -PI);
        assert_eq!(atan2(1.0, 0.0), FRAC_PI_2);
    }
}
