//! `f64` as a [`Real`] of one lane: the ordinary run. Its elementary functions are the kernels of
//! [`crate::math`] at one lane, so that the scalar run and every lane of a wide one are the same
//! bits.

use super::{Lane, LaneBits, Mask, Real};
use crate::math::kernels;

impl Mask for bool {
    #[inline]
    fn any(self) -> bool {
        self
    }
    #[inline]
    fn all(self) -> bool {
        self
    }
    #[inline]
    fn lane(self, _k: usize) -> bool {
        self
    }
}

impl Real for f64 {
    type Mask = bool;
    type Keys = u64;
    const LANES: usize = 1;

    #[inline]
    fn splat(x: f64) -> Self {
        x
    }
    #[inline]
    fn lane(self, _k: usize) -> f64 {
        self
    }
    #[inline]
    fn from_lanes(mut f: impl FnMut(usize) -> f64) -> Self {
        f(0)
    }
    #[inline]
    fn lt(self, other: Self) -> bool {
        self < other
    }
    #[inline]
    fn le(self, other: Self) -> bool {
        self <= other
    }
    #[inline]
    fn gt(self, other: Self) -> bool {
        self > other
    }
    #[inline]
    fn ge(self, other: Self) -> bool {
        self >= other
    }
    #[inline]
    fn is_nan(self) -> bool {
        f64::is_nan(self)
    }
    #[inline]
    fn select(mask: bool, a: Self, b: Self) -> Self {
        if mask { a } else { b }
    }
    #[inline(always)]
    fn choose(mask: bool, then: impl FnOnce() -> Self, otherwise: impl FnOnce() -> Self) -> Self {
        if mask { then() } else { otherwise() }
    }
    #[inline]
    fn abs(self) -> Self {
        f64::abs(self)
    }
    #[inline]
    fn sqrt(self) -> Self {
        f64::sqrt(self)
    }
    #[inline]
    fn min(self, other: Self) -> Self {
        f64::min(self, other)
    }
    #[inline]
    fn max(self, other: Self) -> Self {
        f64::max(self, other)
    }
    #[inline]
    fn copysign(self, sign: Self) -> Self {
        f64::copysign(self, sign)
    }
    #[inline]
    fn floor(self) -> Self {
        f64::floor(self)
    }
    #[inline]
    fn powf(self, p: f64) -> Self {
        f64::powf(self, p)
    }
    #[inline]
    fn clamp(self, lo: f64, hi: f64) -> Self {
        f64::clamp(self, lo, hi)
    }
    #[inline(always)]
    fn sin_cos(self) -> (Self, Self) {
        kernels::sin_cos(self)
    }
    #[inline(always)]
    fn atan2(self, x: Self) -> Self {
        kernels::atan2(self, x)
    }
    #[inline(always)]
    fn tanh(self) -> Self {
        kernels::tanh(self)
    }
    #[inline(always)]
    fn exp(self) -> Self {
        kernels::exp(self)
    }
    #[inline(always)]
    fn asin(self) -> Self {
        kernels::asin(self)
    }
}

impl Lane for f64 {
    type Bits = u64;
    #[inline]
    fn to_bits(self) -> u64 {
        f64::to_bits(self)
    }
    #[inline]
    fn from_bits(bits: u64) -> Self {
        f64::from_bits(bits)
    }
    #[inline]
    fn map(self, f: impl Fn(f64) -> f64) -> Self {
        f(self)
    }
    #[inline]
    fn zip_map(self, other: Self, f: impl Fn(f64, f64) -> f64) -> Self {
        f(self, other)
    }
    #[inline(always)]
    fn lookup(table: &[f64; 32], i: u64) -> f64 {
        table[(i & 31) as usize]
    }
    #[inline(always)]
    fn turn_by_quadrant(pair: (f64, f64), k_bits: u64) -> (f64, f64) {
        crate::math::quarter_turns(pair, (k_bits & 3) as usize)
    }
}

impl LaneBits for u64 {
    type Mask = bool;
    #[inline]
    fn and(self, c: u64) -> Self {
        self & c
    }
    #[inline]
    fn shl(self, n: u32) -> Self {
        self << n
    }
    #[inline]
    fn shr(self, n: u32) -> Self {
        self >> n
    }
    #[inline]
    fn wrapping_add(self, c: u64) -> Self {
        u64::wrapping_add(self, c)
    }
    #[inline]
    fn nonzero(self) -> bool {
        self != 0
    }
}
