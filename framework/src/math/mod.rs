//! Elementary functions that plugins call in the hot loop, where the C library's are slow.
//!
//! Each is checked against the C library over a dense sweep and against high-precision values at
//! the points where it was fitted, and each hands the cases it does not cover (NaN, infinities,
//! huge arguments) to the C library, so that it is a drop-in replacement:
//! - [`tanh`], the smooth sign of sliding-mode laws: within 2 ulp;
//! - [`sin_cos`], for Euler angles and phases: within 1.5 ulp for |x| ≤ 10 and 2 ulp below 10⁵
//!   (with [`quarter_turns`], the exact shift by kπ/2 that its reduction and the derivatives of
//!   sines need);
//! - [`atan2`], for the yaw and pitch of the attitude resolution: within 2 ulp.
//!
//! On the paper run, glibc's `sincos` and `atan2` had been 8 % of the instructions
//! (`docs/performance.md`).

mod atan2;
mod sin_cos;
mod tanh;

pub use atan2::atan2;
pub use sin_cos::{quarter_turns, sin_cos};
pub use tanh::tanh;

/// The distance in units in the last place between two finite numbers of the same sign (for the
/// tests of this module's functions).
#[cfg(test)]
fn ulps(a: f64, b: f64) -> u64 {
    (a.to_bits() as i64 - b.to_bits() as i64).unsigned_abs()
}

/// Deterministic numbers in [−0.5, 0.5) from `seed` (xorshift), for the tests' scattered points.
#[cfg(test)]
fn scatter(mut state: u64) -> impl FnMut() -> f64 {
    move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    }
}
