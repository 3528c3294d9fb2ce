//! The hand point of a unicycle, and the feedback linearisation that makes it a single
//! integrator (the "hand position" of Lawton, Beard and Young, *A decentralized approach to
//! formation maneuvers*, IEEE Trans. Robotics and Automation 19(6), 2003).
//!
//! A unicycle with axle centre (x, y) and heading θ, driven by its speed v and turn rate ω,
//!
//! ```text
//! ẋ = v cos θ,   ẏ = v sin θ,   θ̇ = ω                                  (U1)
//! ```
//!
//! has its hand point p = (x + l cos θ, y + l sin θ) a distance l > 0 ahead of the axle.
//! Differentiating p along (U1):
//!
//! ```text
//! ṗ = M(θ) (v, ω)ᵀ,   M(θ) = [cos θ  −l sin θ]   = [e(θ)  l e⊥(θ)],   det M(θ) = l     (U2)
//!                            [sin θ   l cos θ]
//! ```
//!
//! with e = (cos θ, sin θ) the heading and e⊥ = (−sin θ, cos θ). M is invertible for every θ, so
//! the hand point is fully actuated: a desired velocity u is realised exactly by
//!
//! ```text
//! (v, ω) = M(θ)⁻¹ u = (eᵀ u, e⊥ᵀ u / l)                                  (U3)
//! ```
//!
//! The heading is not controlled: it follows the hand point, as a trailer follows its hitch.

use nalgebra::Vector2;

/// The heading e(θ) = (cos θ, sin θ) of a unicycle.
#[inline]
pub fn heading(theta: f64) -> Vector2<f64> {
    Vector2::new(theta.cos(), theta.sin())
}

/// e⊥ = (−e_y, e_x), the heading turned by +90°.
#[inline]
fn normal(e: &Vector2<f64>) -> Vector2<f64> {
    Vector2::new(-e.y, e.x)
}

/// The hand point p = c + l e of a unicycle with axle centre c and heading e, m.
#[inline]
pub fn hand_point(axle: &Vector2<f64>, e: &Vector2<f64>, l: f64) -> Vector2<f64> {
    axle + l * e
}

/// ṗ = M(θ) (v, ω)ᵀ of (U2), m/s, for the heading e, the offset l (m) and the inputs
/// `[v, ω]` (m/s, rad/s).
#[inline]
pub fn hand_point_velocity(e: &Vector2<f64>, l: f64, [v, omega]: [f64; 2]) -> Vector2<f64> {
    v * e + l * omega * normal(e)
}

/// The inputs `[v, ω]` (m/s, rad/s) of (U3) that give the hand point the velocity u (m/s).
#[inline]
pub fn inputs_for(e: &Vector2<f64>, l: f64, u: &Vector2<f64>) -> [f64; 2] {
    [e.dot(u), normal(e).dot(u) / l]
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        /// (U2) against the kinematics (U1): the hand point after a small step of (U1), by
        /// central differences, moves at M(θ)(v, ω).
        #[test]
        fn the_hand_point_moves_at_m_times_the_inputs(
            x in -10.0..10.0f64, y in -10.0..10.0f64, theta in -7.0..7.0f64,
            l in 0.05..2.0f64, v in -3.0..3.0f64, omega in -5.0..5.0f64,
        ) {
            // (U1) solved exactly for constant inputs over a time s: the axle moves along a chord
            // of length v k(s) in the mean direction θ + ω s / 2, k(s) = 2 sin(ω s / 2) / ω
            let at = |s: f64| {
                let k = if omega == 0.0 { s } else { 2.0 * (omega * s / 2.0).sin() / omega };
                let c = Vector2::new(x, y) + v * k * heading(theta + omega * s / 2.0);
                hand_point(&c, &heading(theta + omega * s), l)
            };
            let h = 1e-5;
            let rate = (at(h) - at(-h)) / (2.0 * h);
            let model = hand_point_velocity(&heading(theta), l, [v, omega]);
            prop_assert!((rate - model).norm() < 1e-7 * (1.0 + model.norm()), "{rate} vs {model}");
        }

        /// (U3) inverts (U2): the inputs for u give the hand point the velocity u, for every
        /// heading.
        #[test]
        fn the_inputs_realise_any_hand_point_velocity(
            theta in -7.0..7.0f64, l in 0.05..2.0f64, ux in -5.0..5.0f64, uy in -5.0..5.0f64,
        ) {
            let e = heading(theta);
            let u = Vector2::new(ux, uy);
            let back = hand_point_velocity(&e, l, inputs_for(&e, l, &u));
            prop_assert!((back - u).norm() < 1e-12 * (1.0 + u.norm() / l));
        }
    }

    #[test]
    fn a_unicycle_facing_x_drives_ahead_and_turns_for_a_sideways_velocity() {
        let e = heading(0.0);
        // ahead: pure speed; to the left: pure turn rate, u_y / l
        assert_eq!(inputs_for(&e, 0.5, &Vector2::new(2.0, 0.0)), [2.0, 0.0]);
        assert_eq!(inputs_for(&e, 0.5, &Vector2::new(0.0, 1.0)), [0.0, 2.0]);
    }
}
