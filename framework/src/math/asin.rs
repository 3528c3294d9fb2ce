//! The arcsine, of the attitude resolution's pitch or roll at every evaluation of every vehicle.
//!
//! With a = |x| (after fdlibm's reduction):
//! - a < ⅛, the vehicles' tilts: asin a = a + a z T(z) with z = a² and T of degree 5 fitted
//!   (Chebyshev, 160-bit arithmetic) on [0, 1/64], 0.02 ulp;
//! - a < ½: asin a = a + a z R(z) with z = a²;
//! - a ≥ ½: asin a = π/2 − 2 asin s with s = √z, z = (1 − a)/2 ≤ ¼ (1 − a is exact there), and
//!   asin s = s + s z R(z) again;
//!
//! so that one polynomial serves both: R of degree 12 fitted (Chebyshev, 160-bit arithmetic)
//! to (asin √z − √z)/(z √z) on [0, ¼], which leaves a relative error below 0.05 ulp in asin.
//! The sign of x is put back at the end. Arguments beyond [−1, 1] and NaN go to the C library
//! (NaN).

use std::f64::consts::FRAC_PI_2;

use crate::lane::{Lane, Mask};

/// T(z), lowest degree first.
const T: [f64; 6] = [
    0.16666666666666657,
    0.07500000000047533,
    0.04464285678827665,
    0.03038204108246504,
    0.02236027496708682,
    0.01802355275371771,
];

/// R(z), lowest degree first.
const R: [f64; 13] = [
    0.16666666666666669,
    0.07499999999998433,
    0.04464285714635543,
    0.030381944138531247,
    0.02237217294214989,
    0.017352392720869973,
    0.013971212973552933,
    0.011479177415184906,
    0.01032281435018578,
    0.005457506718640358,
    0.01740087944269402,
    -0.014851887071247204,
    0.028757851367421566,
];

/// arcsin x in every lane for |x| ≤ 1, within 2 ulp of the C library's (the tests sweep [−1, 1])
/// and of correctly rounded values; NaN beyond.
#[inline(always)]
pub(crate) fn asin<L: Lane>(x: L) -> L {
    let a = x.abs();
    // |x| > 1 or NaN (which compares false)
    let rare = !a.le(L::one());
    // every lane (a scalar) out of the reduced range: the C library alone, at once
    if rare.all() {
        return x.map(f64::asin);
    }
    // the tilt's series is odd, and rounding symmetric: it keeps x's sign by itself
    let angle = choose!(L, a.lt(L::splat(0.125)), tilt(x), reduced(a).copysign(x));
    if rare.any() { L::select(rare, x.map(f64::asin), angle) } else { angle }
}

/// asin x for |x| < ⅛.
#[inline(always)]
fn tilt<L: Lane>(x: L) -> L {
    let z = x * x;
    let z2 = z * z;
    let t = (z * T[1] + T[0]) + z2 * ((z * T[3] + T[2]) + z2 * (z * T[5] + T[4]));
    x + (x * z) * t
}

/// asin a for ⅛ ≤ a ≤ 1.
#[inline(always)]
fn reduced<L: Lane>(a: L) -> L {
    let below_half = a.lt(L::splat(0.5));
    let z = choose!(L, below_half, a * a, (L::one() - a) * 0.5);
    let s = choose!(L, below_half, a, z.sqrt());
    let z2 = z * z;
    let z4 = z2 * z2;
    let z8 = z4 * z4;
    // Estrin's scheme, plain products and sums
    let r01 = z * R[1] + R[0];
    let r23 = z * R[3] + R[2];
    let r45 = z * R[5] + R[4];
    let r67 = z * R[7] + R[6];
    let r89 = z * R[9] + R[8];
    let r1011 = z * R[11] + R[10];
    let r03 = r23 * z2 + r01;
    let r47 = r67 * z2 + r45;
    let r811 = r1011 * z2 + r89;
    let r = (r47 * z4 + r03) + (r811 + z4 * R[12]) * z8;
    let asin_s = s + (s * z) * r;
    choose!(L, below_half, asin_s, L::splat(FRAC_PI_2) - asin_s * 2.0)
}

#[cfg(test)]
mod tests {
    use super::super::{scatter, ulps};
    use super::*;

    #[test]
    fn within_two_ulp_of_the_c_library() {
        // every 1e-6 of [−1, 1], and a scatter dense near 0 and near ±1
        let mut worst = (0, 0.0);
        let mut check = |x: f64| {
            let (ours, libm) = (asin(x), x.asin());
            assert_eq!(ours.is_sign_negative(), libm.is_sign_negative(), "asin({x})");
            let d = ulps(ours, libm);
            if d > worst.0 {
                worst = (d, x);
            }
        };
        for k in 0..=2_000_000 {
            check(k as f64 * 1e-6 - 1.0);
        }
        let mut next = scatter(0x94D0_49BB_1331_11EB);
        for _ in 0..1_000_000 {
            let u = next();
            check(u * 2.0);
            check(u * 1e-8);
            check((1.0 - (u + 0.5) * 1e-9).copysign(u));
        }
        assert!(worst.0 <= 2, "{} ulp at x = {}", worst.0, worst.1);
    }

    #[test]
    fn exact_values_and_the_edges() {
        // correctly rounded values (60-digit arithmetic)
        let cases = [
            (0.5, std::f64::consts::FRAC_PI_6),
            (-0.3, -0.3046926540153975),
            (0.9, 1.1197695149986342),
            (0.99, 1.4292568534704693),
            (0.999999, 1.5693821131146521),
            (1e-5, 1.0000000000166668e-05),
            (-std::f64::consts::FRAC_1_SQRT_2, -std::f64::consts::FRAC_PI_4),
        ];
        for (x, exact) in cases {
            assert!(ulps(asin(x), exact) <= 2, "asin({x}) = {}, exact {exact}", asin(x));
        }
        assert_eq!(asin(1.0), std::f64::consts::FRAC_PI_2);
        assert_eq!(asin(-1.0), -std::f64::consts::FRAC_PI_2);
        assert!(asin(0.0).is_sign_positive() && asin(-0.0).is_sign_negative() && asin(-0.0) == 0.0);
        assert!(asin(1.0 + 1e-15).is_nan() && asin(f64::NAN).is_nan() && asin(-2.0).is_nan());
    }
}
