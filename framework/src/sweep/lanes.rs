//! A sweep's runs in lanes: four runs of one spec evaluated side by side
//! ([`LaneSimulation`]), each lane its run's bits.
//!
//! Runs go into lanes when they share everything but their numbers' starting values: the sweep
//! varies only initial conditions and seeds (`agents[*].initial...`, `groups[*].initial...`,
//! `seed`), and the base spec integrates with fixed RK4 steps under a time-driven schedule with
//! ideal links. Otherwise ([`PreparedSweep::packing`] says why) every run runs alone, as do the
//! runs kept with their full outputs. A run that blows up in a lane is run again alone, so that
//! its row says where the blow-up began, exactly as a run alone says it.

use std::sync::Arc;
use std::time::Instant;

use super::execute::{PreparedSweep, RunRow, run_end};
use super::path::Segment;
use super::vary::PlannedRun;
use crate::error::RunError;
use crate::model::Model;
use crate::record::{Recorder, SummaryRecorder};
use crate::run::LANES;
use crate::simulate::LaneSimulation;
use crate::spec::LoadedSpec;

/// How many runs a sweep evaluates side by side.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum LaneWidth {
    /// One run at a time.
    #[default]
    One,
    /// Four runs side by side where they pack ([`PreparedSweep::packing`]), one otherwise.
    Four,
}

impl LaneWidth {
    /// The width from its number (1 or 4).
    pub fn from_count(n: usize) -> Option<LaneWidth> {
        match n {
            1 => Some(LaneWidth::One),
            4 => Some(LaneWidth::Four),
            _ => None,
        }
    }

    /// The number of runs side by side.
    pub fn count(self) -> usize {
        match self {
            LaneWidth::One => 1,
            LaneWidth::Four => LANES,
        }
    }
}

impl PreparedSweep {
    /// The widest lanes that pay: four where the runs share lanes and every part has a lane form
    /// (a part written for `f64` alone runs one lane at a time in lanes, which costs more than
    /// the lanes save: 2.8x the time of the runs alone with the paper's parts so, measured), one
    /// otherwise.
    pub fn widest_that_pays(&self) -> LaneWidth {
        if self.packing.is_none() && self.part_without_lanes.is_none() { LaneWidth::Four } else { LaneWidth::One }
    }

    /// The sweep with [`lanes`](PreparedSweep::lanes) set to the widest that pays.
    pub(crate) fn with_widest_lanes_that_pay(mut self) -> Self {
        self.lanes = self.widest_that_pays();
        self
    }
}

/// Whether a written path only sets a starting value: a seed or an initial condition.
fn starts_only(segments: &[Segment]) -> bool {
    match segments {
        [Segment::Key(k)] if k == "seed" => true,
        [Segment::Key(list), _, Segment::Key(initial), ..] => {
            (list == "agents" || list == "groups") && initial == "initial"
        }
        _ => false,
    }
}

/// Why the runs of a sweep whose first run is `first` (loaded and assembled) cannot share lanes,
/// or `None` if they can.
pub(crate) fn packing(runs: &[PlannedRun], set_count: usize, first: &LoadedSpec, model: &Model) -> Option<String> {
    let varied = runs.iter().flat_map(|r| r.writes.iter().skip(set_count));
    if let Some((path, _)) = varied.clone().find(|(p, _)| !starts_only(&p.segments)) {
        return Some(format!(
            "the sweep varies `{path}`, which is more than an initial condition or a seed (only runs that differ in those share lanes)"
        ));
    }
    if !first.spec.time.integrator.is_rk4() {
        return Some("the adaptive integrator takes each run's own steps".into());
    }
    if model.has_links() {
        return Some("links that lose or delay packets draw each run's own packets".into());
    }
    if model.is_state_dependent() {
        return Some("a state-dependent schedule gives each run its own graphs".into());
    }
    None
}

impl PreparedSweep {
    /// Runs up to four runs side by side, one row each (in the order given). A run whose spec
    /// fails is a failed row; if the others cannot share lanes after all, each runs alone.
    pub(crate) fn run_in_lanes(&self, runs: &[&PlannedRun]) -> Vec<RunRow> {
        let started = Instant::now();
        let mut rows: Vec<Option<RunRow>> = vec![None; runs.len()];
        let mut lanes: Vec<(usize, LoadedSpec, Arc<Model>)> = Vec::new();
        for (k, run) in runs.iter().enumerate() {
            match self.assemble(run) {
                Ok((loaded, model)) => lanes.push((k, loaded, Arc::new(model))),
                Err(m) => {
                    rows[k] =
                        Some(self.row(run, Err(Box::new((None, super::metrics::Status::Failed, m, 0.0))), 0.0, 0.0))
                }
            }
        }
        if lanes.is_empty() {
            return rows.into_iter().flatten().collect();
        }
        let time = lanes[0].1.spec.time.clone();
        let models = lanes.iter().map(|(_, _, m)| Arc::clone(m)).collect();
        let mut sim = match LaneSimulation::new(models, time) {
            Ok(sim) => sim,
            Err(_) => {
                for (k, _, _) in &lanes {
                    rows[*k] = Some(self.run_one(runs[*k], None));
                }
                return rows.into_iter().flatten().collect();
            }
        };
        sim.stop_when(self.stop.clone());
        let mut summaries: Vec<SummaryRecorder> = lanes
            .iter()
            .map(|(_, loaded, _)| SummaryRecorder::new(loaded.name(), loaded.spec.report.clone()))
            .collect();
        let mut sets: Vec<[&mut dyn Recorder; 1]> = summaries.iter_mut().map(|s| [s as &mut dyn Recorder]).collect();
        let mut sets: Vec<&mut [&mut dyn Recorder]> = sets.iter_mut().map(|s| &mut s[..]).collect();
        let outcomes = sim.run(&mut sets);
        let share = started.elapsed().as_secs_f64() / lanes.len() as f64;
        for (((k, _, _), summary), outcome) in lanes.iter().zip(summaries).zip(outcomes) {
            let run = runs[*k];
            rows[*k] = Some(match outcome.result {
                // alone, a blow-up says where it began
                Err(RunError::NonFinite { .. }) => self.run_one(run, None),
                result => {
                    let s = summary.into_summary();
                    let t_recorded = s.as_ref().map(|s| s.duration).unwrap_or(0.0);
                    let ended = run_end(s, result.map(|()| outcome.stats.t_final), t_recorded);
                    self.row(run, ended, share, outcome.stats.wall_time.as_secs_f64())
                }
            });
        }
        rows.into_iter().flatten().collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sweep::path::SpecPath;

    #[test]
    fn only_starting_values_pack() {
        let packs = |p: &str| starts_only(&SpecPath::parse(p).unwrap().segments);
        assert!(packs("seed"));
        assert!(packs("agents[*].initial.position[0]"));
        assert!(packs("agents[uav2].initial.euler"));
        assert!(packs("groups[c].initial.position"));
        assert!(!packs("agents[*].protocol.SlotineLiFormation.k_1"));
        assert!(!packs("time.step"));
        assert!(!packs("agents[*].name"));
    }
}
