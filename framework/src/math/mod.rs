//! Elementary functions, written once over [`crate::lane::Lane`] so that a scalar run and every
//! lane of a wide one take the same operations and give the same bits, on every machine (the C
//! library's functions differ between versions, and glibc's `exp` between processors with and
//! without FMA).
//!
//! Each is checked against the C library over a dense sweep and against high-precision values,
//! and each hands the cases it does not reduce (NaN, infinities, huge arguments) to the C
//! library, lane by lane:
//! - [`tanh`], the smooth sign of sliding-mode laws: within 2 ulp;
//! - [`exp`]: within 1 ulp for |x| < 708;
//! - [`sin_cos`], for Euler angles and phases: within 1.5 ulp for |x| ≤ 10 and 2 ulp below 10⁵
//!   (with [`quarter_turns`], the exact shift by kπ/2 that its reduction and the derivatives of
//!   sines need);
//! - [`atan2`], for the yaw and pitch of the attitude resolution: within 2 ulp;
//! - [`asin`], for its roll or pitch: within 2 ulp.
//!
//! The functions here take any [`Real`]: `f64`, [`crate::lane::F64x4`] (four runs) or
//! [`crate::lane::Dual`] (a value with its derivatives, by the chain rule over these kernels).
//! On the paper run, glibc's `sincos` and `atan2` had been 8 % of the instructions
//! (`docs/performance.md`).

/// `$then` where `$mask` holds and `$otherwise` elsewhere, as [`Real::choose`], with both sides
/// written in place (no closure, which the compiler might leave out of line, and so outside a
/// function compiled for AVX2).
macro_rules! choose {
    ($lane:ty, $mask:expr, $then:expr, $otherwise:expr) => {{
        let mask = $mask;
        if mask.all() {
            $then
        } else if !mask.any() {
            $otherwise
        } else {
            <$lane as crate::lane::Real>::select(mask, $then, $otherwise)
        }
    }};
}

mod asin;
mod atan2;
mod exp;
mod sin_cos;
mod tanh;

pub use sin_cos::quarter_turns;

use crate::lane::Real;

/// The kernels over lanes of IEEE doubles, which `Real`'s implementations call.
pub(crate) mod kernels {
    pub(crate) use super::asin::asin;
    pub(crate) use super::atan2::atan2;
    pub(crate) use super::exp::exp;
    pub(crate) use super::sin_cos::sin_cos;
    pub(crate) use super::tanh::tanh;
}

/// (sin x, cos x).
#[inline]
pub fn sin_cos<R: Real>(x: R) -> (R, R) {
    x.sin_cos()
}

/// atan2(y, x), the angle of (x, y) in (−π, π].
#[inline]
pub fn atan2<R: Real>(y: R, x: R) -> R {
    y.atan2(x)
}

/// The hyperbolic tangent.
#[inline]
pub fn tanh<R: Real>(x: R) -> R {
    x.tanh()
}

/// eˣ.
#[inline]
pub fn exp<R: Real>(x: R) -> R {
    x.exp()
}

/// arcsin x, for |x| ≤ 1.
#[inline]
pub fn asin<R: Real>(x: R) -> R {
    x.asin()
}

/// The distance in units in the last place between two finite numbers of the same sign (for the
/// tests of this module's functions).
#[cfg(test)]
fn ulps(a: f64, b: f64) -> u64 {
    (a.to_bits() as i64 - b.to_bits() as i64).unsigned_abs()
}

/// Deterministic numbers in [−0.5, 0.5) from `seed` (xorshift), for the tests' scattered points.
#[cfg(test)]
pub(crate) fn scatter(mut state: u64) -> impl FnMut() -> f64 {
    move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    }
}
