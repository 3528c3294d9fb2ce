//! The run state's promises (`Simulation::snapshot`, `restore`, `reset`, `advance`): a run
//! stepped in pieces, stopped and resumed, or restored from a snapshot into the same or another
//! simulation of one model ends bit for bit where the uninterrupted run ends. Checked on the
//! real-world paper scenario, which has every kind of run state: sampled and noisy sensors
//! holding their samples, gyro bias drift, late and lost packets, and the actuator limits.

use crate::util;

use cohort::prelude::*;

/// The real-world paper scenario, shortened to 1.5 s.
fn real_world() -> LoadedSpec {
    let text = std::fs::read_to_string(util::root().join("specs/paper_section5_real.ron")).unwrap();
    util::parse(&text.replace("duration: 20.0", "duration: 1.5"))
}

fn bits(sim: &Simulation) -> Vec<u64> {
    sim.state().iter().map(|v| v.to_bits()).collect()
}

#[test]
fn a_run_restored_from_a_snapshot_ends_where_the_uninterrupted_run_ends() {
    let loaded = real_world();
    let model = std::sync::Arc::new(Model::assemble(&loaded).unwrap());
    let mut whole = Simulation::new(model.clone(), loaded.spec.time.clone());
    whole.run(&mut [], |_| {}).unwrap();
    let end = bits(&whole);
    assert!(whole.state().iter().all(|v| v.is_finite()));

    // stepped in pieces that end on the run's own grid (here camera frames, k · (1/30) s, which every
    // run lands on): the same steps, so the same numbers
    let frame = |k: u32| k as f64 * (1.0 / 30.0);
    let mut pieces = Simulation::new(model.clone(), loaded.spec.time.clone());
    for until in [0.0, frame(1), frame(8), frame(9), frame(31), 1.5] {
        pieces.advance(until).unwrap();
        assert_eq!(pieces.view().t(), until);
    }
    assert_eq!(bits(&pieces), end, "stepped in pieces");

    // a piece that ends between grid times adds a step boundary: the run differs by what RK4's
    // local error is on the new steps, not more
    let mut off_grid = Simulation::new(model.clone(), loaded.spec.time.clone());
    off_grid.advance(0.7777).unwrap();
    off_grid.run(&mut [], |_| {}).unwrap();
    let apart = util::max_of(off_grid.state().iter().zip(whole.state()).map(|(a, b)| (a - b).abs()));
    assert!(apart < 1e-6, "a stop off the grid moved the end state by {apart:e}");

    // a snapshot at a frame restored into the simulation that went on to the end
    let mut sim = Simulation::new(model.clone(), loaded.spec.time.clone());
    sim.advance(frame(21)).unwrap();
    let snapshot = sim.snapshot();
    sim.run(&mut [], |_| {}).unwrap();
    assert_eq!(bits(&sim), end);
    sim.restore(snapshot.clone()).unwrap();
    assert_eq!(sim.view().t(), frame(21));
    sim.run(&mut [], |_| {}).unwrap();
    assert_eq!(bits(&sim), end, "restored into the same simulation");

    // and into another simulation of the model, on two threads
    let mut other = Simulation::with_threads(model.clone(), loaded.spec.time.clone(), Threads::Exactly(2)).unwrap();
    other.restore(snapshot).unwrap();
    other.run(&mut [], |_| {}).unwrap();
    assert_eq!(bits(&other), end, "restored into another simulation");

    // reset starts over
    sim.reset(None);
    assert_eq!(sim.view().t(), 0.0);
    sim.run(&mut [], |_| {}).unwrap();
    assert_eq!(bits(&sim), end, "after a reset");
}
