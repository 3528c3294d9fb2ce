//! The adaptive Dormand–Prince 5(4) pair (J. R. Dormand and P. J. Prince, "A family of embedded
//! Runge–Kutta formulae", J. Comp. Appl. Math. 6, 1980; the RK5(4)7M tableau).
//!
//! Seven stages; the fifth-order solution is propagated (local extrapolation) and the embedded
//! fourth-order one only gives the error estimate. The last stage is F(t + h, x(t + h)), the
//! first stage of the next step ("first same as last", FSAL), so an accepted step costs six
//! evaluations of F when the caller reuses it ([`DormandPrince::accept`] does).
//!
//! ```text
//! c   | a
//! 0   |
//! 1/5 | 1/5
//! 3/10| 3/40        9/40
//! 4/5 | 44/45      −56/15      32/9
//! 8/9 | 19372/6561 −25360/2187 64448/6561 −212/729
//! 1   | 9017/3168  −355/33     46732/5247 49/176  −5103/18656
//! 1   | 35/384     0           500/1113   125/192 −2187/6784    11/84
//! b   | 35/384     0           500/1113   125/192 −2187/6784    11/84    0
//! b*  | 5179/57600 0           7571/16695 393/640 −92097/339200 187/2100 1/40
//! ```
//!
//! The error of a step is the scaled RMS norm of e = x₅ − x₄ = h Σ (bᵢ − b*ᵢ) kᵢ:
//!
//! ```text
//! err = sqrt( mean_i ( e_i / (atol + rtol · max(|x_i|, |x_new_i|)) )² )
//! ```
//!
//! and a step is accepted when err ≤ 1. [`StepControl`] chooses the next step (an elementary
//! controller: h · 0.9 · err^(−1/5), the factor kept in [0.2, 5], and at most 1 right after a
//! rejection).

use super::OdeSystem;

/// The nodes c of the tableau.
const C: [f64; 7] = [0.0, 1.0 / 5.0, 3.0 / 10.0, 4.0 / 5.0, 8.0 / 9.0, 1.0, 1.0];

/// The rows of a: stage s is formed from the first s derivatives.
const A: [[f64; 6]; 7] = [
    [0.0; 6],
    [1.0 / 5.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0],
    [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0],
    [19372.0 / 6561.0, -25360.0 / 2187.0, 64448.0 / 6561.0, -212.0 / 729.0, 0.0, 0.0],
    [9017.0 / 3168.0, -355.0 / 33.0, 46732.0 / 5247.0, 49.0 / 176.0, -5103.0 / 18656.0, 0.0],
    // the fifth-order weights b: stage 7 is the new state
    [35.0 / 384.0, 0.0, 500.0 / 1113.0, 125.0 / 192.0, -2187.0 / 6784.0, 11.0 / 84.0],
];

/// The fourth-order weights b*.
const B4: [f64; 7] =
    [5179.0 / 57600.0, 0.0, 7571.0 / 16695.0, 393.0 / 640.0, -92097.0 / 339200.0, 187.0 / 2100.0, 1.0 / 40.0];

/// b − b*, the weights of the error estimate.
const E: [f64; 7] =
    [71.0 / 57600.0, 0.0, -71.0 / 16695.0, 71.0 / 1920.0, -17253.0 / 339200.0, 22.0 / 525.0, -1.0 / 40.0];

/// The tolerances of the error control: a component's error is measured against
/// atol + rtol · |x_i|.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tolerances {
    /// Relative tolerance (≥ 0).
    pub rtol: f64,
    /// Absolute tolerance (> 0), in the state's units.
    pub atol: f64,
}

/// The step-size controller and its limits: after a step of length h with error err, the next
/// step is h · clamp(safety · err^(−1/5), min_factor, max_factor), at most h after a rejection,
/// within [min_step, max_step].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepControl {
    /// The fraction of the optimal step taken, 0.9.
    pub safety: f64,
    /// The largest shrink in one step, 0.2.
    pub min_factor: f64,
    /// The largest growth in one step, 5.
    pub max_factor: f64,
    /// The shortest step, s: a step that would have to be shorter fails.
    pub min_step: f64,
    /// The longest step, s.
    pub max_step: f64,
}

impl StepControl {
    /// The standard controller (0.9, [0.2, 5]) with these step limits.
    pub fn new(min_step: f64, max_step: f64) -> Self {
        StepControl { safety: 0.9, min_factor: 0.2, max_factor: 5.0, min_step, max_step }
    }

