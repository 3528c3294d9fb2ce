//! Lanes: one number that carries several runs, and the scalar that parts compute with.
//!
//! A sweep's runs of one model that differ only in numbers (initial states, gains, seeds) take
//! the same evaluation order, the same switching and sampling times and the same branches of
//! the engine, so they can be evaluated side by side, one run per SIMD lane. The same move gives
//! exact forward-mode gradients: a [`Dual`] number carries a value and its derivatives with
//! respect to chosen parameters through the same code.
//!
//! Two traits say what such a number is:
//!
//! - [`Real`]: what parts compute with. The field operations (with `Self` and with `f64`
//!   constants), comparisons that give a [`Mask`] (one truth value per lane), [`Real::select`]
//!   and the elementary functions of [`crate::math`]. A branch on a value becomes a mask and a
//!   selection; [`Real::choose`] computes a side only if some lane takes it, so that the scalar
//!   `f64` still branches. Implemented by `f64`, [`F64x4`] and [`Dual`].
//! - [`Lane`]: a `Real` made of IEEE doubles with access to their bits (`f64` and [`F64x4`]), over
//!   which the kernels of [`crate::math`] are written once.
//!
//! **Every lane is its scalar run, bit for bit.** Addition, subtraction, multiplication, division
//! and the square root are correctly rounded in IEEE 754, so they give the same bits in a lane as
//! on a scalar; nothing fuses a multiplication and an addition (Rust does so only when asked, by
//! `mul_add`, even where the target has FMA, and the code never asks), and each kernel takes the
//! same operations in the same order in every lane. The few arguments a kernel does not reduce (NaN, infinities, huge
//! magnitudes) go to the C library lane by lane, as they do for a scalar.
//!
//! [`F64x4`] is four `f64` in an aligned array whose operations are loops over the four lanes:
//! the compiler turns them into two SSE2 instructions in the portable build and into one AVX
//! instruction inside a function compiled for AVX2 ([`has_avx2`]).

mod dispatch;
mod dual;
mod f64x4;
mod scalar;
mod vectors;

pub use dispatch::{has_avx2, use_avx2, vectorized};
pub use dual::Dual;

/// A value with its derivatives with respect to four parameters: the scalar of a sensitivity run
/// ([`crate::sensitivity`]).
pub type Dual4 = Dual<f64, 4>;
pub use f64x4::{F64x4, M64x4, U64x4};
pub use vectors::{Blend, choose, identity3, norm, norm_squared, splat_vector, zeros3};

#[cfg(test)]
mod tests;

use std::fmt::Debug;
use std::ops::{Add, AddAssign, BitAnd, BitOr, Div, DivAssign, Mul, MulAssign, Neg, Not, Sub, SubAssign};

/// One truth value per lane: the result of comparing two [`Real`]s.
pub trait Mask:
    Copy + Debug + Send + Sync + 'static + BitAnd<Output = Self> + BitOr<Output = Self> + Not<Output = Self>
{
    /// True if some lane is true.
    fn any(self) -> bool;
    /// True if every lane is true.
    fn all(self) -> bool;
    /// The value of lane `k`.
    fn lane(self, k: usize) -> bool;
}

