//! The exponential, inside the hyperbolic tangent of every sliding-mode law. The C library's is
//! compiled with fused operations on a processor with FMA, so its bits depend on the machine;
//! this one takes the same plain operations in every lane and on every machine, and fewer of
//! them.
//!
//! x = (k/32) ln 2 + r with k the nearest integer to 32x / ln 2 (Cody–Waite: ln 2 / 32 in two
//! parts, the first of 32 bits, so that k times it is exact), |r| ≤ ln 2 / 64 + ε; then
//! eˣ = 2^(⌊k/32⌋) · 2^(j/32) · eʳ with j = k mod 32, where
//! - 2^(j/32) = T_j + t_j comes from a table, its value and the rounding error of the value;
//! - eʳ − 1 = r + r²/2 + … + r⁶/720, whose first term left out, r⁷/7!, is below 4e-18;
//! - 2^(j/32) eʳ = T_j + (t_j + T_j (eʳ − 1)), so that only the last addition rounds at the
//!   result's scale;
//! - 2^(⌊k/32⌋) is made from k's bits.

use crate::lane::{Lane, LaneBits, Mask};

/// 32 / ln 2.
const INV_LN2_32: f64 = 46.16624130844683;
/// The first 32 bits of ln 2 / 32.
const LN2_32_HI: f64 = 0.02166084938653512;
/// ln 2 / 32 − LN2_32_HI, rounded.
const LN2_32_LO: f64 = 5.9631716539705866e-12;
/// 1.5·2⁵²: adding it rounds a number below 2⁵¹ in magnitude to an integer, which its last
/// mantissa bits then hold.
const ROUND_SHIFT: f64 = 6_755_399_441_055_744.0;
/// Below this magnitude the result is a normal number; beyond it, and for NaN, the C library (an
/// overflow to infinity, a subnormal or zero).
const REDUCED_BELOW: f64 = 708.0;

/// (T_j, t_j): 2^(j/32) rounded, and what the rounding left out (200-bit arithmetic; T_16 is √2).
#[allow(clippy::approx_constant)]
const TABLE: [(f64, f64); 32] = [
    (1.0, 0.0),
    (1.0218971486541166, 5.109225028973444e-17),
    (1.0442737824274138, 8.551889705537965e-17),
    (1.0671404006768237, -7.899853966841582e-17),
    (1.0905077326652577, -3.046782079812471e-17),
    (1.1143867425958924, 1.0410278456845571e-16),
    (1.1387886347566916, 8.912812676025408e-17),
    (1.1637248587775775, 3.8292048369240935e-17),
    (1.189207115002721, 3.982015231465646e-17),
    (1.215247359980469, -7.712630692681488e-17),
    (1.241857812073484, 4.658027591836937e-17),
    (1.2690509571917332, 2.667932131342186e-18),
    (1.2968395546510096, 2.5382502794888315e-17),
    (1.3252366431597413, -2.8587312100388614e-17),
    (1.3542555469368927, 7.70094837980299e-17),
    (1.383909881963832, -6.770511658794786e-17),
    (1.4142135623730951, -9.667293313452913e-17),
    (1.4451808069770467, -3.0237581349939873e-17),
    (1.4768261459394993, -3.483994556892796e-17),
    (1.5091644275934228, -1.016455327754295e-16),
    (1.5422108254079407, 7.949834809697621e-17),
    (1.5759808451078865, -1.0136916471278304e-17),
    (1.6104903319492543, 2.4707192569797888e-17),
    (1.645755478153965, -1.0125679913674773e-16),
    (1.681792830507429, 8.199010020581497e-17),
    (1.718619298122478, -1.851380418263111e-17),
    (1.7562521603732995, 2.960140695448873e-17),
    (1.7947090750031072, 1.8227458427912087e-17),
    (1.8340080864093424, 3.283107224245627e-17),
    (1.8741676341103, -6.122763413004143e-17),
    (1.9152065613971474, -1.0619946056195963e-16),
    (1.9571441241754002, 8.960767791036668e-17),
];