    /// The next step after a step of length h with error `err` (accepted when err ≤ 1; a NaN
    /// error counts as infinite). `after_rejection`: the step was accepted after a rejection
    /// from the same point, so it does not grow. Not clamped to `min_step` (the caller decides
    /// what a step below it means).
    pub fn next(&self, h: f64, err: f64, after_rejection: bool) -> f64 {
        let factor = if err.is_nan() || err == f64::INFINITY {
            self.min_factor
        } else if err == 0.0 {
            self.max_factor
        } else {
            (self.safety * err.powf(-0.2)).clamp(self.min_factor, self.max_factor)
        };
        let factor = if after_rejection || err > 1.0 { factor.min(1.0) } else { factor };
        (h * factor).min(self.max_step)
    }
}

/// What an adaptive integration did.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct AdaptiveRun {
    /// Accepted steps.
    pub steps: u64,
    /// Rejected steps (retried with a shorter step).
    pub rejected_steps: u64,
    /// Evaluations of F.
    pub evaluations: u64,
}

/// The error control asked for a step shorter than the shortest allowed.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
#[error(
    "at t = {t} s the step would have to be shorter than min_step = {min_step} s (the error of the last try was {error:.3e} times the tolerance)"
)]
pub struct StepTooSmall {
    /// Where the integration stopped, s.
    pub t: f64,
    /// The shortest step.
    pub min_step: f64,
    /// The scaled error of the last try (infinite when it was not finite).
    pub error: f64,
}

/// The Dormand–Prince 5(4) stepper, with its seven stage buffers, the stage state and the
/// candidate state allocated once.
pub struct DormandPrince {
    k: [Vec<f64>; 7],
    y: Vec<f64>,
    candidate: Vec<f64>,
    tolerances: Tolerances,
}

impl DormandPrince {
    /// A stepper for systems of dimension `dim`.
    pub fn new(dim: usize, tolerances: Tolerances) -> Self {
        DormandPrince {
            k: std::array::from_fn(|_| vec![0.0; dim]),
            y: vec![0.0; dim],
            candidate: vec![0.0; dim],
            tolerances,
        }
    }

    /// The tolerances.
    pub fn tolerances(&self) -> Tolerances {
        self.tolerances
    }

    /// The buffer of k1 = F(t, x), for a caller that evaluates it itself before
    /// [`attempt`](DormandPrince::attempt).
    pub fn k1_mut(&mut self) -> &mut [f64] {
        &mut self.k[0]
    }

    /// Tries a step from (t, x) of length h, with k1 = F(t, x) in [`k1_mut`](Self::k1_mut):
    /// evaluates the six other stages, leaves the fifth-order x(t + h) in
    /// [`candidate`](Self::candidate) and returns its scaled error (∞ when a number is not
    /// finite). x and k1 are unchanged, so a rejected step is retried from them.
    pub fn attempt<S: OdeSystem + ?Sized>(&mut self, sys: &mut S, t: f64, h: f64, x: &[f64]) -> f64 {
        let DormandPrince { k, y, candidate, tolerances } = self;
        for s in 1..7 {
            let out = if s == 6 { &mut *candidate } else { &mut *y };
            let a = &A[s];
            for (i, (o, &xi)) in out.iter_mut().zip(x).enumerate() {
                let mut acc = 0.0;
                for (j, kj) in k[..s].iter().enumerate() {
                    acc += a[j] * kj[i];
                }
                *o = xi + h * acc;
            }
            let state = if s == 6 { &*candidate } else { &*y };
            sys.derivative(t + C[s] * h, state, &mut k[s]);
        }
        let n = x.len();
        if n == 0 {
            return 0.0;
        }
        let Tolerances { rtol, atol } = *tolerances;
        let mut sum = 0.0;
        for i in 0..n {
            let mut e = 0.0;
            for (j, kj) in k.iter().enumerate() {
                e += E[j] * kj[i];
            }
            let scale = atol + rtol * x[i].abs().max(candidate[i].abs());
            let r = h * e / scale;
            sum += r * r;
        }
        let err = (sum / n as f64).sqrt();
        // a NaN or infinity anywhere in the candidate or a stage makes the sum NaN or infinite
        if err.is_finite() && candidate.iter().all(|v| v.is_finite()) { err } else { f64::INFINITY }
    }

    /// The fifth-order state of the last [`attempt`](Self::attempt).
    pub fn candidate(&self) -> &[f64] {
        &self.candidate
    }

