//! Attitude resolution, Section 4.1, (26)–(34): the thrust and the two dependent angles that
//! realise a desired acceleration.
//!
//! Given μ_i = D_ξ(η_i) ξ̇_i + ν_i − G_i/m_i, choose the thrust magnitude u and the desired
//! attitude η_d (its independent angle taken equal to the current one) so that
//! R(η_d) u e_k = μ, with e_k the thrust axis. In every case u = |μ| ((26), (29), (32)); then,
//! with the errata's readings (arcsin arguments clipped to [−1, 1], arctangents as atan2, yaw
//! unwrapped to the branch nearest the current yaw):
//!
//! | case | thrust | given | dependent angles |
//! |---|---|---|---|
//! | 1 | body x | φ | θ_d = asin(−μ_z/u) (27), ψ_d = atan2(μ_y, μ_x) (28) |
//! | 2 | body y | θ | φ_d = asin(μ_z / (u cos θ)) (30), ψ_d = atan2(μ_y, μ_x) − atan2(cos φ_d, sin φ_d sin θ) (31) |
//! | 3 | body z | ψ | φ_d = asin((μ_x sin ψ − μ_y cos ψ)/u) (33), θ_d = atan2(μ_x cos ψ + μ_y sin ψ, μ_z) (34) |
//!
//! Case 2's yaw follows from R(η) e_2 = (a cψ − b sψ, a sψ + b cψ, sφ cθ) with a = sφ sθ and
//! b = cφ: the horizontal part is (a, b) turned by ψ, so ψ = atan2(μ_y, μ_x) − atan2(b, a); this
//! atan2 form keeps the sign that the arccos of (31) loses.
//!
//! [`resolve_rate`] differentiates the same formulas, for the exact derivative η̇_d.

use nalgebra::Vector3;

use cohort::angle::{unwrap_near, wrap};
use cohort::lane::{Blend, Mask, Real, choose, norm};

use crate::vehicle::Axis;
use crate::vehicle::euler::EulerTrig;

/// The outcome of the resolution, over the run's scalar `R` (in lanes, each lane's own).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Resolution<R: Real = f64> {
    /// u = |μ|, the thrust acceleration, m/s² (under [`ResolutionBounds`], μ's part along the
    /// thrust axis, negative for a reversed thrust).
    pub thrust: R,
    /// η_d; its independent angle is the current one.
    pub attitude: Vector3<R>,
    /// Whether η_d fails to realise μ: an arcsin argument was clipped, μ = 0 left the attitude
    /// undetermined, or a [`ResolutionBounds::max_tilt`] held an angle back.
    pub clipped: R::Mask,
    /// The arcsin argument before clipping (0 when μ = 0); |·| near 1 means the resolution is
    /// near its singularity.
    pub asin_argument: R,
}

impl<R: Real> Blend<R> for Resolution<R> {
    #[inline(always)]
    fn blend(mask: R::Mask, a: Self, b: Self) -> Self {
        Resolution {
            thrust: R::select(mask, a.thrust, b.thrust),
            attitude: Vector3::blend(mask, a.attitude, b.attitude),
            clipped: (mask & a.clipped) | (!mask & b.clipped),
            asin_argument: R::select(mask, a.asin_argument, b.asin_argument),
        }
    }
}

/// x == c, lane by lane.
#[inline(always)]
fn equals<R: Real>(x: R, c: f64) -> R::Mask {
    let c = R::splat(c);
    x.le(c) & x.ge(c)
}

/// Where |μ| leaves the attitude undetermined: μ = 0, or |μ| not finite (u − u is 0 exactly
/// for a finite u).
#[inline(always)]
#[allow(clippy::eq_op)]
fn is_degenerate<R: Real>(u: R) -> R::Mask {
    equals(u, 0.0) | !equals(u - u, 0.0)
}

/// asin x, with x outside [−1, 1] clipped to ±π/2 (and reported). Inlined, with its sides, into
/// the wide code that calls it.
#[inline(always)]
fn asin_clipped<R: Real>(x: R) -> (R, R::Mask) {
    let (above, below) = (x.gt(R::one()), x.lt(-R::one()));
    let clipped = above | below;
    let half_pi = R::splat(std::f64::consts::FRAC_PI_2);
    let asin = choose(
        !clipped,
        #[inline(always)]
        || x.asin(),
        #[inline(always)]
        || R::select(above, half_pi, -half_pi),
    );
    (asin, clipped)
}

