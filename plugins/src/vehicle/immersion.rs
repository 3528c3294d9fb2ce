//! A vehicle immersed in a medium (a wind, a current: [`cohort::medium`]): its linear drag D_ν of
//! (5) acts on its velocity relative to the fluid, ν − R(η)ᵀ w(t, ξ), so that
//!
//! ```text
//! m ν̇ + ω × (m ν) + D_ν (ν − Rᵀ w(t, ξ)) = F + Rᵀ G         (rigid body)
//! ξ̈ = R u + G/m − D_ξ(η) (ξ̇ − w(t, ξ))                      (reduced model)
//! ```
//!
//! The angular drag D_ω ω and the mass are unchanged (the model has no added mass and no
//! moment from the flow), and a vehicle without linear drag (the paper's quadrotors, D_ν = 0)
//! feels nothing: its medium is not even evaluated. In a fluid at rest the plant computes
//! exactly what it computed before media existed.

use std::sync::Arc;

use nalgebra::{Matrix3, Vector3};

use cohort::lane::Real;
use cohort::medium::{Media, Medium};
use cohort::prelude::*;

/// The medium a vehicle feels through its drag, if any.
pub(crate) struct Immersion {
    medium: Option<Arc<Medium>>,
}

impl Immersion {
    /// The vehicle's immersion in the medium `name` of `media` (none: fluid at rest); an error on
    /// the spec's `medium` when the world declares media but not this one.
    pub(crate) fn new(media: &Media, name: Option<&str>, linear_damping: [f64; 3]) -> Result<Self, BuildError> {
        let medium = match name {
            None => None,
            Some(name) => media.immersed_in(name).map_err(|message| BuildError::field("medium", message))?,
        };
        let feels = linear_damping.iter().any(|&d| d != 0.0);
        Ok(Immersion { medium: medium.filter(|_| feels) })
    }

    /// ν − Rᵀ w(t, ξ): the body velocity relative to the fluid, for the state x = (ξ, …).
    #[inline]
    pub(crate) fn body_relative<R: Real>(&self, t: f64, x: &[R], r: &Matrix3<R>, nu: &Vector3<R>) -> Vector3<R> {
        match &self.medium {
            None => *nu,
            Some(m) => nu - r.transpose() * fluid_velocity(m, t, x),
        }
    }

    /// ξ̇ − w(t, ξ): the inertial velocity relative to the fluid, for the state x = (ξ, …).
    #[inline]
    pub(crate) fn relative<R: Real>(&self, t: f64, x: &[R], velocity: &Vector3<R>) -> Vector3<R> {
        match &self.medium {
            None => *velocity,
            Some(m) => velocity - fluid_velocity(m, t, x),
        }
    }
}

/// w(t, ξ) at the position x[0..3] of each lane (the medium is a function of `f64`).
fn fluid_velocity<R: Real>(m: &Medium, t: f64, x: &[R]) -> Vector3<R> {
    debug_assert!(R::LANES <= 4);
    let at: [Vector3<f64>; 4] = std::array::from_fn(|k| {
        if k < R::LANES {
            m.velocity(t, &Vector3::new(x[0].lane(k), x[1].lane(k), x[2].lane(k)))
        } else {
            Vector3::zeros()
        }
    });
    Vector3::new(R::from_lanes(|k| at[k].x), R::from_lanes(|k| at[k].y), R::from_lanes(|k| at[k].z))
}

#[cfg(test)]
mod tests {
    use cohort::build::World;
    use cohort::harness::Harness;
    use cohort::medium::{Media, Medium};
    use cohort::prelude::*;
    use nalgebra::Vector3;

    use crate::signals;
    use crate::vehicle::{Axis, SpatialVehicleSpec, VehicleModel};

    /// The paper's AUV (m = 11.85 kg, D_ν = diag(0.85, 3.11, 0.24)), neutrally buoyant so that
    /// only the current moves it.
    fn auv(model: VehicleModel, medium: Option<&str>) -> SpatialVehicleSpec {
        SpatialVehicleSpec {
            mass: 11.85,
            inertia: [0.26, 2.51, 0.27],
            linear_damping: [0.85, 3.11, 0.24],
            angular_damping: [0.01, 1.61, 1.28],
            buoyancy: 11.85 * 9.81,
            thrust_axis: Axis::X,
            model,
            visual_scale: 1.0,
            medium: medium.map(str::to_string),
        }
    }

    fn world(media: Media) -> World {
        World { gravity: Vector3::new(0.0, 0.0, -9.81), seed: cohort::random::RunSeed(0), media }
    }

