//! A run's outputs do not depend on how many threads evaluate it: every agent computes from
//! exactly the values it would see on one thread (see `cohort::run`), so the state and the
//! files are the same to the last bit.

use crate::util;

use crate::swarm_spec;

use cohort::prelude::*;
use cohort::run::Threads;

/// Runs a spec on `threads` threads; returns the final state's bits and the CSV files' bytes.
fn run(loaded: &LoadedSpec, threads: usize, tag: &str) -> (Vec<u64>, Vec<u8>, Vec<u8>) {
    let net = Model::assemble(loaded).unwrap();
    let mut sim = Simulation::new(net, loaded.spec.time.clone());
    sim.set_threads(Threads::Exactly(threads)).unwrap();
    assert_eq!(sim.threads(), threads);
    let dir = std::env::temp_dir().join(format!("cohort-threads-{}-{tag}-{threads}", std::process::id()));
    let mut csv = CsvRecorder::new(&dir);
    sim.run(&mut [&mut csv], |_| {}).unwrap();
    let bits = sim.state().iter().map(|v| v.to_bits()).collect();
    let agents = std::fs::read(dir.join("agents.csv")).unwrap();
    let edges = std::fs::read(dir.join("edges.csv")).unwrap();
    std::fs::remove_dir_all(&dir).ok();
    (bits, agents, edges)
}

#[test]
fn a_swarm_gives_the_same_bits_on_one_two_and_three_threads() {
    // 60 quadrotors under random switching trees (a switch at 0.15 s) with 100 range observers
    let text = swarm_spec::swarm_spec(60, 0.3, 2)
        .replace("min_dwell: 5.0, max_dwell: 5.0", "min_dwell: 0.15, max_dwell: 0.15");
    let loaded = util::parse(&text);
    let one = run(&loaded, 1, "swarm");
    assert!(one.1.len() > 100_000, "the run wrote its samples");
    // all of them, 31 samples (every 10 ms over 0.3 s) of 60 agents, with finite numbers: the
    // threads must agree on a run, not on a blow-up
    let agents = std::str::from_utf8(&one.1).unwrap();
    assert_eq!(agents.lines().count(), 1 + 31 * 60);
    assert!(agents.lines().last().is_some_and(|l| l.starts_with("0.3,")), "the last sample is at 0.3 s");
    assert!(!agents.contains("NaN") && !agents.contains("inf"), "every number is finite");
    for threads in [2, 3] {
        let many = run(&loaded, threads, "swarm");
        assert!(many.0 == one.0, "the state differs on {threads} threads");
        assert!(many.1 == one.1 && many.2 == one.2, "the CSV files differ on {threads} threads");
    }
}

#[test]
fn threads_take_whole_subtrees_so_few_edges_cross() {
    // 1000 quadrotors under a random tree: the depth-first cut leaves only the edges into the
    // subtrees of one path across threads (the list scheduling it replaced sent half across)
    let loaded = util::parse(&swarm_spec::swarm_spec(1000, 0.01, 2));
    let mut sim = Simulation::new(Model::assemble(&loaded).unwrap(), loaded.spec.time.clone());
    let graphs = sim.model().topologies().len();
    assert!(graphs > 0);
    for threads in [2, 3] {
        sim.set_threads(Threads::Exactly(threads)).unwrap();
        for graph in 0..graphs {
            let (split, across) = sim.thread_split(graph);
            assert_eq!(split.iter().sum::<usize>(), 1000);
            let fair = 1000 / threads;
            assert!(split.iter().all(|&k| k.abs_diff(fair) < fair / 5), "{threads} threads share {split:?}");
            assert!(across > 0 && across < 30, "{across} of 999 edges cross {threads} threads");
        }
    }
    sim.set_threads(Threads::Exactly(1)).unwrap();
    assert_eq!(sim.thread_split(0), (vec![1000], 0));
}

#[test]
fn a_network_too_large_for_whole_subtrees_is_split_by_earliest_start_with_the_same_bits() {
    // beyond 2048 agents the threads sweep the agents side by side, and many edges cross
    let text = swarm_spec::swarm_spec(2100, 0.02, 1);
    let loaded = util::parse(&text);
    let mut sim = Simulation::new(Model::assemble(&loaded).unwrap(), loaded.spec.time.clone());
    sim.set_threads(Threads::Exactly(2)).unwrap();
    let across = sim.thread_split(0).1;
    assert!(across > 500, "{across} of 2099 edges cross two threads");
    let one = run(&loaded, 1, "large");
    assert!(run(&loaded, 2, "large") == one, "the outputs differ on 2 threads");
}

#[test]
fn the_paper_run_gives_the_same_bits_on_two_threads() {
    let mut loaded = util::parse(&util::paper_text());
    loaded.spec.time.duration = 6.0; // past the first switch
    assert_eq!(run(&loaded, 2, "paper"), run(&loaded, 1, "paper"));
}

#[test]
fn small_networks_stay_on_one_thread_unless_asked() {
    let loaded = util::parse(&util::paper_text());
    let mut sim = Simulation::new(Model::assemble(&loaded).unwrap(), loaded.spec.time.clone());
    sim.set_threads(Threads::UpTo(8)).unwrap();
    assert_eq!(sim.threads(), 1, "5 agents are not worth a second thread");
    assert_eq!(Threads::UpTo(2).for_agents(10_000), 2);
    assert_eq!(Threads::UpTo(64).for_agents(1_000), 1_000 / Threads::AGENTS_PER_THREAD);
}
