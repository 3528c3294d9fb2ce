//! The adaptive steps of a run with `integrator: DormandPrince(...)`.

use super::RunStats;
use crate::error::RunError;
use crate::integrate::{DormandPrince, OdeSystem, StepControl, StepTooSmall, Tolerances};
use crate::run::engine::Engine;
use crate::spec::{IntegratorSpec, Positive, TimeSpec};

/// The Dormand–Prince stepper of a run (the step it tries next is the run's, in its cursor).
pub(super) struct Adaptive {
    stepper: DormandPrince,
    control: StepControl,
    /// The step the spec asks to start with.
    initial_step: Option<f64>,
}

impl Adaptive {
    /// The stepper a spec's time asks for (`None` for RK4).
    pub fn for_time(time: &TimeSpec, dim: usize) -> Option<Adaptive> {
        match time.integrator {
            IntegratorSpec::Rk4 => None,
            IntegratorSpec::DormandPrince { rtol, atol, min_step, max_step, initial_step } => Some(Adaptive {
                stepper: DormandPrince::new(dim, Tolerances { rtol: rtol.get(), atol: atol.get() }),
                control: StepControl::new(
                    min_step.map_or(1e-10 * time.duration, Positive::get),
                    max_step.map_or(time.duration, Positive::get),
                ),
                initial_step: initial_step.map(Positive::get),
            }),
        }
    }

    /// One accepted step from the run's accepted state (t, x), whose first stage the engine has
    /// just evaluated (k1 is taken from it: a retried step never evaluates it again), landing on
    /// the boundary b when the step reaches it. Rejected tries (an error above the tolerance,
    /// or a number that is not finite) are retried shorter, down to the controller's
    /// `min_step`. Returns the time reached and whether it is b.
    pub fn step(
        &mut self,
        net: &mut Engine<'_>,
        t: f64,
        b: f64,
        eps: f64,
        stats: &mut RunStats,
    ) -> Result<(f64, bool), RunError> {
        self.stepper.k1_mut().copy_from_slice(net.first_stage_derivative());
        // x is the stepper's input while the engine evaluates the trial stages at states of the
        // stepper's own (in the executor's trial buffer); it goes back into the run below
        let mut x = std::mem::take(&mut net.state.x);
        let mut h = match net.state.cursor.h.or(self.initial_step) {
            Some(h) => h,
            None => self.stepper.initial_step(&x, &self.control),
        };
        let mut rejected = false;
        let result = loop {
            let land = t + h >= b - eps;
            let step = if land { b - t } else { h };
            let err = self.stepper.attempt(&mut Trials(net), t, step, &x);
            stats.evaluations += 6;
            if err <= 1.0 {
                let next = self.control.next(step, err, rejected);
                net.state.cursor.h = Some(if land { next.max(h) } else { next });
                self.stepper.accept(&mut x);
                stats.steps += 1;
                break Ok(if land { (b, true) } else { (t + step, false) });
            }
            stats.rejected_steps += 1;
            rejected = true;
            if step <= self.control.min_step {
                break Err((step, err));
            }
            h = self.control.next(step, err, true).max(self.control.min_step);
        };
        net.state.x = x;
        match result {
            Ok((t_next, landed)) => {
                net.state.t = t_next;
                Ok((t_next, landed))
            }
            Err((step, err)) => Err(self.give_up(net, t, step, err)),
        }
    }

    /// The error of a step that failed at the shortest step: a number that is not finite
    /// (named, with where it began), or an error control that cannot be satisfied.
    fn give_up(&self, net: &mut Engine<'_>, t: f64, h: f64, err: f64) -> RunError {
        let candidate = self.stepper.candidate();
        match candidate.iter().position(|v| !v.is_finite()) {
            Some(k) if err.is_infinite() => {
                let x = net.state.x.clone();
                let what = match net.locate_blow_up(t, h, &x) {
                    Some(origin) => format!("{} (where it began: {origin})", net.describe_state_index(k)),
                    None => net.describe_state_index(k),
                };
                RunError::NonFinite { t: t + h, what, value: candidate[k] }
            }
            _ => RunError::StepTooSmall(StepTooSmall { t, min_step: self.control.min_step, error: err }),
        }
    }
}

/// The run seen by the Dormand–Prince stepper: its evaluations are trial stages, not accepted
/// states.
struct Trials<'e, 'a>(&'e mut Engine<'a>);

impl OdeSystem for Trials<'_, '_> {
    fn dim(&self) -> usize {
        self.0.model.state_dim()
    }

    fn derivative(&mut self, t: f64, x: &[f64], dx: &mut [f64]) {
        self.0.trial_derivative(t, x, dx);
    }
}
