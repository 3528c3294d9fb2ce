//! The stage arithmetic of RK4 on one agent's block: the stage state y = x + c·h·k with the
//! running sum of the stages' derivatives, and the step's last update of x.

use crate::lane::Real;

/// y = x + c h k of a stage, and the weighted sum of the stages' derivatives (started over with
/// this one when `restart`). The slices, distinct as arguments, let the loops run in vector
/// registers (taken from the shared buffers inside `phase_one`, they could alias for all the
/// compiler knew).
#[inline]
pub(crate) fn stage_state<R: Real>(y: &mut [R], sum: &mut [R], x: &[R], k: &[R], ch: f64, weight: f64, restart: bool) {
    stage_state_loops!(y, sum, x, k, ch, weight, restart)
}

/// [`stage_state`] over the doubles of lanes laid flat, inlined into the wide closure of
/// [`RunScalar::stage_state`](super::RunScalar::stage_state) (its slices, distinct as arguments
/// here, keep the loops free of checks for overlap).
#[inline(always)]
pub(crate) fn stage_state_flat(
    y: &mut [f64],
    sum: &mut [f64],
    x: &[f64],
    k: &[f64],
    ch: f64,
    weight: f64,
    restart: bool,
) {
    stage_state_loops!(y, sum, x, k, ch, weight, restart)
}

/// The loops of [`stage_state`] and [`stage_state_flat`], written once.
macro_rules! stage_state_loops {
    ($y:expr, $sum:expr, $x:expr, $k:expr, $ch:expr, $weight:expr, $restart:expr) => {
        // k·c is c·k: a product of two doubles is the same bits in either order
        if $restart {
            for (((y, sum), &x), &k) in $y.iter_mut().zip($sum.iter_mut()).zip($x).zip($k) {
                *y = x + k * $ch;
                *sum = k * $weight;
            }
        } else {
            for (((y, sum), &x), &k) in $y.iter_mut().zip($sum.iter_mut()).zip($x).zip($k) {
                *y = x + k * $ch;
                *sum += k * $weight;
            }
        }
    };
}
pub(crate) use stage_state_loops;

/// The last stage of an RK4 step: x += h/6 (sum + k), with sum = k₁ + 2 k₂ + 2 k₃.
#[inline]
pub(crate) fn rk4_update<R: Real>(x: &mut [R], sum: &[R], k: &[R], h6: f64) {
    rk4_update_loop!(x, sum, k, h6)
}

/// [`rk4_update`] over the doubles of lanes laid flat, as [`stage_state_flat`].
#[inline(always)]
pub(crate) fn rk4_update_flat(x: &mut [f64], sum: &[f64], k: &[f64], h6: f64) {
    rk4_update_loop!(x, sum, k, h6)
}

/// The loop of [`rk4_update`] and [`rk4_update_flat`], written once.
macro_rules! rk4_update_loop {
    ($x:expr, $sum:expr, $k:expr, $h6:expr) => {
        for ((x, &sum), &k) in $x.iter_mut().zip($sum).zip($k) {
            *x += (sum + k) * $h6;
        }
    };
}
pub(crate) use rk4_update_loop;
