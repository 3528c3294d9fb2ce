//! Four doubles side by side: four runs of one model in one number.
//!
//! Every operation is a loop over the four lanes of an aligned array, which the compiler turns
//! into packed instructions: two SSE2 instructions in the portable build, one AVX instruction in
//! a function compiled for AVX2 (see [`super::dispatch`]); so do the kernels of [`crate::math`],
//! which its methods inline. Each lane takes exactly the operation an `f64` would, so each lane's
//! bits are its scalar run's.

use std::fmt;
use std::ops::{Add, AddAssign, BitAnd, BitOr, Div, DivAssign, Mul, MulAssign, Neg, Not, Sub, SubAssign};

use super::{Lane, LaneBits, Mask, Real};
use crate::math::kernels;

/// Four doubles, one per run.
#[derive(Clone, Copy, Default)]
#[repr(C, align(32))]
pub struct F64x4(pub [f64; 4]);

/// Four truth values, each all ones or all zeros.
#[derive(Clone, Copy, Default, PartialEq, Eq)]
#[repr(C, align(32))]
pub struct M64x4(pub [u64; 4]);

/// The bits of four doubles.
#[derive(Clone, Copy, Default, PartialEq, Eq, Debug)]
#[repr(C, align(32))]
pub struct U64x4(pub [u64; 4]);

impl F64x4 {
    /// The four lanes.
    #[inline]
    pub const fn new(lanes: [f64; 4]) -> Self {
        F64x4(lanes)
    }
    /// `f` of each lane's value.
    #[inline]
    fn each(self, f: impl Fn(f64) -> f64) -> Self {
        F64x4([f(self.0[0]), f(self.0[1]), f(self.0[2]), f(self.0[3])])
    }
    /// `f` of both numbers' values, lane by lane.
    #[inline]
    fn pairs(self, other: Self, f: impl Fn(f64, f64) -> f64) -> Self {
        let (a, b) = (self.0, other.0);
        F64x4([f(a[0], b[0]), f(a[1], b[1]), f(a[2], b[2]), f(a[3], b[3])])
    }
    /// The mask of `f` of both numbers' values, lane by lane.
    #[inline]
    fn compare(self, other: Self, f: impl Fn(f64, f64) -> bool) -> M64x4 {
        let (a, b) = (self.0, other.0);
        let m = |x: bool| if x { u64::MAX } else { 0 };
        M64x4([m(f(a[0], b[0])), m(f(a[1], b[1])), m(f(a[2], b[2])), m(f(a[3], b[3]))])
    }
}

impl F64x4 {
    /// The lanes' numbers of a slice, as one slice of doubles: value i's lane k is number
    /// 4 i + k. A loop over them runs over four times as many doubles, which the compiler packs
    /// and unrolls; a loop over the values takes one value per iteration.
    #[inline]
    pub fn flat(values: &[F64x4]) -> &[f64] {
        // SAFETY: F64x4 is `repr(C)` over `[f64; 4]` (32 bytes, no padding), so n values are 4 n
        // doubles in a row, aligned for f64; the slice borrows `values`.
        unsafe { std::slice::from_raw_parts(values.as_ptr().cast::<f64>(), 4 * values.len()) }
    }

    /// [`F64x4::flat`] for writing.
    #[inline]
    pub fn flat_mut(values: &mut [F64x4]) -> &mut [f64] {
        // SAFETY: as for `flat`, and the slice borrows `values` uniquely.
        unsafe { std::slice::from_raw_parts_mut(values.as_mut_ptr().cast::<f64>(), 4 * values.len()) }
    }
}

impl From<[f64; 4]> for F64x4 {
    #[inline]
    fn from(lanes: [f64; 4]) -> Self {
        F64x4(lanes)
    }
}

impl From<F64x4> for [f64; 4] {
    #[inline]
    fn from(x: F64x4) -> Self {
        x.0
    }
}

impl fmt::Debug for F64x4 {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_list().entries(self.0.iter()).finish()
    }
}

