//! Runs in lanes (`LaneSimulation`): four runs of one model side by side give, lane by lane, the
//! bits of each run alone, at every sample, whether their parts have lane forms (the paper's) or
//! run one lane at a time (the integrator chains, noisy sensors with each run's own draws); a
//! lane whose run blows up ends there while the others go on to the end; a sweep's rows are the
//! same with `--lanes 4` as with `--lanes 1`.

use std::sync::Arc;

use crate::util;

use cohort::error::RecordError;
use cohort::error::RunError;
use cohort::prelude::*;
use cohort::record::Recorder;
use cohort::run::RunView;
use cohort::simulate::{LaneSimulation, RunStats};
use cohort::spec::TimeSpec;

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

/// The spec with agent 0's initial position moved by `dx` along x, and seed `seed`.
fn moved(text: &str, dx: f64, seed: u64) -> Arc<Model> {
    edited(text, seed, |a| a.initial.position[0] += dx)
}

/// The spec with agent 0 edited by `edit`, and seed `seed`.
fn edited(text: &str, seed: u64, edit: impl FnOnce(&mut cohort::spec::AgentSpec)) -> Arc<Model> {
    let mut loaded = util::parse(text);
    edit(&mut loaded.spec.agents[0]);
    loaded.spec.seed = Some(seed);
    Arc::new(Model::assemble(&loaded).unwrap_or_else(|e| panic!("{e}")))
}

/// Each run alone: what its recorder saw, and how it ended.
fn run_alone(model: &Arc<Model>, time: &TimeSpec) -> (Bits, Result<RunStats, RunError>) {
    let mut bits = Bits::default();
    let result = Simulation::new(model.clone(), time.clone()).run(&mut [&mut bits], |_| {});
    (bits, result)
}

/// The runs in lanes: what each one's recorder saw, and how each ended.
fn run_in_lanes(models: Vec<Arc<Model>>, time: &TimeSpec) -> Vec<(Bits, Result<(), RunError>)> {
    let n = models.len();
    let mut lanes = LaneSimulation::new(models, time.clone()).unwrap();
    let mut recorded: Vec<Bits> = (0..n).map(|_| Bits::default()).collect();
    let mut sets: Vec<[&mut dyn Recorder; 1]> = recorded.iter_mut().map(|b| [b as &mut dyn Recorder]).collect();
    let mut sets: Vec<&mut [&mut dyn Recorder]> = sets.iter_mut().map(|s| &mut s[..]).collect();
    let outcomes = lanes.run(&mut sets);
    recorded.into_iter().zip(outcomes).map(|(bits, o)| (bits, o.result)).collect()
}

