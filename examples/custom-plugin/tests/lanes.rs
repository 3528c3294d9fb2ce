//! A user's plugins in lanes: this crate's point mass and its law have no lane forms, so a sweep
//! of `mixed.ron` runs them one lane at a time (cohort's adapters) beside the paper quadrotor's
//! lane form; each lane must still give its run alone, bit for bit, at every sample.

use std::sync::Arc;

use cohort::error::RecordError;
use cohort::prelude::*;
use cohort::record::Recorder;
use cohort::run::RunView;
use cohort::simulate::LaneSimulation;

// Link the plugins the spec names.
use cohort_example_unicycle as _;
use cohort_plugins as _;

/// Every sample's time, state, bodies and buses, as bits.
#[derive(Default)]
struct Bits(Vec<(u64, Vec<u64>)>);

impl Recorder for Bits {
    fn sample(&mut self, t: f64, run: &RunView<'_>) -> Result<(), RecordError> {
        let mut numbers: Vec<u64> = run.state().x().iter().map(|v| v.to_bits()).collect();
        for a in 0..run.agent_count() {
            numbers.extend(run.agent_bus(a).iter().map(|v| v.to_bits()));
            let body = run.body(a);
            numbers.extend(
                body.position.iter().chain(body.rotation.iter()).chain(body.velocity.iter()).map(|v| v.to_bits()),
            );
        }
        for e in 0..run.edge_count() {
            numbers.extend(run.edge_bus(e).iter().map(|v| v.to_bits()));
        }
        self.0.push((t.to_bits(), numbers));
        Ok(())
    }
}

#[test]
fn a_users_plugins_run_lane_by_lane_on_the_bits_of_each_run_alone() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("mixed.ron");
    let load = || {
        let mut loaded = load_spec(&path).unwrap_or_else(|e| panic!("{e}"));
        loaded.spec.time.duration = 2.0;
        loaded
    };
    let time = load().spec.time.clone();
    // the leading point mass moved by a different offset in each run
    let models: Vec<Arc<Model>> = [0.0, 0.4, -0.3, 0.7]
        .iter()
        .map(|&dx| {
            let mut loaded = load();
            loaded.spec.agents[0].initial.position[0] += dx;
            Arc::new(Model::assemble(&loaded).unwrap_or_else(|e| panic!("{e}")))
        })
        .collect();
    let alone: Vec<Bits> = models
        .iter()
        .map(|m| {
            let mut bits = Bits::default();
            Simulation::new(m.clone(), time.clone()).run(&mut [&mut bits], |_| {}).unwrap();
            bits
        })
        .collect();
    let mut lanes = LaneSimulation::new(models, time.clone()).unwrap_or_else(|e| panic!("{e}"));
    let mut recorded: Vec<Bits> = (0..4).map(|_| Bits::default()).collect();
    let mut sets: Vec<[&mut dyn Recorder; 1]> = recorded.iter_mut().map(|b| [b as &mut dyn Recorder]).collect();
    let mut sets: Vec<&mut [&mut dyn Recorder]> = sets.iter_mut().map(|s| &mut s[..]).collect();
    for outcome in lanes.run(&mut sets) {
        outcome.result.unwrap();
    }
    // a sample at t = 0, every 10 ms, and at the end
    let samples = (time.duration / time.sample_period).round() as usize + 1;
    for (k, (lane, run)) in recorded.iter().zip(&alone).enumerate() {
        assert_eq!(run.0.len(), samples, "run {k} alone recorded every sample");
        assert_eq!(lane.0.len(), samples, "run {k} in its lane recorded every sample");
        for (s, (a, b)) in lane.0.iter().zip(&run.0).enumerate() {
            assert_eq!(a.0, b.0, "run {k}, sample {s}: time");
            if let Some(i) = (0..a.1.len()).find(|&i| a.1[i] != b.1[i]) {
                panic!(
                    "run {k}, sample {s}: number {i} is {} in its lane and {} alone",
                    f64::from_bits(a.1[i]),
                    f64::from_bits(b.1[i])
                );
            }
        }
    }
    // the runs differ: each lane carried its own run
    assert_ne!(alone[0].0.last().unwrap().1, alone[1].0.last().unwrap().1);
}