impl fmt::Debug for M64x4 {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_list().entries(self.0.iter().map(|&m| m != 0)).finish()
    }
}

/// Equal when every lane is equal (as `f64`'s `==`: NaN equals nothing).
impl PartialEq for F64x4 {
    #[inline]
    fn eq(&self, other: &Self) -> bool {
        (0..4).all(|k| self.0[k] == other.0[k])
    }
}

macro_rules! lane_ops {
    ($($op:ident $method:ident $assign:ident $assign_method:ident $sym:tt),*) => {$(
        impl $op for F64x4 {
            type Output = F64x4;
            #[inline]
            fn $method(self, other: F64x4) -> F64x4 {
                self.pairs(other, |a, b| a $sym b)
            }
        }
        impl $op<f64> for F64x4 {
            type Output = F64x4;
            #[inline]
            fn $method(self, other: f64) -> F64x4 {
                self.each(|a| a $sym other)
            }
        }
        impl $op<F64x4> for f64 {
            type Output = F64x4;
            #[inline]
            fn $method(self, other: F64x4) -> F64x4 {
                other.each(|b| self $sym b)
            }
        }
        impl $assign for F64x4 {
            #[inline]
            fn $assign_method(&mut self, other: F64x4) {
                *self = *self $sym other;
            }
        }
        impl $assign<f64> for F64x4 {
            #[inline]
            fn $assign_method(&mut self, other: f64) {
                *self = *self $sym other;
            }
        }
    )*};
}

lane_ops!(Add add AddAssign add_assign +, Sub sub SubAssign sub_assign -, Mul mul MulAssign mul_assign *, Div div DivAssign div_assign /);

impl Neg for F64x4 {
    type Output = F64x4;
    #[inline]
    fn neg(self) -> F64x4 {
        self.each(|a| -a)
    }
}

impl num_traits::Zero for F64x4 {
    #[inline]
    fn zero() -> Self {
        F64x4([0.0; 4])
    }
    #[inline]
    fn is_zero(&self) -> bool {
        self.0.iter().all(|&a| a == 0.0)
    }
}

impl num_traits::One for F64x4 {
    #[inline]
    fn one() -> Self {
        F64x4([1.0; 4])
    }
}

macro_rules! mask_ops {
    ($($op:ident $method:ident $sym:tt),*) => {$(
        impl $op for M64x4 {
            type Output = M64x4;
            #[inline]
            fn $method(self, other: M64x4) -> M64x4 {
                let (a, b) = (self.0, other.0);
                M64x4([a[0] $sym b[0], a[1] $sym b[1], a[2] $sym b[2], a[3] $sym b[3]])
            }
        }
    )*};
}

mask_ops!(BitAnd bitand &, BitOr bitor |);

impl Not for M64x4 {
    type Output = M64x4;
    #[inline]
    fn not(self) -> M64x4 {
        let a = self.0;
        M64x4([!a[0], !a[1], !a[2], !a[3]])
    }
}

impl Mask for M64x4 {
    #[inline]
    fn any(self) -> bool {
        let a = self.0;
        (a[0] | a[1] | a[2] | a[3]) != 0
    }
    #[inline]
    fn all(self) -> bool {
        let a = self.0;
        (a[0] & a[1] & a[2] & a[3]) == u64::MAX
    }
    #[inline]
    fn lane(self, k: usize) -> bool {
        self.0[k] != 0
    }
}

impl M64x4 {
    /// The mask of four truth values.
    #[inline]
    pub fn new(lanes: [bool; 4]) -> Self {
        let m = |x: bool| if x { u64::MAX } else { 0 };
        M64x4([m(lanes[0]), m(lanes[1]), m(lanes[2]), m(lanes[3])])
    }
}

impl Real for F64x4 {
    type Mask = M64x4;
    type Keys = [u64; 4];
    const LANES: usize = 4;