    /// Integrates the plant at rest, without thrust or torque, for `duration` with RK4 at 1 ms,
    /// and returns the states every second.
    fn drift(spec: &SpatialVehicleSpec, world: World, duration: f64) -> Vec<(f64, Vec<f64>)> {
        let mut h = Harness::in_world(world);
        let plant = spec.build(&mut h.context("auv", Part::Plant, None)).unwrap();
        let mut bus = h.bus::<AgentBus>();
        let mut message = h.bus::<MessageBus>();
        h.signal::<[f64; 4], AgentBus>(signals::ACTUATION).unwrap().set(&mut bus, [0.0; 4]);
        let mut x = vec![0.0; 12];
        plant.initial_state(&InitialCondition::default(), &mut x).unwrap();
        let step = 1e-3;
        let steps = (duration / step).round() as usize;
        let mut f = |t: f64, x: &[f64]| {
            let mut dx = vec![0.0; 12];
            plant.observe(x, &mut message, &mut bus, &mut BodyState::default());
            plant.derivative(t, x, &bus, &mut dx, &mut message);
            dx
        };
        let mut out = vec![(0.0, x.clone())];
        for k in 0..steps {
            let t = k as f64 * step;
            let k1 = f(t, &x);
            let at = |k: &[f64], c: f64| x.iter().zip(k).map(|(a, b)| a + c * b).collect::<Vec<_>>();
            let k2 = f(t + 0.5 * step, &at(&k1, 0.5 * step));
            let k3 = f(t + 0.5 * step, &at(&k2, 0.5 * step));
            let k4 = f(t + step, &at(&k3, step));
            for i in 0..12 {
                x[i] += step / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
            }
            if (k + 1) % 1000 == 0 {
                out.push(((k + 1) as f64 * step, x.clone()));
            }
        }
        out
    }

    /// An AUV at rest in a uniform current w, aligned with its body axes and without thrust,
    /// drifts with the drag's exact first-order solution along each axis:
    /// v_i(t) = w_i (1 − e^(−D_i t / m)), ξ_i(t) = w_i (t − (m / D_i)(1 − e^(−D_i t / m)))
    /// (the plant has no added mass: m is the whole mass), and it does not turn.
    #[test]
    fn a_current_carries_a_vehicle_at_rest_with_the_first_order_drag_solution() {
        let w = Vector3::new(0.4, -0.3, 0.2);
        let (m, d) = (11.85, [0.85, 3.11, 0.24]);
        for model in [VehicleModel::RigidBody, VehicleModel::Reduced] {
            let media = Media::from_media([("water".to_string(), Medium::uniform(w))]);
            for (t, x) in drift(&auv(model, Some("water")), world(media), 20.0) {
                for i in 0..3 {
                    let decay = (-d[i] * t / m).exp();
                    let (v, p) = (w[i] * (1.0 - decay), w[i] * (t - m / d[i] * (1.0 - decay)));
                    // body velocity (rigid body) or inertial velocity (reduced): the same, R = I
                    assert!((x[6 + i] - v).abs() < 1e-10, "{model:?}, t = {t}, axis {i}: v = {} vs {v}", x[6 + i]);
                    assert!((x[i] - p).abs() < 1e-9, "{model:?}, t = {t}, axis {i}: ξ = {} vs {p}", x[i]);
                }
                assert!(x[3..6].iter().chain(&x[9..12]).all(|&v| v == 0.0), "{model:?}: it turned at t = {t}");
            }
        }
    }

    /// A vehicle that names no medium, or is in a world without media, or has no linear drag,
    /// feels nothing; a world that declares media refuses a name it does not declare.
    #[test]
    fn only_a_vehicle_with_drag_in_a_declared_medium_feels_it() {
        let w = Vector3::new(0.4, 0.0, 0.0);
        let current = || Media::from_media([("water".to_string(), Medium::uniform(w))]);
        let still = |spec: &SpatialVehicleSpec, media: Media| drift(spec, world(media), 2.0).last().unwrap().1.clone();
        assert!(still(&auv(VehicleModel::RigidBody, None), current()).iter().all(|&v| v == 0.0));
        assert!(still(&auv(VehicleModel::RigidBody, Some("water")), Media::default()).iter().all(|&v| v == 0.0));
        let mut dragless = auv(VehicleModel::RigidBody, Some("water"));
        dragless.linear_damping = [0.0; 3];
        assert!(still(&dragless, current()).iter().all(|&v| v == 0.0));
        let mut h = Harness::in_world(world(current()));
        match auv(VehicleModel::RigidBody, Some("air")).build(&mut h.context("auv", Part::Plant, None)) {
            Err(BuildError::Field { field, message }) => {
                assert_eq!(field, "medium");
                assert!(message.contains("`air`") && message.contains("`water`"), "{message}");
            }
            Err(e) => panic!("expected a field error, got {e}"),
            Ok(_) => panic!("a medium the world does not declare should be refused"),
        }
    }
}
