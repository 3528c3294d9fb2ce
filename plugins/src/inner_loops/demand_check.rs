//! Whether a vehicle can follow a demanded motion: the attitude resolution (26)–(34) applied
//! to the feedforward alone, before any run.
//!
//! Along ξ_d (the reference and the formation slot, [`Demand`]) the laws ask for
//! μ = D_ξ(η_d) ξ̇_d + ξ̈_d − G/m, the acceleration the thrust must give once the errors are
//! gone. The resolution then needs an attitude η_d with R(η_d) u e_k = μ. Two things stop a run
//! there, whatever the gains:
//!
//! - the arcsin argument of (27), (30) or (33) at or beyond ±1: no attitude realises μ, or only
//!   one at a right angle, where the desired rate η̇_d diverges;
//! - a pitch θ_d near ±π/2, the singularity of the roll-pitch-yaw angles (the run stops at its
//!   `bounds`). Case 1 (thrust along body x) meets it whenever μ is vertical: a nearly buoyant
//!   AUV asked to hover or to stop must point its thrust up or down.
//!
//! η_d depends on itself through D_ξ(η_d): the check resolves three times from the reference's
//! attitude, which settles it for any damping a vehicle has.

use cohort::inner_loop::{Demand, DemandIssue};

use super::attitude_resolution::{ResolutionBounds, resolve_bounded};
use crate::vehicle::euler::EulerTrig;
use crate::vehicle::{Axis, VehicleParams};

/// How near ±1 an arcsin argument, or ±90° a pitch, may come before the check warns: 85°.
const MARGIN_DEG: f64 = 85.0;

/// The resolutions from the reference's attitude to η_d.
const ITERATIONS: usize = 3;

/// The issue of a vehicle with `params` and resolution `bounds` with `demand`, if any.
pub fn demand_issue(params: &VehicleParams, bounds: &ResolutionBounds, demand: &Demand) -> Option<DemandIssue> {
    let axis = params.thrust_axis;
    let mut eta = demand.euler;
    let mut resolution = None;
    for _ in 0..ITERATIONS {
        let trig = EulerTrig::new(&eta);
        let r = trig.rotation();
        let body_velocity = r.transpose() * demand.velocity;
        let mu = params.damping_acceleration(&r, &body_velocity) + demand.acceleration - params.weight / params.mass;
        let res = resolve_bounded(axis, &mu, &eta, &trig, bounds);
        eta = res.attitude;
        resolution = Some((res, mu));
    }
    let (res, mu) = resolution?;
    let limit = MARGIN_DEG.to_radians();
    let pitch = eta.y;
    let speed = demand.velocity.norm();
    let asked = if speed < 1e-3 && demand.acceleration.norm() < 1e-3 {
        "to hover at rest".to_string()
    } else {
        format!("to move at {speed:.2} m/s with acceleration {:.2} m/s²", demand.acceleration.norm())
    };
    let what = if pitch.abs() > limit {
        format!(
            "its reference and formation ask it {asked}, which with thrust along body {} (μ = ({:.2}, {:.2}, {:.2}) m/s²) needs a pitch of {:.1}°, at the roll-pitch-yaw singularity of ±90° where a run stops",
            axis_name(axis),
            mu.x,
            mu.y,
            mu.z,
            pitch.to_degrees()
        )
    } else if bounds.max_tilt.is_none() && res.asin_argument.abs() > limit.sin() {
        format!(
            "its reference and formation ask it {asked}, which with thrust along body {} (μ = ({:.2}, {:.2}, {:.2}) m/s²) puts the resolution's arcsin argument at {:.3}, {} ±1, where no attitude realises μ and the desired rate diverges",
            axis_name(axis),
            mu.x,
            mu.y,
            mu.z,
            res.asin_argument,
            if res.asin_argument.abs() > 1.0 { "beyond" } else { "near" }
        )
    } else {
        return None;
    };
    let remedy = "bound the tilt (`max_tilt` on its `AttitudeCascade`, which then gives only the thrust the bounded attitude can), let the thrust reverse (`reversible_thrust: true`; both need `desired_rate: DirtyDerivative`), or give it a reference that keeps it moving (`Waypoints` with `path: Spline` passes its knots without stopping; it still starts and ends at rest)".to_string();
    Some(DemandIssue { what, remedy })
}

fn axis_name(axis: Axis) -> &'static str {
    match axis {
        Axis::X => "x",
        Axis::Y => "y",
        Axis::Z => "z",
    }
}

#[cfg(test)]
mod tests {
    use nalgebra::Vector3;

    use super::*;

    fn auv() -> VehicleParams {
        // the paper's AUV: m = 11.85 kg, buoyancy 114.2 N against a weight of 116.25 N
        VehicleParams {
            mass: 11.85,
            inertia: Vector3::new(0.26, 2.51, 0.27),
            linear_damping: Vector3::new(0.85, 3.11, 0.24),
            angular_damping: Vector3::new(0.01, 1.61, 1.28),
            weight: Vector3::new(0.0, 0.0, -(11.85 * 9.81 - 114.2)),
            thrust_axis: Axis::X,
        }
    }

    fn demand(velocity: Vector3<f64>) -> Demand {
        Demand { t: 0.0, position: Vector3::zeros(), velocity, acceleration: Vector3::zeros(), euler: Vector3::zeros() }
    }

    /// Hovering needs μ = −G/m, straight up: with thrust on body x that is a pitch of −90°.
    #[test]
    fn an_auv_asked_to_hover_is_warned_of_the_singularity() {
        let issue = demand_issue(&auv(), &ResolutionBounds::default(), &demand(Vector3::zeros())).expect("an issue");
        assert!(issue.what.contains("to hover at rest"), "{}", issue.what);
        assert!(issue.what.contains("pitch of -90.0°"), "{}", issue.what);
        assert!(issue.remedy.contains("max_tilt") && issue.remedy.contains("reversible_thrust"), "{}", issue.remedy);
    }

    /// Cruising at 1 m/s, the drag 0.85/11.85 m/s² ahead dwarfs the net weight's 0.17 m/s²
    /// down: θ_d = asin(−μ_z/|μ|) ≈ −67°, within the margin.
    #[test]
    fn an_auv_cruising_is_not_warned() {
        let params = auv();
        let d = demand(Vector3::new(1.0, 0.0, 0.0));
        assert_eq!(demand_issue(&params, &ResolutionBounds::default(), &d), None);
        // the pitch the check found, by (27): μ = (0.0717, 0, 0.1730)
        let mu: Vector3<f64> = Vector3::new(0.85 / 11.85, 0.0, (11.85 * 9.81 - 114.2) / 11.85);
        let pitch = (-mu.z / mu.norm()).asin().to_degrees();
        assert!((pitch + 67.5).abs() < 0.5, "{pitch}");
    }

    /// A quadrotor hovering has its thrust axis vertical already: nothing to say.
    #[test]
    fn a_quadrotor_asked_to_hover_is_not_warned() {
        let params = VehicleParams {
            mass: 1.0,
            inertia: Vector3::new(0.0127, 0.0125, 0.0227),
            linear_damping: Vector3::zeros(),
            angular_damping: Vector3::zeros(),
            weight: Vector3::new(0.0, 0.0, -9.81),
            thrust_axis: Axis::Z,
        };
        assert_eq!(demand_issue(&params, &ResolutionBounds::default(), &demand(Vector3::zeros())), None);
    }
}