    /// The embedded fourth-order state of the last attempt from (x, h): x + h Σ b*ᵢ kᵢ (only the
    /// error estimate uses it; the tests check its order).
    pub fn embedded(&self, x: &[f64], h: f64, out: &mut [f64]) {
        for (i, (o, &xi)) in out.iter_mut().zip(x).enumerate() {
            let mut acc = 0.0;
            for (j, kj) in self.k.iter().enumerate() {
                acc += B4[j] * kj[i];
            }
            *o = xi + h * acc;
        }
    }

    /// Accepts the last attempt: x becomes the candidate, and k1 the last stage (FSAL: it is
    /// F(t + h, x(t + h))).
    pub fn accept(&mut self, x: &mut [f64]) {
        x.copy_from_slice(&self.candidate);
        self.k.swap(0, 6);
    }

    /// A first step from (t, x) with k1 = F(t, x) in place (Hairer, Nørsett and Wanner's
    /// estimate without its extra evaluation): h = 0.01 ‖x‖/‖F‖ in the tolerances' scaled
    /// norm, 1e-6 s when either is tiny, within the controller's limits.
    pub fn initial_step(&self, x: &[f64], control: &StepControl) -> f64 {
        let Tolerances { rtol, atol } = self.tolerances;
        let n = x.len().max(1) as f64;
        let (mut d0, mut d1) = (0.0, 0.0);
        for (&xi, &fi) in x.iter().zip(&self.k[0]) {
            let scale = atol + rtol * xi.abs();
            d0 += (xi / scale).powi(2);
            d1 += (fi / scale).powi(2);
        }
        let (d0, d1) = ((d0 / n).sqrt(), (d1 / n).sqrt());
        let h = if d0 < 1e-5 || d1 < 1e-5 || !d1.is_finite() { 1e-6 } else { 0.01 * d0 / d1 };
        h.clamp(control.min_step, control.max_step)
    }

    /// One step of fixed length h (no error control): x becomes the fifth-order x(t + h).
    pub fn step<S: OdeSystem + ?Sized>(&mut self, sys: &mut S, t: f64, h: f64, x: &mut [f64]) {
        sys.derivative(t, x, &mut self.k[0]);
        self.attempt(sys, t, h, x);
        self.accept(x);
    }