/// The resolution for a vehicle with thrust along `axis`, desired acceleration term `mu` and
/// current attitude `eta`.
pub fn resolve<R: Real>(axis: Axis, mu: &Vector3<R>, eta: &Vector3<R>) -> Resolution<R> {
    resolve_with(axis, mu, eta, &EulerTrig::new(eta))
}

/// [`resolve`] given the trigonometry of `eta` (which the attitude sensor computed already).
pub fn resolve_with<R: Real>(axis: Axis, mu: &Vector3<R>, eta: &Vector3<R>, trig: &EulerTrig<R>) -> Resolution<R> {
    // called out of line: wide on its own
    R::wide(
        #[inline(always)]
        || resolve_here(axis, mu, eta, trig),
    )
}

/// [`resolve_with`]'s body.
#[inline(always)]
fn resolve_here<R: Real>(axis: Axis, mu: &Vector3<R>, eta: &Vector3<R>, trig: &EulerTrig<R>) -> Resolution<R> {
    let u = norm(mu);
    let degenerate = is_degenerate(u);
    let undetermined =
        || Resolution { thrust: R::zero(), attitude: *eta, clipped: degenerate, asin_argument: R::zero() };
    if degenerate.all() {
        return undetermined();
    }
    let (phi, theta, psi) = (eta.x, eta.y, eta.z);
    let resolved = match axis {
        Axis::X => {
            let asin_argument = -mu.z / u;
            let (theta_d, clipped) = asin_clipped(asin_argument);
            let psi_d = unwrap_near(mu.y.atan2(mu.x), psi);
            Resolution { thrust: u, attitude: Vector3::new(phi, theta_d, psi_d), clipped, asin_argument }
        }
        Axis::Y => {
            let asin_argument = mu.z / (u * trig.ctheta);
            let (phi_d, clipped) = asin_clipped(asin_argument);
            let (sphi, cphi) = phi_d.sin_cos();
            let psi_d = unwrap_near(mu.y.atan2(mu.x) - cphi.atan2(sphi * trig.stheta), psi);
            Resolution { thrust: u, attitude: Vector3::new(phi_d, theta, psi_d), clipped, asin_argument }
        }
        Axis::Z => {
            let (spsi, cpsi) = (trig.spsi, trig.cpsi);
            let asin_argument = (mu.x * spsi - mu.y * cpsi) / u;
            let (phi_d, clipped) = asin_clipped(asin_argument);
            let theta_d = (mu.x * cpsi + mu.y * spsi).atan2(mu.z);
            Resolution { thrust: u, attitude: Vector3::new(phi_d, theta_d, psi), clipped, asin_argument }
        }
    };
    if degenerate.any() { Resolution::blend(degenerate, undetermined(), resolved) } else { resolved }
}

/// Bounds a vehicle puts on the resolution, beyond the paper's: what an AUV or a quadrotor
/// whose μ must not be followed into any direction asks for.
///
/// - `max_tilt` θ_max bounds the tilt angles of η_d: |θ_d| ≤ θ_max in Case 1, |φ_d| ≤ θ_max in
///   Case 2, |φ_d|, |θ_d| ≤ θ_max in Case 3. When a bound holds an angle back, η_d no longer
///   realises μ; the thrust becomes the part of μ along the thrust axis it gives,
///   u = μ · R(η_d) e_k (at least 0 unless the thrust is reversible), and the outcome is
///   reported as clipped.
/// - `reversible` lets the thrust be negative (a propeller that runs backwards). Of the two
///   attitudes that realise μ, R(η_d) e_k = μ/|μ| with u = |μ| and R(η_d) e_k = −μ/|μ| with
///   u = −|μ|, the resolution takes the one whose dependent angles are nearer the current ones:
///   a cruising AUV asked to brake runs its propeller backwards instead of turning round.
///
/// The default bounds nothing: [`resolve_bounded`] is then [`resolve_with`], bit for bit.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ResolutionBounds {
    /// θ_max, rad, in (0, π/2).
    pub max_tilt: Option<f64>,
    /// Whether the thrust may be negative.
    pub reversible: bool,
}

