//! Fixed-step integration: the classic fourth-order Runge–Kutta method.

use super::{OdeSystem, axpy};

/// The classic RK4 stepper, with its stage buffers allocated once:
///
/// ```text
/// k1 = F(t, x)            k2 = F(t + h/2, x + h/2 k1)
/// k3 = F(t + h/2, x + h/2 k2)    k4 = F(t + h, x + h k3)
/// x(t + h) = x + h/6 (k1 + 2 k2 + 2 k3 + k4)
/// ```
///
/// Its local error is O(h⁵) and its global error O(h⁴).
pub struct Rk4 {
    k1: Vec<f64>,
    k2: Vec<f64>,
    k3: Vec<f64>,
    k4: Vec<f64>,
    tmp: Vec<f64>,
}

impl Rk4 {
    /// A stepper for systems of dimension `dim`.
    pub fn new(dim: usize) -> Self {
        Rk4 { k1: vec![0.0; dim], k2: vec![0.0; dim], k3: vec![0.0; dim], k4: vec![0.0; dim], tmp: vec![0.0; dim] }
    }

    /// Advances x from t to t + h.
    pub fn step<S: OdeSystem + ?Sized>(&mut self, sys: &mut S, t: f64, h: f64, x: &mut [f64]) {
        sys.derivative(t, x, &mut self.k1);
        self.step_from_k1(sys, t, h, x);
    }

    /// The buffer of k1, for a caller that evaluates F(t, x) itself (to record what that
    /// evaluation computed) before calling [`step_from_k1`](Rk4::step_from_k1).
    pub fn k1_mut(&mut self) -> &mut [f64] {
        &mut self.k1
    }

    /// Advances x from t to t + h, with k1 = F(t, x) already in [`k1_mut`](Rk4::k1_mut).
    pub fn step_from_k1<S: OdeSystem + ?Sized>(&mut self, sys: &mut S, t: f64, h: f64, x: &mut [f64]) {
        let Rk4 { k1, k2, k3, k4, tmp } = self;
        axpy(tmp, x, 0.5 * h, k1);
        sys.derivative(t + 0.5 * h, tmp, k2);
        axpy(tmp, x, 0.5 * h, k2);
        sys.derivative(t + 0.5 * h, tmp, k3);
        axpy(tmp, x, h, k3);
        sys.derivative(t + h, tmp, k4);
        let c = h / 6.0;
        for i in 0..x.len() {
            x[i] += c * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i]);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::integrate::test_systems::{Damped, distance, exact};

    fn error_at(t_end: f64, steps: usize) -> f64 {
        let mut rk = Rk4::new(2);
        let mut x = [1.0, 0.0];
        let h = t_end / steps as f64;
        for k in 0..steps {
            rk.step(&mut Damped, k as f64 * h, h, &mut x);
        }
        distance(&x, t_end)
    }

    #[test]
    fn the_exact_solution_satisfies_the_equation() {
        // sanity of the reference itself: dx/dt by central difference matches A x
        let (t, h) = (1.3, 1e-5);
        let (a, b) = (exact(t + h), exact(t - h));
        let x = exact(t);
        assert!(((a[0] - b[0]) / (2.0 * h) - x[1]).abs() < 1e-8);
        assert!(((a[1] - b[1]) / (2.0 * h) - (-x[0] - 0.2 * x[1])).abs() < 1e-8);
    }

    #[test]
    fn rk4_is_fourth_order() {
        // halving h divides the global error by 2^4 = 16
        let coarse = error_at(10.0, 100);
        let fine = error_at(10.0, 200);
        let order = (coarse / fine).log2();
        assert!((order - 4.0).abs() < 0.1, "observed order {order}");
        assert!(fine < 1e-6);
    }
}
