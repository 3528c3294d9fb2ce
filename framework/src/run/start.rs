//! The start of a run: x(0) and what the first step needs.

use super::engine::Engine;
use super::evaluation::{Finish, Source, Stage, StageInput};
use super::scalar::RunScalar;
use super::switching::write_formation;

impl<R: RunScalar> Engine<'_, R> {
    /// Computes the initial state x(0) in the run state: the plants' initial conditions from the
    /// spec (laid out when the state was made), then the initial states of observers, protocols
    /// and inner loops, computed by one evaluation at t = 0 in the order of the graph active at
    /// t = 0 (an inner loop's filter may start at the value of the virtual input the protocol
    /// computes at t = 0, for instance). Every edge holds its sender's initial message.
    pub fn start(&mut self) {
        self.state.t = 0.0;
        self.state.active = self.model.schedule.graph_at(0.0);
        self.update_graph();
        write_formation(self.model, self.state);
        self.evaluate(Stage::new(0.0, StageInput::State, Finish::Initialise), Source::Run, None);
        let s = &mut *self.state;
        s.snapshot.copy_from_slice(&s.input_message);
        s.delayed.copy_from_slice(&s.input_message);
        if let (Some(links), Some(model)) = (&mut s.links, &self.model.links) {
            links.start(model, &s.state_message, &s.input_message);
        }
        s.cursor = Default::default();
        s.cursor.started = true;
    }
}
