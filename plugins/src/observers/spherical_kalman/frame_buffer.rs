//! Late frames: a frame taken at t_c and delivered at t (a camera's pipeline, `Noisy`'s
//! `latency_frames`) is fused at the time it was taken, from a short buffer of the past.
//!
//! The relative position moves by the relative velocity alone, q(t) = q(t_c) + D with
//! D = ∫_{t_c}^{t} u dτ, so the past state the frame measured is the present one moved back by
//! D, exactly. For each of the last n + 1 sample times t_k the buffer keeps D_k (integrated with
//! the filter, Ḋ_k = u) and the attitude R(η_i) at t_k, which turns the frame's body-frame
//! bearing σ into the inertial g_m = R(t_c) σ. The frame taken at t_c then measures
//!
//! ```text
//! (D1)  ĝ_c = (q̂ − D)/|q̂ − D|,  q̂ = g/ρ                  the bearing the estimate predicts at t_c
//! (D2)  y = T_cᵀ g_m                                        T_c a basis of the plane tangent to ĝ_c
//! (D3)  H = T_cᵀ J / |q̂ − D|,  J = ∂q/∂(δg, δc) = [I/ρ  −g ρ′/ρ²]
//! (D4)  the noise of y: (σ_b² + q_v (t − t_c)/|q̂ − D|²) I₂
//! ```
//!
//! and (U3)–(U5) update the present estimate with this H. (D4) adds the velocity noise
//! accumulated since t_c as independent of the present error, which it is a part of: exact as
//! q_v (t − t_c) → 0, and small beside σ_b² for a camera (q_v = 10⁻⁵ m²/s, 33 ms, 5 m: 10⁻⁸
//! against σ_b² = 7.6·10⁻⁵). With D = 0 and t = t_c, ĝ_c = g and T_cᵀ g = 0, so H = [Tᵀ 0]:
//! (D1)–(D4) are (U1)–(U2).
//!
//! A frame is fused once: the buffer keeps the time of the last frame fused, and a pipeline
//! that repeats its first frame while it fills (`Noisy`) gives nothing new.
//!
//! Layout: `[t of the last frame fused, then n + 1 slots (t_k, D_k (3), R(t_k) (9 numbers,
//! column by column)), the newest first]`.

use nalgebra::{Matrix2x4, Matrix3, Vector3};

use super::estimate::{Estimate, kalman_step};
use crate::observers::range_estimate::tangent_plane;

/// Numbers per slot: t_k, D_k, R(t_k).
const SLOT: usize = 13;

/// The buffer of the last n + 1 sample times of an edge.
pub(super) struct FrameBuffer {
    /// n + 1.
    slots: usize,
}

impl FrameBuffer {
    /// A buffer for frames up to `frames` late.
    pub(super) fn new(frames: u32) -> Self {
        FrameBuffer { slots: frames as usize + 1 }
    }

    /// Its numbers in the observer's state.
    pub(super) fn dim(&self) -> usize {
        1 + self.slots * SLOT
    }

    /// At the start: every slot is `t` with no displacement and the attitude `r`, and the frame
    /// at `t` is fused (by the filter's initialisation).
    pub(super) fn init(&self, z: &mut [f64], t: f64, r: &Matrix3<f64>) {
        z[0] = t;
        for s in 0..self.slots {
            Self::write_slot(&mut z[1 + s * SLOT..1 + (s + 1) * SLOT], t, r);
        }
    }

    fn write_slot(slot: &mut [f64], t: f64, r: &Matrix3<f64>) {
        slot[0] = t;
        slot[1..4].fill(0.0);
        slot[4..13].copy_from_slice(r.as_slice());
    }

    /// At a new sample time `t` (attitude `r`): the slots move back one, the oldest is dropped,
    /// and the newest starts at `t`.
    pub(super) fn shift(&self, z: &mut [f64], t: f64, r: &Matrix3<f64>) {
        z.copy_within(1..1 + (self.slots - 1) * SLOT, 1 + SLOT);
        Self::write_slot(&mut z[1..1 + SLOT], t, r);
    }

    /// The time of the last frame fused.
    pub(super) fn last_fused(&self, z: &[f64]) -> f64 {
        z[0]
    }

    /// Remembers that the frame taken at `taken` is fused.
    pub(super) fn set_last_fused(&self, z: &mut [f64], taken: f64) {
        z[0] = taken;
    }

    /// The displacement D since `taken` and the attitude then, if `taken` is a sample time the
    /// buffer still holds.
    pub(super) fn at(&self, z: &[f64], taken: f64) -> Option<(Vector3<f64>, Matrix3<f64>)> {
        (0..self.slots)
            .map(|s| &z[1 + s * SLOT..1 + (s + 1) * SLOT])
            .find(|slot| slot[0] == taken)
            .map(|slot| (Vector3::new(slot[1], slot[2], slot[3]), Matrix3::from_column_slice(&slot[4..13])))
    }

