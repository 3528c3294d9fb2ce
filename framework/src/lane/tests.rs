//! Every lane is its scalar: the kernels, the field operations and the selections give in each
//! lane of an [`F64x4`] the bits `f64` gives, in the portable build and compiled for AVX2; dual
//! numbers carry the derivatives of what they compute.

use nalgebra::Vector3;

use super::*;
use crate::math::{kernels, scatter};

/// Arguments that reach every branch of the kernels: the edges of their regions, the values
/// they hand to the C library, and ordinary numbers of several magnitudes.
const SPECIAL: [f64; 26] = [
    0.0,
    -0.0,
    1.0,
    -1.0,
    0.55,
    -0.549_999_999_999_999_9,
    22.0,
    21.999_999_999_999_996,
    708.0,
    -707.999_999_999_999_9,
    1.0e5,
    -99_999.999_999_999_99,
    7.0e-9,
    1e-300,
    1e300,
    5e-324,
    f64::INFINITY,
    f64::NEG_INFINITY,
    f64::NAN,
    std::f64::consts::FRAC_PI_4,
    0.414_213_562_373_095_1,
    1.000_000_000_000_000_2,
    -0.999_999_999_999_999_9,
    3.0,
    -12.5,
    0.3,
];

/// Four-lane arguments: each lane an ordinary number or a special one, so that lanes of one
/// number take different branches.
fn quads(count: usize, scale: f64, seed: u64) -> Vec<[f64; 4]> {
    let mut next = scatter(seed);
    (0..count)
        .map(|_| {
            std::array::from_fn(|_| {
                let pick = next() + 0.5;
                if pick < 0.3 {
                    SPECIAL[((next() + 0.5) * SPECIAL.len() as f64) as usize % SPECIAL.len()]
                } else {
                    next() * scale * 10f64.powi(((next() + 0.5) * 4.0) as i32 - 2)
                }
            })
        })
        .collect()
}

fn same_bits(a: f64, b: f64) -> bool {
    a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan())
}

/// Each lane of `wide` against `scalar` of the lane's arguments.
#[inline(always)]
fn check_lanes(name: &str, args: &[[f64; 4]], wide: impl Fn(F64x4, F64x4) -> F64x4, scalar: impl Fn(f64, f64) -> f64) {
    for (k, a) in args.iter().enumerate() {
        let b = args[(k * 7 + 3) % args.len()];
        let out = wide(F64x4(*a), F64x4(b));
        for lane in 0..4 {
            let expected = scalar(a[lane], b[lane]);
            assert!(
                same_bits(out.0[lane], expected),
                "{name}: lane {lane} of {a:?}, {b:?} is {}, its scalar {expected}",
                out.0[lane]
            );
        }
    }
}

/// Every kernel and operation, lane by lane (inlined, so that a caller compiled for AVX2
/// compiles all of it for AVX2).
#[inline(always)]
fn check_every_operation() {
    for (scale, seed) in [(20.0, 1), (2.0, 2), (2000.0, 3)] {
        let args = quads(40_000, scale, seed);
        check_lanes("sin", &args, |x, _| x.sin_cos().0, |x, _| Real::sin_cos(x).0);
        check_lanes("cos", &args, |x, _| x.sin_cos().1, |x, _| Real::cos(x));
        check_lanes("atan2", &args, |y, x| y.atan2(x), Real::atan2);
        check_lanes("tanh", &args, |x, _| x.tanh(), |x, _| Real::tanh(x));
        check_lanes("exp", &args, |x, _| x.exp(), |x, _| Real::exp(x));
        check_lanes("asin", &args, |x, _| (x / 10.0).asin(), |x, _| Real::asin(x / 10.0));
        // the kernels as the portable build compiles them (the methods above take their AVX2
        // copies on a processor that has it)
        check_lanes("portable sin", &args, |x, _| kernels::sin_cos(x).0, |x, _| Real::sin(x));
        check_lanes("portable cos", &args, |x, _| kernels::sin_cos(x).1, |x, _| Real::cos(x));
        check_lanes("portable atan2", &args, kernels::atan2, Real::atan2);
        check_lanes("portable tanh", &args, |x, _| kernels::tanh(x), |x, _| Real::tanh(x));
        check_lanes("portable exp", &args, |x, _| kernels::exp(x), |x, _| Real::exp(x));
        check_lanes("portable asin", &args, |x, _| kernels::asin(x / 10.0), |x, _| Real::asin(x / 10.0));
        check_lanes("sqrt", &args, |x, _| x.sqrt(), |x, _| x.sqrt());
        check_lanes("field", &args, |a, b| (a * b + a) / (b - 0.5) - (-a), |a, b| (a * b + a) / (b - 0.5) - (-a));
        check_lanes("min max", &args, |a, b| Real::min(a, b) + Real::max(a, b), |a, b| a.min(b) + a.max(b));
        check_lanes("copysign abs", &args, |a, b| a.copysign(b) + a.abs(), |a, b| a.copysign(b) + a.abs());
        check_lanes("clamp", &args, |a, _| a.clamp(-1.5, 2.0), |a, _| a.clamp(-1.5, 2.0));
        check_lanes(
            "choose",
            &args,
            |a, b| F64x4::choose(a.lt(b), || a * 3.0, || b - a),
            |a, b| if a < b { a * 3.0 } else { b - a },
        );
    }
}