impl ResolutionBounds {
    /// Whether these bounds change anything.
    pub fn is_none(&self) -> bool {
        self.max_tilt.is_none() && !self.reversible
    }
}

/// The indices of the dependent angles in (φ, θ, ψ) for thrust along `axis`.
fn dependent_angles(axis: Axis) -> [usize; 2] {
    match axis {
        Axis::X => [1, 2],
        Axis::Y => [0, 2],
        Axis::Z => [0, 1],
    }
}

/// The indices of the angles that tilt the thrust axis, which `max_tilt` bounds.
fn tilt_angles(axis: Axis) -> &'static [usize] {
    match axis {
        Axis::X => &[1],
        Axis::Y => &[0],
        Axis::Z => &[0, 1],
    }
}

/// How far the dependent angles of `attitude` lie from the current `eta`: Σ |wrap(η_d,k − η_k)|.
fn turn<R: Real>(axis: Axis, attitude: &Vector3<R>, eta: &Vector3<R>) -> R {
    dependent_angles(axis).iter().fold(R::zero(), |sum, &k| sum + wrap(attitude[k] - eta[k]).abs())
}

/// [`resolve_with`] under `bounds` (see [`ResolutionBounds`]); with none, `resolve_with` itself.
/// Each lane takes its own branches (the reversed thrust, an angle held back).
#[inline]
pub fn resolve_bounded<R: Real>(
    axis: Axis,
    mu: &Vector3<R>,
    eta: &Vector3<R>,
    trig: &EulerTrig<R>,
    bounds: &ResolutionBounds,
) -> Resolution<R> {
    let mut res = resolve_with(axis, mu, eta, trig);
    if bounds.is_none() {
        return res;
    }
    let pushing = res.thrust.gt(R::zero());
    if bounds.reversible && pushing.any() {
        let back = resolve_with(axis, &-mu, eta, trig);
        let reverse = pushing & turn(axis, &back.attitude, eta).lt(turn(axis, &res.attitude, eta));
        if reverse.any() {
            res = Resolution::blend(reverse, Resolution { thrust: -back.thrust, ..back }, res);
        }
    }
    if let Some(max_tilt) = bounds.max_tilt {
        let limit = R::splat(max_tilt);
        let mut held = R::zero().lt(R::zero()); // no lane yet: 0 < 0 is false in every lane
        for &k in tilt_angles(axis) {
            let over = res.attitude[k].abs().gt(limit);
            res.attitude[k] = R::select(over, limit.copysign(res.attitude[k]), res.attitude[k]);
            held = held | over;
        }
        if held.any() {
            let thrust_axis = EulerTrig::new(&res.attitude).rotation().column(axis.index()).into_owned();
            let along = mu.dot(&thrust_axis);
            let thrust = if bounds.reversible { along } else { along.max(R::zero()) };
            res.thrust = R::select(held, thrust, res.thrust);
            res.clipped = res.clipped | held;
        }
    }
    res
}

/// d/dt asin(n/d) for n/d inside (−1, 1); zero where the argument is clipped.
fn asin_rate<R: Real>(n: R, n_dot: R, d: R, d_dot: R) -> R {
    let s = n / d;
    choose(s.abs().ge(R::one()), R::zero, || {
        let s_dot = (n_dot * d - n * d_dot) / (d * d);
        s_dot / (R::one() - s * s).sqrt()
    })
}

/// d/dt atan2(n, d).
fn atan2_rate<R: Real>(n: R, n_dot: R, d: R, d_dot: R) -> R {
    let q = n * n + d * d;
    choose(equals(q, 0.0), R::zero, || (n_dot * d - n * d_dot) / q)
}

/// η̇_d, the time derivative of [`resolve`]'s attitude along μ̇ and η̇ (the independent angle's
/// rate is η̇'s).
pub fn resolve_rate<R: Real>(
    axis: Axis,
    mu: &Vector3<R>,
    mu_dot: &Vector3<R>,
    eta: &Vector3<R>,
    eta_dot: &Vector3<R>,
) -> Vector3<R> {
    resolve_rate_with(axis, mu, mu_dot, eta_dot, &EulerTrig::new(eta))
}