/// The scalar a part computes with: `f64` for one run, [`F64x4`] for four runs side by side,
/// [`Dual`] for a value with its derivatives.
///
/// Written over `Real`, a part's math serves every kind of run. Constants enter as `f64` on the
/// right (`x * 2.0`, `x + 1.0`) or through [`Real::splat`]. A branch on a value is a mask:
/// `if x < 0.0 { a } else { b }` becomes `R::choose(x.lt(R::zero()), || a, || b)`.
pub trait Real:
    Copy
    + Debug
    + PartialEq
    + Send
    + Sync
    + 'static
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + AddAssign
    + SubAssign
    + MulAssign
    + DivAssign
    + Add<f64, Output = Self>
    + Sub<f64, Output = Self>
    + Mul<f64, Output = Self>
    + Div<f64, Output = Self>
    + num_traits::Zero
    + num_traits::One
{
    /// One truth value per lane.
    type Mask: Mask;
    /// How many runs one number carries.
    const LANES: usize;
    /// One key of random draws per lane ([`crate::random::RunSeed::node_key`]): `u64` for one
    /// run, `[u64; 4]` for four, so that each lane draws its own run's noise.
    type Keys: Copy + Debug + Default + PartialEq + Send + Sync + 'static;

    /// `x` in every lane (with no derivative, for a dual number).
    fn splat(x: f64) -> Self;
    /// The value of lane `k` (a dual number's value, not its derivatives).
    fn lane(self, k: usize) -> f64;
    /// The number whose lane k is `f(k)`: a quantity computed lane by lane in `f64` (for a
    /// dual number, a constant: what is computed outside the lanes carries no derivative).
    fn from_lanes(f: impl FnMut(usize) -> f64) -> Self;

    /// `self < other`, lane by lane (false where either is NaN).
    fn lt(self, other: Self) -> Self::Mask;
    /// `self <= other`, lane by lane.
    fn le(self, other: Self) -> Self::Mask;
    /// `self > other`, lane by lane.
    fn gt(self, other: Self) -> Self::Mask;
    /// `self >= other`, lane by lane.
    fn ge(self, other: Self) -> Self::Mask;
    /// Whether the lane holds NaN.
    fn is_nan(self) -> Self::Mask;

    /// Parameter `k` of a sensitivity run, of value `value`: for a dual number, `value` with
    /// ∂/∂pₖ = 1 and the other derivatives 0 (all 0 when k is beyond its tangents); for a number
    /// without derivatives, `value` in every lane ([`crate::parameter::Parameter::get`]).
    #[inline(always)]
    fn variable(value: f64, k: usize) -> Self {
        let _ = k;
        Self::splat(value)
    }

    /// `a` where `mask` holds, `b` elsewhere: both are computed.
    fn select(mask: Self::Mask, a: Self, b: Self) -> Self;
    /// `then()` where `mask` holds and `otherwise()` elsewhere, computing a side only if some
    /// lane takes it: for `f64`, an ordinary branch.
    #[inline(always)]
    fn choose(mask: Self::Mask, then: impl FnOnce() -> Self, otherwise: impl FnOnce() -> Self) -> Self {
        if mask.all() {
            then()
        } else if !mask.any() {
            otherwise()
        } else {
            Self::select(mask, then(), otherwise())
        }
    }

    /// |x|.
    fn abs(self) -> Self;
    /// √x, correctly rounded.
    fn sqrt(self) -> Self;
    /// The smaller of the two, as `f64::min` (a NaN gives way to the other).
    fn min(self, other: Self) -> Self;
    /// The larger of the two, as `f64::max`.
    fn max(self, other: Self) -> Self;
    /// |x| with the sign of `sign`.
    fn copysign(self, sign: Self) -> Self;
    /// ⌊x⌋ (the C library's, lane by lane; no derivative).
    fn floor(self) -> Self;
    /// xᵖ for a constant p (the C library's `pow`, lane by lane).
    fn powf(self, p: f64) -> Self;
    /// x limited to [lo, hi], as `f64::clamp` (NaN stays NaN).
    #[inline]
    fn clamp(self, lo: f64, hi: f64) -> Self {
        let (lo, hi) = (Self::splat(lo), Self::splat(hi));
        Self::select(self.lt(lo), lo, Self::select(self.gt(hi), hi, self))
    }

    /// (sin x, cos x) ([`crate::math::sin_cos`]).
    fn sin_cos(self) -> (Self, Self);
    /// sin x.
    #[inline]
    fn sin(self) -> Self {
        self.sin_cos().0
    }
    /// cos x.
    #[inline]
    fn cos(self) -> Self {
        self.sin_cos().1
    }
    /// atan2(self, x), the angle of (x, self) in (−π, π] ([`crate::math::atan2`]).
    fn atan2(self, x: Self) -> Self;
    /// tanh x ([`crate::math::tanh`]).
    fn tanh(self) -> Self;
    /// eˣ ([`crate::math::exp`]).
    fn exp(self) -> Self;
    /// arcsin x for |x| ≤ 1 ([`crate::math::asin`]).
    fn asin(self) -> Self;

    /// `f()`, compiled for the widest instructions this processor runs when `Self` holds several
    /// lanes ([`vectorized`]: AVX2 for [`F64x4`]), and as it is for one run. A part written
    /// over `R` wraps the body of each method that computes, `R::wide(|| ...)`, so that its
    /// lane form runs four-wide: the choice is made once per call, and everything the body
    /// calls on lanes inlines into it.
    #[inline(always)]
    fn wide<T>(f: impl FnOnce() -> T) -> T {
        f()
    }
}

/// A [`Real`] made of IEEE doubles whose bits the kernels of [`crate::math`] may use: `f64` and
/// [`F64x4`]. Not a dual number.
pub trait Lane: Real {
    /// The lanes' bits, as unsigned integers.
    type Bits: LaneBits<Mask = Self::Mask>;
    /// The bits of each lane.
    fn to_bits(self) -> Self::Bits;
    /// The lanes whose bits these are.
    fn from_bits(bits: Self::Bits) -> Self;
    /// `f` applied lane by lane: a kernel's way to hand the arguments it does not reduce to the
    /// C library.
    fn map(self, f: impl Fn(f64) -> f64) -> Self;
    /// `f` applied lane by lane to two numbers.
    fn zip_map(self, other: Self, f: impl Fn(f64, f64) -> f64) -> Self;
    /// `table[i mod 32]` in each lane, i the lane's bits.
    fn lookup(table: &[f64; 32], i: Self::Bits) -> Self;

    /// (sin(θ + kπ/2), cos(θ + kπ/2)) from (sin θ, cos θ), with k the last two bits of each lane
    /// of `k_bits`: a swap and sign changes, exact, so any way of taking them gives the same bits
    /// (selections here; `f64` jumps to its quadrant's case).
    #[inline(always)]
    fn turn_by_quadrant((sin, cos): (Self, Self), k_bits: Self::Bits) -> (Self, Self) {
        let odd = k_bits.and(1).nonzero();
        let (s, c) = (Self::select(odd, cos, sin), Self::select(odd, sin, cos));
        // the sine is negated in quadrants 2 and 3, the cosine in 1 and 2
        let negate_sin = k_bits.and(2).nonzero();
        let negate_cos = k_bits.wrapping_add(1).and(2).nonzero();
        (Self::select(negate_sin, -s, s), Self::select(negate_cos, -c, c))
    }
}

/// Integer operations on the bits of a [`Lane`], lane by lane.
pub trait LaneBits: Copy {
    /// The lanes' truth values.
    type Mask;
    /// `self & c`.
    fn and(self, c: u64) -> Self;
    /// `self << n`.
    fn shl(self, n: u32) -> Self;
    /// `self >> n` (logical).
    fn shr(self, n: u32) -> Self;
    /// `self + c`, wrapping.
    fn wrapping_add(self, c: u64) -> Self;
    /// Whether the lane is not zero.
    fn nonzero(self) -> Self::Mask;
}
