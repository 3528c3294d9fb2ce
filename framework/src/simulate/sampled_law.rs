//! Laws computed outside the engine at fixed times, their outputs held in between: digital
//! controllers (a Python law, a learned policy, a centralised supervisor).
//!
//! A [`SampledLaw`] of period T is called at every t_k = k·T the run reaches (t_0 = 0 included,
//! the final time excluded: no interval follows it). It reads the run there, the buses after
//! the first stage at t_k, and sets external inputs ([`ExternalInput`]), which the engine holds
//! on [t_k, t_(k+1)):
//!
//! ```text
//! u_i(t) = u_i(t_k)  for t_k ≤ t < t_(k+1),    u(t_k) = κ(t_k, y(t_k))
//! ```
//!
//! a zero-order hold, as a sampled sensor holds its samples. The run lands on every t_k (a step
//! that would cross one ends on it and the grid restarts there, as at a sampled sensor's
//! clock), so the law's times are exact. After the law has set its inputs the first stage at
//! t_k is evaluated again, so that the step from t_k, and what recorders sample at t_k, see
//! the new u(t_k); a run advanced to a t_k calls the laws there before it stops, so that what
//! it shows there is u(t_k) too. Whether the laws have been called at the run's time is part of
//! the run state: a run stopped at t_k and resumed, or a snapshot of it restored, does not call
//! them twice there.

use super::Simulation;
use crate::error::RunError;
use crate::model::{ExternalInput, Model};
use crate::run::RunView;
use crate::run::engine::Engine;

/// A law computed outside the engine every `period` seconds, its outputs external inputs held
/// in between (see the [module](self)).
pub trait SampledLaw: Send + Sync {
    /// Its name, for messages.
    fn name(&self) -> &str;

    /// T, s (positive).
    fn period(&self) -> f64;

    /// Computes u(t_k) from the run at t_k and holds it with [`HeldInputs::set`]. An error stops
    /// the run ([`RunError::Law`]), after the recorders have finished.
    fn update(&mut self, t: f64, run: &RunView<'_>, inputs: &mut HeldInputs) -> Result<(), String>;
}

/// The values the laws set at one t_k, written on the agent bus once all of them have run.
#[derive(Default)]
pub struct HeldInputs {
    stride: usize,
    /// (place on the run's agent bus, length) of each value set, its numbers in `values`.
    writes: Vec<(usize, usize)>,
    values: Vec<f64>,
}

impl HeldInputs {
    /// Holds `value` in agent `agent`'s external input `input` (one of
    /// [`Model::external_inputs`]`(agent)`) from t_k until the law's next time. The value must
    /// have the input's length and be finite.
    pub fn set(&mut self, agent: usize, input: &ExternalInput<'_>, value: &[f64]) -> Result<(), String> {
        if value.len() != input.initial.len() {
            return Err(format!("`{}` takes {} numbers, got {}", input.name, input.initial.len(), value.len()));
        }
        if let Some(v) = value.iter().find(|v| !v.is_finite()) {
            return Err(format!("`{}` takes finite numbers, got {v}", input.name));
        }
        self.writes.push((agent * self.stride + input.offset, value.len()));
        self.values.extend_from_slice(value);
        Ok(())
    }
}

impl Simulation {
    /// Calls `law` every `law.period()` seconds of the run from now on (at the first of its
    /// times at or after the run's time), holding what it sets in between (see
    /// [`SampledLaw`]). A [`reset`](Simulation::reset) keeps the laws; the laws' own state,
    /// if they keep one, is theirs to reset.
    pub fn add_sampled_law(&mut self, law: Box<dyn SampledLaw>) -> Result<(), RunError> {
        let period = law.period();
        if !(period.is_finite() && period > 0.0) {
            return Err(RunError::Setup(format!(
                "the sampled law `{}` has period {period} s; give it a positive period",
                law.name()
            )));
        }
        self.laws.push(law);
        Ok(())
    }

    /// The sampled laws, in the order they were added.
    pub fn sampled_laws(&self) -> impl Iterator<Item = &dyn SampledLaw> {
        self.laws.iter().map(|l| l.as_ref())
    }
}

/// The laws' next time after t (infinite without laws).
pub(super) fn next_law_time(laws: &[Box<dyn SampledLaw>], t: f64, eps: f64) -> f64 {
    laws.iter().map(|l| (((t + eps) / l.period()).floor() + 1.0) * l.period()).fold(f64::INFINITY, f64::min)
}

/// Calls the laws whose time t is (unless they were called at t already), writes what they set
/// and evaluates the first stage at t again with it. Returns whether any was called.
pub(super) fn call_due_laws(
    laws: &mut [Box<dyn SampledLaw>],
    held: &mut HeldInputs,
    model: &Model,
    net: &mut Engine<'_>,
    eps: f64,
) -> Result<bool, RunError> {
    let t = net.state.t;
    if laws.is_empty() || net.state.cursor.laws_called_at == Some(t) {
        return Ok(false);
    }
    let due = |law: &dyn SampledLaw| {
        let k = (t / law.period()).round();
        (t - k * law.period()).abs() <= eps
    };
    held.stride = model.layouts().agent.stride();
    held.writes.clear();
    held.values.clear();
    let mut called = false;
    for law in laws.iter_mut().filter(|l| due(l.as_ref())) {
        let view = RunView::new(model, net.state);
        law.update(t, &view, held).map_err(|message| RunError::Law { law: law.name().to_string(), t, message })?;
        called = true;
    }
    net.state.cursor.laws_called_at = Some(t);
    if called {
        let mut from = 0;
        for &(at, len) in &held.writes {
            net.state.agent_bus[at..at + len].copy_from_slice(&held.values[from..from + len]);
            from += len;
        }
        net.recompute_first_stage();
    }
    Ok(called)
}
