//! Runs in lanes (`LaneSimulation`): four runs of one model side by side give, lane by lane, the
//! bits of each run alone, at every sample; a lane whose run blows up ends there while the
//! others go on to the end.

use std::sync::Arc;

use crate::util;

use cohort::error::RecordError;
use cohort::prelude::*;
use cohort::record::Recorder;
use cohort::run::RunView;
use cohort::simulate::LaneSimulation;

/// Every sample's time, state and buses, as bits.
#[derive(Default)]
struct Bits {
    samples: Vec<(u64, Vec<u64>)>,
    finished_at: Option<u64>,
}

impl Recorder for Bits {
    fn sample(&mut self, t: f64, run: &RunView<'_>) -> Result<(), RecordError> {
        let state = run.state();
        let mut numbers: Vec<u64> = state.x().iter().map(|v| v.to_bits()).collect();
        for a in 0..run.agent_count() {
            numbers.extend(run.agent_bus(a).iter().map(|v| v.to_bits()));
        }
        for e in 0..run.edge_count() {
            numbers.extend(run.edge_bus(e).iter().map(|v| v.to_bits()));
        }
        self.samples.push((t.to_bits(), numbers));
        Ok(())
    }

    fn finish(&mut self, run: &RunView<'_>) -> Result<(), RecordError> {
        self.finished_at = Some(run.t().to_bits());
        Ok(())
    }
}

/// The spec with agent 0's initial position moved by `dx` along x.
fn moved(text: &str, dx: f64) -> Arc<Model> {
    let mut loaded = util::parse(text);
    loaded.spec.agents[0].initial.position[0] += dx;
    Arc::new(Model::assemble(&loaded).unwrap_or_else(|e| panic!("{e}")))
}

/// Each run alone, then the runs in lanes: the same bits at every sample.
fn lanes_equal_runs_alone(text: &str, offsets: &[f64]) {
    let loaded = util::parse(text);
    let time = loaded.spec.time.clone();
    let models: Vec<Arc<Model>> = offsets.iter().map(|&dx| moved(text, dx)).collect();
    let alone: Vec<Bits> = models
        .iter()
        .map(|m| {
            let mut bits = Bits::default();
            Simulation::new(m.clone(), time.clone()).run(&mut [&mut bits], |_| {}).unwrap();
            bits
        })
        .collect();
    let mut lanes = LaneSimulation::new(models, time).unwrap();
    let mut recorded: Vec<Bits> = offsets.iter().map(|_| Bits::default()).collect();
    let mut sets: Vec<[&mut dyn Recorder; 1]> = recorded.iter_mut().map(|b| [b as &mut dyn Recorder]).collect();
    let mut sets: Vec<&mut [&mut dyn Recorder]> = sets.iter_mut().map(|s| &mut s[..]).collect();
    for outcome in lanes.run(&mut sets) {
        outcome.result.unwrap();
    }
    for (k, (lane, run)) in recorded.iter().zip(&alone).enumerate() {
        assert_eq!(lane.samples.len(), run.samples.len(), "run {k}: samples");
        for (s, (a, b)) in lane.samples.iter().zip(&run.samples).enumerate() {
            assert_eq!(a.0, b.0, "run {k}, sample {s}: time");
            if let Some(i) = (0..a.1.len()).find(|&i| a.1[i] != b.1[i]) {
                panic!(
                    "run {k}, sample {s} (t = {}): number {i} is {} in its lane and {} alone",
                    f64::from_bits(a.0),
                    f64::from_bits(a.1[i]),
                    f64::from_bits(b.1[i])
                );
            }
        }
        assert_eq!(lane.finished_at, run.finished_at, "run {k}: finished");
    }
}

#[test]
fn the_paper_in_lanes_gives_each_run_its_own_bits() {
    // 6 s: the switch at 5 s, bearings, range observers, the cascade, both vehicle kinds
    let text = util::paper_text().replace("duration: 20.0", "duration: 6.0");
    lanes_equal_runs_alone(&text, &[0.0, 0.3, -0.2, 0.45]);
}

#[test]
fn integrator_chains_in_lanes_give_each_run_its_own_bits() {
    let text = std::fs::read_to_string(util::root().join("specs/integrator_chains.ron")).unwrap();
    // fewer runs than lanes: the spare lane computes run 0 again, unread
    lanes_equal_runs_alone(&text.replace("duration: 20.0", "duration: 6.0"), &[0.0, 1.0, -0.5]);
}