/// [`resolve_rate`] given the trigonometry of the current attitude.
pub fn resolve_rate_with<R: Real>(
    axis: Axis,
    mu: &Vector3<R>,
    mu_dot: &Vector3<R>,
    eta_dot: &Vector3<R>,
    trig: &EulerTrig<R>,
) -> Vector3<R> {
    let u = norm(mu);
    let degenerate = is_degenerate(u);
    choose(
        degenerate,
        || *eta_dot,
        || {
            let u_dot = mu.dot(mu_dot) / u;
            match axis {
                Axis::X => Vector3::new(
                    eta_dot.x,
                    asin_rate(-mu.z, -mu_dot.z, u, u_dot),
                    atan2_rate(mu.y, mu_dot.y, mu.x, mu_dot.x),
                ),
                Axis::Y => {
                    let (st, ct) = (trig.stheta, trig.ctheta);
                    let d = u * ct;
                    let d_dot = u_dot * ct - u * st * eta_dot.y;
                    let phi_d = asin_clipped(mu.z / d).0;
                    let phi_d_dot = asin_rate(mu.z, mu_dot.z, d, d_dot);
                    let (sp, cp) = phi_d.sin_cos();
                    let (a, b) = (sp * st, cp);
                    let a_dot = cp * phi_d_dot * st + sp * ct * eta_dot.y;
                    let b_dot = -sp * phi_d_dot;
                    let psi_d_dot = atan2_rate(mu.y, mu_dot.y, mu.x, mu_dot.x) - atan2_rate(b, b_dot, a, a_dot);
                    Vector3::new(phi_d_dot, eta_dot.y, psi_d_dot)
                }
                Axis::Z => {
                    let (sp, cp) = (trig.spsi, trig.cpsi);
                    let psi_dot = eta_dot.z;
                    let n = mu.x * sp - mu.y * cp;
                    let n_dot = mu_dot.x * sp + mu.x * cp * psi_dot - mu_dot.y * cp + mu.y * sp * psi_dot;
                    let c = mu.x * cp + mu.y * sp;
                    let c_dot = mu_dot.x * cp - mu.x * sp * psi_dot + mu_dot.y * sp + mu.y * cp * psi_dot;
                    Vector3::new(asin_rate(n, n_dot, u, u_dot), atan2_rate(c, c_dot, mu.z, mu_dot.z), psi_dot)
                }
            }
        },
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn axis_strategy() -> impl Strategy<Value = Axis> {
        prop_oneof![Just(Axis::X), Just(Axis::Y), Just(Axis::Z)]
    }

    fn v3(r: std::ops::Range<f64>) -> impl Strategy<Value = Vector3<f64>> {
        proptest::array::uniform3(r).prop_map(Vector3::from)
    }

    /// A μ that case `axis` can realise with the given independent angle: R(η) u e_k for some
    /// attitude η with that angle, so that no arcsin argument leaves [−1, 1].
    fn realisable(axis: Axis, eta: Vector3<f64>, u: f64) -> Vector3<f64> {
        EulerTrig::new(&eta).rotation().column(axis.index()) * u
    }

    proptest! {
        /// (26)–(34): R(η_d) u e_k = μ for every case.
        #[test]
        fn the_resolved_attitude_realises_mu(axis in axis_strategy(), eta in v3(-1.2..1.2), guess in v3(-1.2..1.2), u in 0.5f64..30.0) {
            let mu = realisable(axis, eta, u);
            // the independent angle is the true one; the dependent ones start elsewhere
            let mut current = guess;
            current[axis.index()] = eta[axis.index()];
            let res = resolve(axis, &mu, &current);
            prop_assert!(!res.clipped);
            let achieved = EulerTrig::new(&res.attitude).rotation().column(axis.index()) * res.thrust;
            prop_assert!((achieved - mu).norm() < 1e-9 * u, "case {:?}: {} vs {}", axis, achieved, mu);
            prop_assert!(res.attitude.x.abs() <= std::f64::consts::FRAC_PI_2 + 1e-12);
            prop_assert!(res.attitude.y.abs() <= std::f64::consts::FRAC_PI_2 + 1e-12);
        }

        /// For any μ (not only realisable ones): Cases 1 and 3 always realise it; Case 2
        /// realises it exactly when |μ_z| ≤ |μ| cos θ, and reports the clip otherwise.
        #[test]
        fn any_mu_is_realised_or_reported(axis in axis_strategy(), mu in v3(-20.0..20.0), eta in v3(-1.2..1.2)) {
            prop_assume!(mu.norm() > 1e-3);
            let res = resolve(axis, &mu, &eta);
            let achieved = EulerTrig::new(&res.attitude).rotation().column(axis.index()) * res.thrust;
            let reachable = axis != Axis::Y || mu.z.abs() <= mu.norm() * eta.y.cos();
            if reachable {
                prop_assert!(!res.clipped);
                prop_assert!((achieved - mu).norm() < 1e-9 * mu.norm(), "case {:?}: {} vs {}", axis, achieved, mu);
            } else {
                prop_assert!(res.clipped);
            }
        }

        /// A μ out of reach is clipped, and the clip is reported.
        #[test]
        fn an_unreachable_mu_is_clipped_and_reported(u in 1.0f64..10.0, theta in 0.3f64..1.2) {
            // case 2 with θ given: μ_z = u (straight up) needs sin φ cos θ = 1, impossible
            let res = resolve(Axis::Y, &Vector3::new(0.0, 0.0, u), &Vector3::new(0.0, theta, 0.0));
            prop_assert!(res.clipped);
            prop_assert!((res.attitude.x - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
        }

        /// η̇_d of `resolve_rate` against a central difference of `resolve`.
        #[test]
        fn resolve_rate_is_the_derivative_of_resolve(
            axis in axis_strategy(), eta in v3(-1.0..1.0), eta_dot in v3(-1.0..1.0),
            mu_dot in v3(-3.0..3.0), u in 2.0f64..20.0,
        ) {
            let mu = realisable(axis, eta, u);
            let h = 1e-6;
            let at = |s: f64| resolve(axis, &(mu + s * mu_dot), &(eta + s * eta_dot)).attitude;
            let fd = (at(h) - at(-h)) / (2.0 * h);
            let exact = resolve_rate(axis, &mu, &mu_dot, &eta, &eta_dot);
            prop_assert!((fd - exact).norm() < 1e-5 * (1.0 + exact.norm()), "case {:?}: fd {} exact {}", axis, fd, exact);
        }
    }

    proptest! {
        /// No bounds: the bounded resolution is the paper's, bit for bit.
        #[test]
        fn no_bounds_change_no_bit(axis in axis_strategy(), mu in v3(-20.0..20.0), eta in v3(-1.2..1.2)) {
            let trig = EulerTrig::new(&eta);
            let bounded = resolve_bounded(axis, &mu, &eta, &trig, &ResolutionBounds::default());
            prop_assert_eq!(bounded, resolve_with(axis, &mu, &eta, &trig));
        }

        /// A tilt bound holds every tilt angle within θ_max; where it holds one back, the thrust
        /// is μ's part along the thrust axis η_d gives (never negative), and elsewhere the
        /// outcome is the unbounded one.
        #[test]
        fn a_tilt_bound_holds_the_tilt_and_keeps_the_thrust_along_the_axis(
            axis in axis_strategy(), mu in v3(-20.0..20.0), eta in v3(-1.2..1.2), max_tilt in 0.1f64..1.4,
        ) {
            prop_assume!(mu.norm() > 1e-3);
            let trig = EulerTrig::new(&eta);
            let bounds = ResolutionBounds { max_tilt: Some(max_tilt), reversible: false };
            let free = resolve_with(axis, &mu, &eta, &trig);
            let res = resolve_bounded(axis, &mu, &eta, &trig, &bounds);
            for &k in tilt_angles(axis) {
                prop_assert!(res.attitude[k].abs() <= max_tilt);
            }
            if tilt_angles(axis).iter().all(|&k| free.attitude[k].abs() <= max_tilt) {
                prop_assert_eq!(res, free);
            } else {
                prop_assert!(res.clipped);
                let thrust_axis = EulerTrig::new(&res.attitude).rotation().column(axis.index()).into_owned();
                prop_assert_eq!(res.thrust, mu.dot(&thrust_axis).max(0.0));
            }
        }

        /// A reversible thrust realises μ with whichever attitude turns the vehicle less: both
        /// realise it, and the one taken is never farther than the paper's.
        #[test]
        fn a_reversible_thrust_realises_mu_with_the_nearer_attitude(
            axis in axis_strategy(), mu in v3(-20.0..20.0), eta in v3(-1.2..1.2),
        ) {
            prop_assume!(mu.norm() > 1e-3);
            let trig = EulerTrig::new(&eta);
            let bounds = ResolutionBounds { max_tilt: None, reversible: true };
            let free = resolve_with(axis, &mu, &eta, &trig);
            let res = resolve_bounded(axis, &mu, &eta, &trig, &bounds);
            prop_assert_eq!(res.thrust.abs(), free.thrust);
            prop_assert!(turn(axis, &res.attitude, &eta) <= turn(axis, &free.attitude, &eta));
            if !res.clipped {
                let achieved = EulerTrig::new(&res.attitude).rotation().column(axis.index()) * res.thrust;
                prop_assert!((achieved - mu).norm() < 1e-9 * mu.norm(), "case {:?}: {} vs {}", axis, achieved, mu);
            }
        }
    }

    #[test]
    fn a_cruising_auv_asked_to_brake_reverses_its_thrust_instead_of_turning_round() {
        // heading +y (ψ = π/2), asked for 0.3 m/s² towards −y
        let (mu, eta) = (Vector3::new(0.0, -0.3, 0.0), Vector3::new(0.0, 0.0, std::f64::consts::FRAC_PI_2));
        let trig = EulerTrig::new(&eta);
        let paper = resolve_with(Axis::X, &mu, &eta, &trig);
        assert!((paper.attitude.z - eta.z).abs() > 3.0, "the paper's law turns it round: ψ_d = {}", paper.attitude.z);
        let bounds = ResolutionBounds { max_tilt: None, reversible: true };
        let res = resolve_bounded(Axis::X, &mu, &eta, &trig, &bounds);
        assert!((res.attitude.z - eta.z).abs() < 1e-12 && res.attitude.y.abs() < 1e-12, "{}", res.attitude);
        assert!((res.thrust + 0.3).abs() < 1e-15, "thrust {}", res.thrust);
        // a hovering quadrotor stays upright
        let hover = Vector3::new(0.0, 0.0, 9.81);
        let up = resolve_bounded(Axis::Z, &hover, &Vector3::zeros(), &EulerTrig::new(&Vector3::zeros()), &bounds);
        assert_eq!((up.thrust, up.attitude), (9.81, Vector3::zeros()));
    }

    #[test]
    fn an_auv_asked_to_dive_straight_down_pitches_to_its_bound_and_thrusts_along_it() {
        // μ = (0, 0, −1): the paper's law points the nose straight down (θ_d = π/2)
        let (mu, eta) = (Vector3::new(0.0, 0.0, -1.0), Vector3::zeros());
        let bounds = ResolutionBounds { max_tilt: Some(0.5), reversible: false };
        let res = resolve_bounded(Axis::X, &mu, &eta, &EulerTrig::new(&eta), &bounds);
        assert_eq!(res.attitude, Vector3::new(0.0, 0.5, 0.0));
        assert!((res.thrust - 0.5f64.sin()).abs() < 1e-15, "u = |μ| sin θ_max, got {}", res.thrust);
        assert!(res.clipped);
    }

    #[test]
    fn yaw_is_unwrapped_next_to_the_current_yaw() {
        // an AUV heading just past −π seen from a yaw of 3.1 rad: ψ_d stays near 3.1 + small
        let mu = Vector3::new(-1.0, -0.01, 0.0);
        let res = resolve(Axis::X, &mu, &Vector3::new(0.0, 0.0, 3.1));
        assert!((res.attitude.z - (std::f64::consts::PI + 0.01f64.atan())).abs() < 1e-9, "{}", res.attitude.z);
        let far = resolve(Axis::X, &mu, &Vector3::new(0.0, 0.0, 3.1 + 4.0 * std::f64::consts::PI));
        assert!((far.attitude.z - res.attitude.z - 4.0 * std::f64::consts::PI).abs() < 1e-9);
    }
}
