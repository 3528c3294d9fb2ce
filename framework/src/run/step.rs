//! One RK4 step of a run, on one thread or several.
//!
//! The classic RK4 step
//!
//! ```text
//! k1 = F(t, x)            k2 = F(t + h/2, x + h/2 k1)
//! k3 = F(t + h/2, x + h/2 k2)    k4 = F(t + h, x + h k3)
//! x(t + h) = x + h/6 (k1 + 2 k2 + 2 k3 + k4)
//! ```
//!
//! is fused into the evaluations: each agent forms its own stage state y = x + c h k (and the
//! weighted sum of the k so far) as soon as its k is written (stage 2's, from k₁, at the start of
//! its phase 1), and updates its block of x at the end of its phase 2 of the last stage. So a
//! step passes over each agent's numbers while they are in cache, with x, y and the sum; k₁ is
//! the one derivative kept for the whole state, the other three live in one agent's block.

use super::engine::Engine;
use super::evaluation::{Finish, Source, Stage, StageInput};
use super::scalar::RunScalar;

impl<R: RunScalar> Engine<'_, R> {
    /// The first stage of a step at the run's (t, x): k1 = F(t, x), after which everything the
    /// run shows (bodies, buses) belongs to (t, x); then [`finish_step`](Engine::finish_step).
    pub fn first_stage(&mut self) {
        let t = self.state.t;
        self.begin_step(t);
        self.evaluate(Stage::new(t, StageInput::State, Finish::None), Source::Run, None);
        self.end_first_stage(t);
    }

    /// k1 = F(t, x) at the run's accepted state again, where its first stage was evaluated by
    /// another executor (a snapshot restored): a trial evaluation at (t, x), which samples
    /// nothing, moves no delay and sends no packet, so the run goes on as if it had not stopped.
    /// It allocates nothing (a sampled law may call it at every step).
    pub fn recompute_first_stage(&mut self) {
        let t = self.state.t;
        self.exec.work.trial_state.copy_from_slice(&self.state.x);
        let mut k1 = std::mem::take(&mut self.exec.work.stage_derivative);
        self.evaluate(Stage::new(t, StageInput::Trial, Finish::None), Source::Trial, Some(&mut k1));
        self.exec.work.stage_derivative = k1;
    }

    /// The rest of the RK4 step from t to t + h, after [`first_stage`](Engine::first_stage) at
    /// (t, x): x becomes x(t + h), and t becomes `t_next` (t + h, exactly as the caller computed
    /// it, so that the run lands on its boundaries).
    pub fn finish_step(&mut self, t_next: f64) {
        let t = self.state.t;
        let h = t_next - t;
        let half = 0.5 * h;
        // stage 2's state comes from k1 (evaluated before h was known); stages 3 and 4's are
        // prepared by the stage before, agent by agent, as soon as its k is written
        let stages = [
            (
                t + half,
                StageInput::Combined { ch: half, weight: 1.0, restart: true },
                Finish::Prepare { ch: half, weight: 2.0 },
            ),
            (t + half, StageInput::Prepared, Finish::Prepare { ch: h, weight: 2.0 }),
            (t + h, StageInput::Prepared, Finish::Rk4 { h6: h / 6.0 }),
        ];
        for (at, input, finish) in stages {
            self.evaluate(Stage::new(at, input, finish), Source::Run, None);
        }
        self.state.t = t_next;
    }

    /// Starts a step at t: messages that arrive delayed are now those of the previous step's
    /// first stage, and each linked edge takes the newest packet that has arrived.
    fn begin_step(&mut self, t: f64) {
        let s = &mut *self.state;
        std::mem::swap(&mut s.delayed, &mut s.snapshot);
        if let (Some(links), Some(model)) = (&mut s.links, &self.model.links) {
            links.deliver(model, t);
        }
    }

    /// Ends the first stage of a step at t: its messages are kept for the next step's delayed
    /// edges, and sent as a packet when one is due.
    fn end_first_stage(&mut self, t: f64) {
        let s = &mut *self.state;
        s.snapshot.copy_from_slice(&s.input_message);
        if let (Some(links), Some(model)) = (&mut s.links, &self.model.links)
            && links.due(model, t)
        {
            links.send(model, t, &s.state_message, &s.input_message);
        }
    }
}