#[test]
fn every_lane_is_its_scalar_bit_for_bit() {
    check_every_operation();
}

/// The same comparisons compiled for AVX2 (four-wide instructions).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn check_every_operation_avx2() {
    check_every_operation();
}

#[cfg(target_arch = "x86_64")]
#[test]
fn compiled_for_avx2_every_lane_is_still_its_scalar() {
    if !has_avx2() {
        eprintln!("this processor has no AVX2: nothing to compare");
        return;
    }
    // SAFETY: the processor runs AVX2 (checked above)
    unsafe { check_every_operation_avx2() };
}

#[test]
fn masks_any_all_and_lanes() {
    let m = F64x4([1.0, -1.0, f64::NAN, 0.0]).lt(F64x4::splat(0.0));
    assert!(m.any() && !m.all());
    assert_eq!([m.lane(0), m.lane(1), m.lane(2), m.lane(3)], [false, true, false, false]);
    assert!((!m | m).all() && !(m & !m).any());
    assert!(F64x4([f64::NAN; 4]).is_nan().all());
}

/// f(p) = atan2(sin p · e^(−p/3), tanh p + 2) + asin(p/4)·√(1 + p²), and f' by hand.
fn f<R: Real>(p: R) -> R {
    let (s, _) = p.sin_cos();
    (s * (p * (-1.0 / 3.0)).exp()).atan2(p.tanh() + 2.0) + (p * 0.25).asin() * (p * p + 1.0).sqrt()
}

fn f_prime(p: f64) -> f64 {
    let y = p.sin() * (-p / 3.0).exp();
    let dy = (p.cos() - p.sin() / 3.0) * (-p / 3.0).exp();
    let x = p.tanh() + 2.0;
    let dx = 1.0 - p.tanh().powi(2);
    let q = (1.0 + p * p).sqrt();
    (x * dy - y * dx) / (x * x + y * y) + 0.25 / (1.0 - p * p / 16.0).sqrt() * q + (p / 4.0).asin() * p / q
}