    /// Ḋ_k = u for every slot; the rest of the buffer holds.
    pub(super) fn derivative(&self, dz: &mut [f64], u: &Vector3<f64>) {
        dz.fill(0.0);
        for s in 0..self.slots {
            dz[2 + s * SLOT..5 + s * SLOT].copy_from_slice(u.as_slice());
        }
    }
}

/// (D1)–(D4), then (U3)–(U5): the estimate after a frame of inertial bearing `measured` taken
/// `age` s ago, since when the relative position has moved by `displacement`.
pub(super) fn correct_late(
    e: &Estimate,
    measured: &Vector3<f64>,
    displacement: &Vector3<f64>,
    age: f64,
    velocity_noise: f64,
    bearing_var: f64,
) -> Estimate {
    let back = e.g / e.rho() - displacement;
    let distance = back.norm();
    if distance <= 0.0 || !distance.is_finite() {
        return *e;
    }
    let t = tangent_plane(&(back / distance));
    let y = t.transpose() * measured;
    let h: Matrix2x4<f64> = t.transpose() * e.position_jacobian() / distance;
    let noise_var = bearing_var + velocity_noise * age.max(0.0) / (distance * distance);
    kalman_step(e, &h, &y, noise_var)
}

#[cfg(test)]
mod tests {
    use super::super::range_coordinate::RangeCoordinate;
    use super::*;
    use crate::observers::spherical_kalman::estimate::{correct, tangent_projection};

    fn estimate(g: Vector3<f64>) -> Estimate {
        let mut p = tangent_projection(&g) * 4e-4;
        p[(3, 3)] = 0.04;
        p[(0, 3)] = 1e-3;
        p[(3, 0)] = 1e-3;
        Estimate { g, c: 5.0f64.ln(), p, coordinate: RangeCoordinate::LogRange }
    }

    #[test]
    fn a_frame_taken_now_is_the_update_of_a_frame_on_time() {
        // D = 0, age 0: (D1)–(D4) reduce to (U1)–(U2)
        let g = Vector3::new(1.0, 2.0, 2.0).normalize();
        let e = estimate(g);
        let measured = Vector3::new(1.02, 1.97, 2.01).normalize();
        let on_time = correct(&e, &measured, 1e-4);
        let late = correct_late(&e, &measured, &Vector3::zeros(), 0.0, 1e-5, 1e-4);
        assert!((on_time.g - late.g).norm() < 1e-12);
        assert!((on_time.c - late.c).abs() < 1e-12);
        assert!((on_time.p - late.p).norm() < 1e-12);
    }

    #[test]
    fn a_late_frame_that_agrees_with_the_moved_back_estimate_changes_nothing() {
        // the estimate is right; the frame saw q − D: no innovation, the estimate stays
        let g = Vector3::new(0.0, 0.6, 0.8);
        let e = estimate(g);
        let q = g * 5.0;
        let d = Vector3::new(0.3, -0.2, 0.1);
        let measured = (q - d).normalize();
        let after = correct_late(&e, &measured, &d, 0.033, 1e-5, 1e-4);
        assert!((after.g - g).norm() < 1e-12, "{}", after.g);
        assert!((after.c - e.c).abs() < 1e-12);
        // and the frame still informs: the covariance shrinks
        assert!(after.p.trace() < e.p.trace());
        // taken as a frame of now, the same bearing would move the estimate toward it
        let wrong = correct(&e, &measured, 1e-4);
        assert!((wrong.g - g).norm() > 1e-3);
    }

    #[test]
    fn the_buffer_keeps_the_last_slots_newest_first() {
        let b = FrameBuffer::new(2);
        let mut z = vec![0.0; b.dim()];
        let r = Matrix3::identity();
        b.init(&mut z, 0.0, &r);
        let mut dz = vec![0.0; b.dim()];
        b.derivative(&mut dz, &Vector3::new(1.0, 0.0, 0.0));
        for (k, t) in [0.1, 0.2, 0.3].into_iter().enumerate() {
            // 0.1 s at u = (1, 0, 0) since each slot began
            for (x, d) in z.iter_mut().zip(&dz) {
                *x += 0.1 * d;
            }
            b.shift(&mut z, t, &(r * (k as f64 + 2.0)));
        }
        assert!(b.at(&z, 0.0).is_none(), "dropped");
        let (d, rot) = b.at(&z, 0.1).expect("two frames back");
        assert!((d.x - 0.2).abs() < 1e-12 && rot[(0, 0)] == 2.0, "{d} {rot}");
        let (d, rot) = b.at(&z, 0.3).expect("now");
        assert!(d.norm() == 0.0 && rot[(0, 0)] == 4.0);
    }
}