    /// Integrates from t0 to t1 under error control, starting with `h0` (or
    /// [`initial_step`](Self::initial_step)), landing exactly on t1.
    pub fn integrate<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &mut S,
        t0: f64,
        t1: f64,
        x: &mut [f64],
        control: &StepControl,
        h0: Option<f64>,
    ) -> Result<AdaptiveRun, StepTooSmall> {
        let mut run = AdaptiveRun::default();
        sys.derivative(t0, x, &mut self.k[0]);
        run.evaluations += 1;
        let mut h = h0.unwrap_or_else(|| self.initial_step(x, control));
        let mut t = t0;
        while t < t1 {
            let mut rejected = false;
            loop {
                let land = t + h >= t1;
                let step = if land { t1 - t } else { h };
                let err = self.attempt(sys, t, step, x);
                run.evaluations += 6;
                if err <= 1.0 {
                    let next = control.next(step, err, rejected);
                    h = if land { next.max(h.min(control.max_step)) } else { next };
                    self.accept(x);
                    run.steps += 1;
                    t = if land { t1 } else { t + step };
                    break;
                }
                run.rejected_steps += 1;
                rejected = true;
                if step <= control.min_step {
                    return Err(StepTooSmall { t, min_step: control.min_step, error: err });
                }
                h = control.next(step, err, true).max(control.min_step);
            }
        }
        Ok(run)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::integrate::test_systems::{Damped, distance};

    /// The global error at t = 10 of the propagated fifth-order solution after `steps` fixed
    /// steps. (The embedded solution is never propagated, so its order is checked on one
    /// step's local error, below.)
    fn fifth_order_error(steps: usize) -> f64 {
        let mut dp = DormandPrince::new(2, Tolerances { rtol: 1.0, atol: 1.0 });
        let mut x = [1.0, 0.0];
        let h = 10.0 / steps as f64;
        for k in 0..steps {
            dp.step(&mut Damped, k as f64 * h, h, &mut x);
        }
        distance(&x, 10.0)
    }

    /// The error after one step of length h from the exact x(0), of the fifth- and of the
    /// fourth-order solution.
    fn local_errors(h: f64) -> (f64, f64) {
        let mut dp = DormandPrince::new(2, Tolerances { rtol: 1.0, atol: 1.0 });
        let x = [1.0, 0.0];
        Damped.derivative(0.0, &x, dp.k1_mut());
        dp.attempt(&mut Damped, 0.0, h, &x);
        let mut four = [0.0; 2];
        dp.embedded(&x, h, &mut four);
        (distance(dp.candidate(), h), distance(&four, h))
    }

    #[test]
    fn the_propagated_solution_is_fifth_order() {
        // halving h divides the global error by 2^5 = 32
        let coarse = fifth_order_error(50);
        let fine = fifth_order_error(100);
        let order = (coarse / fine).log2();
        assert!((order - 5.0).abs() < 0.15, "observed order {order}");
        assert!(fine < 2e-8, "{fine}");
    }

    #[test]
    fn the_embedded_solution_is_fourth_order() {
        // local errors are O(h^(p+1)): halving h divides them by 2^6 and 2^5
        let (five_coarse, four_coarse) = local_errors(0.2);
        let (five_fine, four_fine) = local_errors(0.1);
        let five = (five_coarse / five_fine).log2();
        let four = (four_coarse / four_fine).log2();
        assert!((five - 6.0).abs() < 0.2, "local order of the fifth-order solution {five}");
        assert!((four - 5.0).abs() < 0.2, "local order of the embedded solution {four}");
        assert!(four_fine > 10.0 * five_fine, "{four_fine} {five_fine}");
    }

    fn adaptive_error(tol: f64) -> (f64, AdaptiveRun) {
        let mut dp = DormandPrince::new(2, Tolerances { rtol: tol, atol: tol });
        let mut x = [1.0, 0.0];
        let run = dp.integrate(&mut Damped, 0.0, 10.0, &mut x, &StepControl::new(1e-12, 10.0), None).unwrap();
        (distance(&x, 10.0), run)
    }

    #[test]
    fn the_global_error_follows_the_tolerance() {
        let mut errors = Vec::new();
        for tol in [1e-4, 1e-6, 1e-8, 1e-10] {
            let (err, run) = adaptive_error(tol);
            // every accepted and rejected step costs six evaluations, plus the first k1
            assert_eq!(run.evaluations, 1 + 6 * (run.steps + run.rejected_steps));
            errors.push(err);
            // the global error is within a small multiple of the tolerance
            assert!(err < 20.0 * tol && err > 1e-3 * tol, "tol {tol}: error {err}");
        }
        // a hundred times tighter gives a roughly hundred times smaller error (tolerance
        // proportionality: between 20x and 500x per two decades)
        for w in errors.windows(2) {
            let ratio = w[0] / w[1];
            assert!(ratio > 20.0 && ratio < 500.0, "ratio {ratio} in {errors:?}");
        }
    }

    #[test]
    fn the_step_grows_and_shrinks_within_its_limits() {
        let c = StepControl::new(1e-6, 0.5);
        assert_eq!(c.next(0.1, 0.0, false), 0.5); // 5x capped by max_step
        assert_eq!(c.next(0.01, 0.0, false), 0.05);
        assert_eq!(c.next(0.1, 1e9, false), 0.1 * 0.2);
        assert_eq!(c.next(0.1, f64::NAN, false), 0.1 * 0.2);
        assert!((c.next(0.1, 1.0, false) - 0.09).abs() < 1e-15);
        assert_eq!(c.next(0.1, 1e-6, true), 0.1); // no growth right after a rejection
    }

    #[test]
    fn a_step_that_cannot_meet_the_tolerance_fails_at_min_step() {
        struct Blows;
        impl OdeSystem for Blows {
            fn dim(&self) -> usize {
                1
            }
            fn derivative(&mut self, t: f64, _x: &[f64], dx: &mut [f64]) {
                dx[0] = if t > 0.5 { f64::NAN } else { 1.0 };
            }
        }
        let mut dp = DormandPrince::new(1, Tolerances { rtol: 1e-6, atol: 1e-6 });
        let mut x = [0.0];
        let err = dp.integrate(&mut Blows, 0.0, 1.0, &mut x, &StepControl::new(1e-3, 0.1), None).unwrap_err();
        assert!(err.t <= 0.5 && err.t > 0.49, "{err}");
        assert_eq!(err.error, f64::INFINITY);
        assert!((x[0] - err.t).abs() < 1e-12, "x stays at the last accepted state");
    }
}