/// Column `k` of the table (0: the values, 1: the tails), for lookups lane by lane.
const fn column(k: usize) -> [f64; 32] {
    let mut v = [0.0; 32];
    let mut j = 0;
    while j < 32 {
        v[j] = if k == 0 { TABLE[j].0 } else { TABLE[j].1 };
        j += 1;
    }
    v
}
const VALUES: [f64; 32] = column(0);
const TAILS: [f64; 32] = column(1);

/// eˣ in every lane, within 1 ulp of the C library's for |x| < 708 (the tests sweep the range) and
/// at most 1 ulp from correctly rounded values; the C library's beyond.
#[inline(always)]
pub(crate) fn exp<L: Lane>(x: L) -> L {
    // |x| ≥ 708 or NaN (which compares false)
    let rare = !x.abs().lt(L::splat(REDUCED_BELOW));
    // every lane (a scalar) out of the reduced range: the C library alone, at once
    if rare.all() {
        return x.map(f64::exp);
    }
    // the mantissa of `shifted` is 2⁵¹ + k
    let shifted = x * INV_LN2_32 + ROUND_SHIFT;
    let k = shifted - ROUND_SHIFT;
    let r = (x - k * LN2_32_HI) - k * LN2_32_LO;
    let r2 = r * r;
    let r4 = r2 * r2;
    // eʳ − 1 by Estrin's scheme, plain products and sums (no `mul_add`: see the module `lane`)
    let p = (r + r2 * (r * (1.0 / 6.0) + 0.5)) + r4 * ((r * (1.0 / 120.0) + 1.0 / 24.0) + r2 * (1.0 / 720.0));
    let bits = shifted.to_bits();
    let (value, tail) = (L::lookup(&VALUES, bits), L::lookup(&TAILS, bits));
    let two_j_e_r = value + (tail + value * p);
    // (2⁵¹ + k) >> 5 = 2⁴⁶ + ⌊k/32⌋: shifted left by 52 it leaves ⌊k/32⌋'s last 12 bits in the
    // exponent's place, and the bias makes them the exponent of 2^⌊k/32⌋ (|⌊k/32⌋| ≤ 1022 here)
    let scale = L::from_bits(bits.shr(5).shl(52).wrapping_add(1023 << 52));
    let e = two_j_e_r * scale;
    if rare.any() { L::select(rare, x.map(f64::exp), e) } else { e }
}

#[cfg(test)]
mod tests {
    use super::super::{scatter, ulps};
    use super::*;

    #[test]
    fn within_one_ulp_of_the_c_library_over_the_reduced_range() {
        // every 1e-4 of [−40, 40] (where the tanh takes its arguments) and a scatter
        // over (−708, 708)
        let mut worst = (0, 0.0);
        let mut check = |x: f64| {
            let d = ulps(exp(x), x.exp());
            if d > worst.0 {
                worst = (d, x);
            }
        };
        for k in 0..800_001 {
            check(k as f64 * 1e-4 - 40.0);
        }
        let mut next = scatter(0xD1B5_4A32_D192_ED03);
        for _ in 0..2_000_000 {
            check(next() * 1416.0);
            check(next() * 1e-6);
        }
        assert!(worst.0 <= 1, "{} ulp at x = {}", worst.0, worst.1);
    }

    #[test]
    fn exact_values() {
        // correctly rounded values (50-digit arithmetic)
        let cases = [
            (1.0, std::f64::consts::E),
            (0.5, 1.6487212707001282),
            (-1.0, 0.36787944117144233),
            (10.0, 22026.465794806718),
            (-20.5, 1.2501528663867426e-09),
            (700.0, 1.0142320547350045e304),
            (-700.0, 9.85967654375977e-305),
            (1e-10, 1.0000000001),
        ];
        for (x, exact) in cases {
            assert!(ulps(exp(x), exact) <= 1, "exp({x}) = {}, exact {exact}", exp(x));
        }
        assert_eq!(exp(0.0), 1.0);
        assert_eq!(exp(-0.0), 1.0);
    }

    #[test]
    fn beyond_the_reduced_range_it_is_the_c_library_s() {
        for x in [708.0, 709.7, 710.0, -708.0, -745.0, -746.0, 1e300, f64::INFINITY, f64::NEG_INFINITY] {
            assert_eq!(exp(x).to_bits(), x.exp().to_bits(), "exp({x})");
        }
        assert!(exp(f64::NAN).is_nan());
    }
}
