//! Integrators of ẋ = F(t, x): the classic fixed-step RK4 ([`Rk4`]) and the adaptive
//! Dormand–Prince 5(4) pair with error control ([`DormandPrince`]).
//!
//! Both are generic over [`OdeSystem`] and allocate their stage buffers once. The run loop
//! (`simulate.rs`) drives the network's own fused RK4 (`network/step.rs`) or this module's
//! Dormand–Prince stepper, as the spec's `time.integrator` says.

mod dormand_prince;
mod rk4;

pub use dormand_prince::{AdaptiveRun, DormandPrince, StepControl, StepTooSmall, Tolerances};
pub use rk4::Rk4;

/// A system of ordinary differential equations ẋ = F(t, x).
pub trait OdeSystem {
    /// The dimension of x.
    fn dim(&self) -> usize;
    /// Writes F(t, x) into `dx`.
    fn derivative(&mut self, t: f64, x: &[f64], dx: &mut [f64]);
}

/// out = x + a·k
#[inline]
fn axpy(out: &mut [f64], x: &[f64], a: f64, k: &[f64]) {
    for ((o, &xi), &ki) in out.iter_mut().zip(x).zip(k) {
        *o = xi + a * ki;
    }
}

#[cfg(test)]
pub(crate) mod test_systems {
    use super::OdeSystem;

    /// ẋ = A x with A = [[0, 1], [-1, -0.2]]: a damped oscillator. Exact solution through the
    /// matrix exponential, written out: x(t) = e^{-0.1 t} (c cos ωt + s sin ωt), ω² = 0.99.
    pub struct Damped;

    impl OdeSystem for Damped {
        fn dim(&self) -> usize {
            2
        }
        fn derivative(&mut self, _t: f64, x: &[f64], dx: &mut [f64]) {
            dx[0] = x[1];
            dx[1] = -x[0] - 0.2 * x[1];
        }
    }

    /// The exact solution from x(0) = (1, 0): x = e^{-t/10}(cos ωt + (0.1/ω) sin ωt).
    pub fn exact(t: f64) -> [f64; 2] {
        let w = 0.99f64.sqrt();
        let e = (-0.1 * t).exp();
        let x = e * ((w * t).cos() + 0.1 / w * (w * t).sin());
        let v = e * (-(w * t).sin() / w) * (0.1 * 0.1 + w * w);
        [x, v]
    }

    /// The Euclidean distance of x from the exact solution at t.
    pub fn distance(x: &[f64], t: f64) -> f64 {
        let e = exact(t);
        ((x[0] - e[0]).powi(2) + (x[1] - e[1]).powi(2)).sqrt()
    }
}