#[test]
fn dual_numbers_carry_exact_derivatives() {
    for p in [-2.5, -0.7, 0.0, 0.3, 1.1, 3.9] {
        let d = f(Dual::<f64, 1>::variable(p, 0));
        assert!(same_bits(d.value, f(p)), "the value is the scalar's at {p}");
        let exact = f_prime(p);
        assert!(
            (d.tangent[0] - exact).abs() <= 1e-14 * exact.abs().max(1.0),
            "f'({p}) = {} against {exact}",
            d.tangent[0]
        );
    }
    // two parameters: ∂/∂a and ∂/∂b of a·b + a/b − b³
    let (a, b) = (Dual::<f64, 2>::variable(1.5, 0), Dual::<f64, 2>::variable(-0.4, 1));
    let g = a * b + a / b - b * b * b;
    assert!((g.tangent[0] - (-0.4 + 1.0 / -0.4)).abs() < 1e-15);
    assert!((g.tangent[1] - (1.5 - 1.5 / 0.16 - 3.0 * 0.16)).abs() < 1e-13);
    // a selection takes the derivative of the branch taken; a clamp's flat side has none
    let c = Dual::<f64, 1>::variable(3.0, 0).clamp(-1.0, 2.0);
    assert_eq!((c.value, c.tangent[0]), (2.0, 0.0));
    let m = Real::max(Dual::<f64, 1>::variable(0.5, 0) * 2.0, Dual::splat(0.2));
    assert_eq!(m.tangent[0], 2.0);
    let a = Dual::<f64, 1>::variable(-0.0, 0).abs();
    assert!(a.value == 0.0 && a.value.is_sign_positive() && a.tangent[0] == 1.0);
    assert_eq!(Dual::<f64, 1>::variable(-3.0, 0).abs().tangent[0], -1.0);
}

#[test]
fn dual_lanes_are_their_scalar_duals() {
    let ps = [-2.5, 0.3, 1.1, 3.9];
    let wide = f(Dual::<F64x4, 1>::variable(F64x4(ps), 0));
    for (k, p) in ps.into_iter().enumerate() {
        let one = f(Dual::<f64, 1>::variable(p, 0));
        assert!(same_bits(wide.value.0[k], one.value) && same_bits(wide.tangent[0].0[k], one.tangent[0]));
    }
}

#[test]
fn nalgebra_vectors_of_lanes_and_duals() {
    let (a, b) = (Vector3::new(1.0, -2.0, 0.5), Vector3::new(0.3, 4.0, -1.0));
    let shift = |v: Vector3<f64>, k: usize| v.map(|c| c * (k as f64 + 1.0));
    let (wa, wb) = (
        Vector3::from_fn(|i, _| F64x4(std::array::from_fn(|k| shift(a, k)[i]))),
        Vector3::from_fn(|i, _| F64x4(std::array::from_fn(|k| shift(b, k)[i]))),
    );
    let (cross, dot) = (wa.cross(&wb), wa.dot(&wb));
    for k in 0..4 {
        let (a, b) = (shift(a, k), shift(b, k));
        assert!((0..3).all(|i| same_bits(cross[i].0[k], a.cross(&b)[i])));
        assert!(same_bits(dot.0[k], a.dot(&b)));
    }
    // ∂|v|/∂v₀ = v₀/|v|
    let v = Vector3::new(Dual::<f64, 1>::variable(3.0, 0), Dual::splat(4.0), Dual::splat(0.0));
    let norm = v.dot(&v).sqrt();
    assert!(norm.value == 5.0 && (norm.tangent[0] - 0.6).abs() < 1e-15, "{norm:?}");
}

/// The constructors written for the wide code are nalgebra's values, in every scalar.
#[test]
fn zeros3_and_identity3_are_nalgebras() {
    assert_eq!(zeros3::<f64>(), Vector3::zeros());
    assert_eq!(identity3::<f64>(), nalgebra::Matrix3::identity());
    assert_eq!(zeros3::<F64x4>(), Vector3::<F64x4>::zeros());
    assert_eq!(identity3::<F64x4>(), nalgebra::Matrix3::<F64x4>::identity());
}

/// Value i's lane k is number 4 i + k of the flat view, for reading and for writing.
#[test]
fn the_flat_view_lays_each_values_lanes_in_a_row() {
    let mut values: Vec<F64x4> = (0..3).map(|i| F64x4(std::array::from_fn(|k| (10 * i + k) as f64))).collect();
    let flat = F64x4::flat(&values);
    assert_eq!(flat.len(), 12);
    for (n, &v) in flat.iter().enumerate() {
        assert_eq!(v, (10 * (n / 4) + n % 4) as f64);
    }
    F64x4::flat_mut(&mut values)[6] = -1.0;
    assert_eq!(values[1].0, [10.0, 11.0, -1.0, 13.0]);
    assert!(F64x4::flat(&[]).is_empty());
}
