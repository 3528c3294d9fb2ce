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
use super::packing::LaneWidth;
use super::vary::PlannedRun;
use crate::error::RunError;
use crate::model::Model;
use crate::record::{Recorder, SummaryRecorder};
use crate::simulate::LaneSimulation;
use crate::spec::LoadedSpec;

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
