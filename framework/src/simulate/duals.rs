//! One run over dual numbers: the run and the derivatives of everything in it with respect to
//! up to four parameters, in one pass (forward-mode differentiation).
//!
//! The engine is the same ([`crate::run::RunScalar`] for [`Dual4`]); what differs from a run of
//! its own is what is read: instead of recorders, the caller's `sample` sees the run at each
//! sampling time (t = 0, each `sample_period`, the end), its values as a [`RunView`] and its
//! bodies with their derivatives, and computes what it is asked for (a sensitivity metric,
//! [`crate::sensitivity`]).
//!
//! A dual run takes the steps a run of its own takes, so it holds what [`LaneSimulation`]
//! holds: fixed-step RK4, ideal links and a time-driven schedule; and every part must have a
//! dual form (`in_duals`), checked here.
//!
//! [`LaneSimulation`]: super::LaneSimulation

use std::sync::Arc;
use std::time::Instant;

use super::RunStats;
use super::time_loop::take_grid_step;
use crate::body::BodyState;
use crate::error::RunError;
use crate::lane::Dual4;
use crate::model::Model;
use crate::run::engine::Engine;
use crate::run::{Executor, RunState, RunView};
use crate::spec::TimeSpec;

/// Why a model cannot run over dual numbers.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("the run cannot carry derivatives: {0}")]
pub struct DualMismatch(pub String);

/// One run of a model over dual numbers.
pub struct DualSimulation {
    model: Arc<Model>,
    state: RunState<Dual4>,
    exec: Executor<Dual4>,
    time: TimeSpec,
    /// The run's values, what its view reads: copied out at each sample.
    values: RunState,
}

impl DualSimulation {
    /// Prepares the run of `model` with ∂x_i(0)/∂pₖ = `x_tangents[j].1[k]` for each `(i, _)`,
    /// and computes x(0) with its derivatives. Refuses what a dual run cannot hold.
    pub fn new(model: Arc<Model>, time: TimeSpec, x_tangents: &[(usize, [f64; 4])]) -> Result<Self, DualMismatch> {
        if !time.integrator.is_rk4() {
            return Err(DualMismatch(
                "the adaptive integrator's steps depend on the parameters (use `integrator: Rk4`)".into(),
            ));
        }
        if model.has_links() {
            return Err(DualMismatch("links that lose or delay packets are not differentiable".into()));
        }
        if model.is_state_dependent() {
            return Err(DualMismatch("a state-dependent schedule switches where the state says".into()));
        }
        if let Some(part) = model.part_without_duals() {
            return Err(DualMismatch(format!(
                "{part} is written for `f64` alone, so what it computes would carry no derivative \
                 (a part written over any `Real` gives its dual form with `in_duals`)"
            )));
        }
        let values = RunState::new(&model, model.seed());
        let mut state = RunState::seeded(&values, x_tangents);
        let mut exec = Executor::<Dual4>::new(&model);
        Engine::new(&model, &mut state, &mut exec).start();
        let mut sim = DualSimulation { model, state, exec, time, values };
        sim.refresh();
        Ok(sim)
    }

    fn refresh(&mut self) {
        self.state.values_into(&mut self.values);
    }

    /// Runs to the spec's duration with fixed RK4 steps, on the time grid of a run of its own,
    /// calling `sample(view, bodies)` at t = 0, at each multiple of the sample period and at the
    /// end. Stops with the error a run of its own gives when a value or a derivative stops being
    /// finite or a body leaves the model's bounds.
    pub fn run(&mut self, mut sample: impl FnMut(&RunView<'_>, &[BodyState<Dual4>])) -> Result<RunStats, RunError> {
        let started = Instant::now();
        let mut stats = RunStats { integrator: self.time.integrator.name(), ..RunStats::default() };
        let dt = self.time.step;
        let t_end = self.time.duration;
        let period = self.time.sample_period;
        let eps = 1e-9 * dt;
        let mut next: u64 = 0;
        let model = Arc::clone(&self.model);
        loop {
            let t = self.state.t;
            let mut net = Engine::new(&model, &mut self.state, &mut self.exec);
            if !net.state.cursor.evaluated {
                net.first_stage();
                net.state.cursor.evaluated = true;
                net.state.cursor.just_switched = false;
                stats.evaluations += 1;
            }
            let at_end = t >= t_end - eps;
            if at_end || (t - (next as f64 * period).min(t_end)).abs() <= eps {
                self.refresh();
                let view = RunView::new(&model, &self.values);
                if let Some((what, value)) = view.first_non_finite_output() {
                    return Err(RunError::NonFinite { t, what, value });
                }
                if let Some((what, value, bound)) = view.first_out_of_bounds() {
                    return Err(RunError::OutOfBounds { t, what, value, bound });
                }
                sample(&view, self.state.bodies());
                next += 1;
                stats.samples += 1;
            }
            if at_end {
                break;
            }
            let next_sample = (next as f64 * period).min(t_end);
            let mut net = Engine::new(&model, &mut self.state, &mut self.exec);
            let (t_next, landed, switch) = take_grid_step(&mut net, t, next_sample, dt, t_end, eps);
            if let Some(i) = self.state.first_non_finite() {
                let d = self.state.x()[i];
                let mut what = model.describe_state_index_with(&model.edges, i);
                let value = if d.value.is_finite() {
                    what.push_str("'s derivative");
                    d.tangent.iter().copied().find(|t| !t.is_finite()).unwrap_or(f64::NAN)
                } else {
                    d.value
                };
                return Err(RunError::NonFinite { t: t_next, what, value });
            }
            stats.steps += 1;
            stats.evaluations += 3;
            stats.t_final = t_next;
            let mut net = Engine::new(&model, &mut self.state, &mut self.exec);
            if landed && t_next < t_end - eps && switch.is_some_and(|s| (s - t_next).abs() <= eps) {
                net.switch_graph();
                net.state.cursor.just_switched = true;
            }
        }
        stats.wall_time = started.elapsed();
        Ok(stats)
    }
}
