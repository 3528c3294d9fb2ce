//! Which signals are sampled: a sensor that samples on a clock (and holds its outputs between
//! samples) says so when it is built, and a part that reads a signal at its samples (an
//! estimator that updates at each frame) says that; assembly checks the two agree
//! (`assemble/wiring.rs`), since parts are built readers first. A sensor whose samples arrive
//! late (a camera's pipeline delivers frame k at sample k + n) says how late, and an estimator
//! that fuses late samples at the time they were taken says how late it can take them: assembly
//! checks that too.

use super::{Access, BuildContext, Port};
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
    /// continuously. It marks the part's own reads, not those of a part it wraps; a read that a
    /// wrapping part serves is marked all the same, for the wrapper to judge
    /// ([`served_reads_since`](Self::served_reads_since)).
    pub fn require_sampled(&mut self, bus: Bus, name: &str) {
        let (part, wrapped) = (self.part, self.wrapped);
        let own = |p: &&mut Port| p.part == part && p.wrapped == wrapped && p.bus == bus && p.contract_name() == name;
        for port in self.ports.iter_mut().filter(own) {
            if port.access == Access::Read {
                port.needs_samples = true;
            }
        }
    }

    /// Says that the signals the part wrote since `mark` are delivered `frames` samples after
    /// they were taken (sample k at sample k + `frames`).
    pub fn mark_late(&mut self, mark: usize, frames: u32) {
        let from = mark.min(self.ports.len());
        for port in &mut self.ports[from..] {
            if port.access == Access::Write {
                port.frames_late = frames;
            }
        }
    }

    /// Says that the part, which reads `name` on `bus` at its samples
    /// ([`require_sampled`](Self::require_sampled)), fuses a sample delivered up to `frames`
    /// samples late at the time it was taken: assembly then fails, naming the part, where the
    /// signal's writer delivers later than that. A part that never says so takes every sample
    /// as of its delivery, however late.
    pub fn buffer_frames(&mut self, bus: Bus, name: &str, frames: u32) {
        let (part, wrapped) = (self.part, self.wrapped);
        let own = |p: &&mut Port| p.part == part && p.wrapped == wrapped && p.bus == bus && p.contract_name() == name;
        for port in self.ports.iter_mut().filter(own) {
            if port.access == Access::Read {
                port.frames_buffered = Some(frames);
            }
        }
    }
}