    #[inline]
    fn splat(x: f64) -> Self {
        F64x4([x; 4])
    }
    #[inline]
    fn lane(self, k: usize) -> f64 {
        self.0[k]
    }
    #[inline]
    fn from_lanes(f: impl FnMut(usize) -> f64) -> Self {
        F64x4(std::array::from_fn(f))
    }
    #[inline]
    fn lt(self, other: Self) -> M64x4 {
        self.compare(other, |a, b| a < b)
    }
    #[inline]
    fn le(self, other: Self) -> M64x4 {
        self.compare(other, |a, b| a <= b)
    }
    #[inline]
    fn gt(self, other: Self) -> M64x4 {
        self.compare(other, |a, b| a > b)
    }
    #[inline]
    fn ge(self, other: Self) -> M64x4 {
        self.compare(other, |a, b| a >= b)
    }
    #[inline]
    fn is_nan(self) -> M64x4 {
        self.compare(self, |a, b| a != b)
    }
    #[inline]
    fn select(mask: M64x4, a: Self, b: Self) -> Self {
        let (m, a, b) = (mask.0, a.to_bits().0, b.to_bits().0);
        let pick = |k: usize| (m[k] & a[k]) | (!m[k] & b[k]);
        F64x4::from_bits(U64x4([pick(0), pick(1), pick(2), pick(3)]))
    }
    #[inline]
    fn abs(self) -> Self {
        F64x4::from_bits(U64x4(self.to_bits().0.map(|b| b & !SIGN)))
    }
    #[inline]
    fn sqrt(self) -> Self {
        self.each(f64::sqrt)
    }
    #[inline]
    fn min(self, other: Self) -> Self {
        self.pairs(other, f64::min)
    }
    #[inline]
    fn max(self, other: Self) -> Self {
        self.pairs(other, f64::max)
    }
    #[inline]
    fn copysign(self, sign: Self) -> Self {
        let (a, s) = (self.to_bits().0, sign.to_bits().0);
        let put = |k: usize| (a[k] & !SIGN) | (s[k] & SIGN);
        F64x4::from_bits(U64x4([put(0), put(1), put(2), put(3)]))
    }
    #[inline(always)]
    fn wide<T>(f: impl FnOnce() -> T) -> T {
        super::vectorized(f)
    }
    #[inline]
    fn floor(self) -> Self {
        self.each(f64::floor)
    }
    #[inline]
    fn powf(self, p: f64) -> Self {
        self.each(|x| x.powf(p))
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

/// The sign bit of a double.
const SIGN: u64 = 1 << 63;

impl Lane for F64x4 {
    type Bits = U64x4;
    #[inline]
    fn to_bits(self) -> U64x4 {
        U64x4(self.0.map(f64::to_bits))
    }
    #[inline]
    fn from_bits(bits: U64x4) -> Self {
        F64x4(bits.0.map(f64::from_bits))
    }
    #[inline]
    fn map(self, f: impl Fn(f64) -> f64) -> Self {
        self.each(f)
    }
    #[inline]
    fn zip_map(self, other: Self, f: impl Fn(f64, f64) -> f64) -> Self {
        self.pairs(other, f)
    }
    #[inline(always)]
    fn lookup(table: &[f64; 32], i: U64x4) -> Self {
        F64x4(i.0.map(|i| table[(i & 31) as usize]))
    }
}

impl LaneBits for U64x4 {
    type Mask = M64x4;
    #[inline]
    fn and(self, c: u64) -> Self {
        U64x4(self.0.map(|b| b & c))
    }
    #[inline]
    fn shl(self, n: u32) -> Self {
        U64x4(self.0.map(|b| b << n))
    }
    #[inline]
    fn shr(self, n: u32) -> Self {
        U64x4(self.0.map(|b| b >> n))
    }
    #[inline]
    fn wrapping_add(self, c: u64) -> Self {
        U64x4(self.0.map(|b| b.wrapping_add(c)))
    }
    #[inline]
    fn nonzero(self) -> M64x4 {
        M64x4(self.0.map(|b| if b != 0 { u64::MAX } else { 0 }))
    }
}
