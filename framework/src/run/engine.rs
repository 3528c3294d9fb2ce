//! A run being driven: a model, the state of one run of it, and the executor that evaluates it,
//! borrowed together for as long as the run loop works on them.

use super::evaluation::{Evaluation, Finish, Source, Stage, StageInput};
use super::executor::Executor;
use super::scalar::RunScalar;
use super::state::RunState;
use crate::integrate::OdeSystem;
use crate::model::Model;

/// A model, one run of it (or four, in lanes) and its executor, borrowed by the run loop.
pub(crate) struct Engine<'a, R: RunScalar = f64> {
    pub model: &'a Model,
    pub state: &'a mut RunState<R>,
    pub exec: &'a mut Executor<R>,
}

impl<'a, R: RunScalar> Engine<'a, R> {
    pub fn new(model: &'a Model, state: &'a mut RunState<R>, exec: &'a mut Executor<R>) -> Self {
        Engine { model, state, exec }
    }

    /// One evaluation at `stage`, on the executor's threads: phase 1 of every node, then phase 2
    /// of every agent in the active graph's order; the derivative goes to `out` (or to the
    /// workspace's stage derivative).
    pub fn evaluate(&mut self, stage: Stage, source: Source, out: Option<&mut [R]>) {
        let model = self.model;
        let Executor { team, plans, work } = &mut *self.exec;
        let threads = team.size();
        let plan = plans.get(model, self.state.topology(model, self.state.active), threads);
        let eval = Evaluation::new(stage, model, self.state, work, plan, source, out);
        let n = eval.parts.agents.len();
        debug_assert_eq!(plan.threads.len(), threads);
        let barrier = super::team::SpinBarrier::new(threads);
        // over lanes, the engine's own loops (stage states, the RK4 sum, the copies) run four-wide
        team.run(&|id| {
            R::wide(
                #[inline(always)]
                || {
                    if id == 0 {
                        eval.references_in_place(&model.references);
                    }
                    // SAFETY: each agent's phase 1 runs on exactly one thread (contiguous chunks of
                    // agents, which stream through memory and share no cache line but at their ends:
                    // that beat running phase 1 on the plan's thread of each agent); the barrier ends
                    // every phase 1 before any phase 2; each agent's phase 2 runs on the one thread of
                    // the plan, after its fresh senders on other threads are done (their flags hold
                    // this epoch); senders on the same thread come earlier in its list.
                    unsafe {
                        for i in id * n / threads..(id + 1) * n / threads {
                            eval.phase_one(i);
                        }
                        if threads > 1 {
                            barrier.wait();
                        }
                        eval.phase_two_of(&plan.threads[id], id);
                    }
                },
            )
        });
    }

    /// F(t, x) at the executor's trial state, written to `out`.
    fn trial(&mut self, t: f64, y: &[R], out: &mut [R], input: StageInput) {
        self.exec.work.trial_state.copy_from_slice(y);
        self.evaluate(Stage::new(t, input, Finish::None), Source::Trial, Some(out));
    }

    /// F(t, y) at a trial stage of an adaptive step (Dormand–Prince): an evaluation that is not
    /// an accepted state, so sampled sensors hold and no packet is sent or delivered. The
    /// one-step delay of a cycle's edges is that of the last accepted step.
    pub fn trial_derivative(&mut self, t: f64, y: &[R], dy: &mut [R]) {
        self.trial(t, y, dy, StageInput::Trial);
    }

    /// k1 = F(t, x) of the last [`first_stage`](Engine::first_stage).
    pub fn first_stage_derivative(&self) -> &[R] {
        &self.exec.work.stage_derivative
    }

    /// The next switching time of the schedule after t.
    pub fn next_switch(&self, t: f64) -> Option<f64> {
        self.model.schedule.next_switch(t)
    }

    /// The next sampling time after t of a sampled part (a sensor with a clock, a link's
    /// packets), which the run lands on so that each sample is taken at its time.
    pub fn next_sample_time(&self, t: f64) -> Option<f64> {
        let send = self.model.links.as_ref().and_then(|l| l.next_send(t));
        self.model.clocks.iter().map(|c| c.next_after(t)).chain(send).reduce(f64::min)
    }

    /// Which agent and part a number of the state belongs to, with its label.
    pub fn describe_state_index(&self, k: usize) -> String {
        self.model.describe_state_index_with(self.state.edges(self.model), k)
    }
}

impl OdeSystem for Engine<'_> {
    fn dim(&self) -> usize {
        self.model.state_dim
    }

    /// F(t, x): one evaluation of the whole network at an accepted state (sampled sensors
    /// sample if they are due).
    fn derivative(&mut self, t: f64, x: &[f64], dx: &mut [f64]) {
        self.trial(t, x, dx, StageInput::State);
    }
}