/// The same samples, bit for bit.
fn assert_same(k: usize, lane: &Bits, run: &Bits) {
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

/// Each run alone, then the runs in lanes: the same bits at every sample.
fn lanes_equal_runs_alone(text: &str, offsets: &[f64]) {
    let time = util::parse(text).spec.time.clone();
    let models: Vec<Arc<Model>> = offsets.iter().enumerate().map(|(k, &dx)| moved(text, dx, 7 + k as u64)).collect();
    let alone: Vec<Bits> = models.iter().map(|m| run_alone(m, &time).0).collect();
    let recorded: Vec<Bits> = run_in_lanes(models, &time)
        .into_iter()
        .map(|(bits, result)| {
            result.unwrap();
            bits
        })
        .collect();
    // a sample at t = 0, every sample period, and at the end
    let samples = (time.duration / time.sample_period).round() as usize + 1;
    for (k, (lane, run)) in recorded.iter().zip(&alone).enumerate() {
        assert_eq!(run.samples.len(), samples, "run {k} alone recorded every sample");
        assert_same(k, lane, run);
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

#[test]
fn noisy_sampled_sensors_in_lanes_draw_each_runs_own_noise() {
    // a 30 Hz camera with 0.5° of noise (written for f64 alone: it runs lane by lane, with each
    // run's own seed), 2 s
    let text = util::paper_text().replace("duration: 20.0", "duration: 2.0").replace(
        r#"edge_sensors: [{"Bearing": ()}]"#,
        r#"edge_sensors: [{"Noisy": (sensor: {"Bearing": ()}, rate: 30.0, noise: [(signal: "bearing", model: Direction(std_deg: 0.5))])}]"#,
    );
    assert!(text.contains("Noisy"));
    lanes_equal_runs_alone(&text, &[0.0, 0.0, 0.2, -0.3]);
}

#[test]
fn a_lane_that_blows_up_ends_there_and_the_others_go_on() {
    let text = util::paper_text().replace("duration: 20.0", "duration: 2.0").replace(
        "    topology: (",
        "    bounds: (position: inf, speed: inf, signal: inf, stop_at_euler_singularity: false),\n    topology: (",
    );
    assert!(text.contains("position: inf"));
    let time = util::parse(&text).spec.time.clone();
    // run 1's first vehicle starts spinning at 1e200 rad/s (no bound stops it): ω × Iω overflows
    let spinning = edited(&text, 2, |a| a.initial.angular_velocity = [1e200, 1e200, 0.0]);
    let models = vec![moved(&text, 0.0, 1), spinning, moved(&text, 0.5, 3)];
    let alone: Vec<(Bits, Result<RunStats, RunError>)> = models.iter().map(|m| run_alone(m, &time)).collect();
    let lanes = run_in_lanes(models, &time);
    for (k, ((lane, lane_end), (run, run_end))) in lanes.iter().zip(&alone).enumerate() {
        assert_same(k, lane, run);
        match (lane_end, run_end) {
            (Ok(()), Ok(_)) => assert_ne!(k, 1, "run 1 must blow up"),
            (Err(RunError::NonFinite { t: a, .. }), Err(RunError::NonFinite { t: b, .. })) => {
                assert_eq!(k, 1, "only run 1 blows up");
                assert_eq!(a.to_bits(), b.to_bits(), "run 1 ends at the time it ends alone");
                assert!(*a < 2.0, "run 1 blows up before the end, at {a}");
            }
            (a, b) => panic!("run {k} ended {a:?} in its lane and {b:?} alone"),
        }
    }
    // the others reached the end
    assert_eq!(f64::from_bits(lanes[0].0.finished_at.unwrap()), 2.0);
    assert_eq!(f64::from_bits(lanes[2].0.finished_at.unwrap()), 2.0);
}

#[test]
fn a_sweeps_rows_in_lanes_are_its_rows_run_alone() {
    use cohort::sweep::{LaneWidth, PreparedSweep, SweepFile};
    let file = SweepFile::read(&util::root().join("specs/sweeps/bench_1000.ron")).unwrap();
    let mut sweep = PreparedSweep::new(file).unwrap();
    // bench_1000 varies only initial positions, and the paper's parts all have lane forms
    assert_eq!(sweep.packing, None);
    assert_eq!(sweep.part_without_lanes, None);
    assert_eq!(sweep.widest_that_pays(), LaneWidth::Four);
    assert_eq!(sweep.lanes, LaneWidth::Four, "a sweep runs as wide as pays by default");
    let dir = std::env::temp_dir().join(format!("cohort-lanes-sweep-{}", std::process::id()));
    // 6 runs: a group of four and one of two
    let first = |k: usize| k < 6;
    sweep.lanes = LaneWidth::One;
    let alone = sweep.run_all(1, first, &dir, || {}).unwrap();
    sweep.lanes = LaneWidth::Four;
    let lanes = sweep.run_all(1, first, &dir, || {}).unwrap();
    let _ = std::fs::remove_dir_all(&dir);
    assert_eq!(alone.len(), 6);
    assert_eq!(lanes.len(), 6);
    for (a, b) in alone.iter().zip(&lanes) {
        assert_eq!(a.index, b.index);
        assert_eq!(format!("{:?}", a.cells), format!("{:?}", b.cells), "run {}: its row", a.index);
    }
}

#[test]
fn a_sweep_of_gains_runs_each_run_alone_and_says_why() {
    use cohort::sweep::{LaneWidth, PreparedSweep, SweepFile};
    let file = SweepFile::read(&util::root().join("specs/sweeps/consensus_laws.ron")).unwrap();
    let sweep = PreparedSweep::new(file).unwrap();
    let why = sweep.packing.clone().expect("a sweep of laws does not pack");
    assert!(why.contains("more than an initial condition or a seed"), "{why}");
    assert_eq!(sweep.widest_that_pays(), LaneWidth::One);
}
