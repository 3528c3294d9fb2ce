//! Which signals are sampled: a sensor that samples on a clock (and holds its outputs between
//! samples) says so when it is built, and a part that reads a signal at its samples (an
//! estimator that updates at each frame) says that; assembly checks the two agree
//! (`assemble/wiring.rs`), since parts are built readers first.

use super::{Access, BuildContext};
use crate::signal::Bus;

impl BuildContext<'_> {
    /// Says that the signals the part wrote since `mark` ([`mark`](Self::mark)) are written at
    /// samples of period `period`, s, and held between them.
    pub fn mark_sampled(&mut self, mark: usize, period: f64) {
        let from = mark.min(self.ports.len());
        for port in &mut self.ports[from..] {
            if port.access == Access::Write {
                port.sample_period = Some(period);
            }
        }
    }

    /// Says that the part reads `name` on `bus` at its samples (an estimator that updates at each
    /// frame): assembly then fails, naming the part, where the signal's writer measures
    /// continuously. A read served by a wrapping part is marked as well, for the wrapper to
    /// judge ([`served_reads_since`](Self::served_reads_since)).
    pub fn require_sampled(&mut self, bus: Bus, name: &str) {
        let part = self.part;
        for port in self.ports.iter_mut().filter(|p| p.part == part && p.bus == bus && p.contract_name() == name) {
            if port.access == Access::Read {
                port.needs_samples = true;
            }
        }
    }
}
