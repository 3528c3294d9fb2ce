//! The adaptive Dormand–Prince 5(4) integrator on whole networks: it agrees with fine RK4 on
//! Theorem 1's chains and on the paper's scenario, lands on every switching and sampling time,
//! and counts what it did (accepted and rejected steps, evaluations of F).

use crate::util;

use cohort::prelude::*;
use util::Trace;

/// Runs spec text, keeping its trace and what the run did.
fn run_with_stats(text: &str) -> (Trace, RunStats) {
    let loaded = util::parse(text);
    let network = Model::assemble(&loaded).unwrap_or_else(|e| panic!("the spec assembles: {e}"));
    let mut sim = Simulation::new(network, loaded.spec.time.clone());
    let mut trace = Trace::default();
    let stats = sim.run(&mut [&mut trace], |_| {}).unwrap_or_else(|e| panic!("the run completes: {e}"));
    trace.assert_complete(loaded.spec.time.duration);
    (trace, stats)
}

/// The largest distance between the agents' positions of two runs at the same samples.
fn max_position_difference(a: &Trace, b: &Trace) -> f64 {
    assert_eq!(a.t, b.t, "the runs sample at the same times");
    assert!(!a.agents.is_empty() && a.agents.len() == b.agents.len());
    let mut worst: f64 = 0.0;
    for (x, y) in a.agents.iter().zip(&b.agents) {
        assert_eq!(x.name, y.name);
        for (p, q) in x.position.iter().zip(&y.position) {
            worst = util::nan_max(worst, (p - q).norm());
        }
    }
    worst
}

const PAPER_TIME: &str = "time: (step: 0.001, duration: 20.0, sample_period: 0.01),";

fn paper_with(time: &str) -> String {
    util::paper_variant(&[(PAPER_TIME, time)])
}

fn chains_with(time: &str) -> String {
    let text = std::fs::read_to_string(util::root().join("specs/integrator_chains.ron")).unwrap();
    let from = "time: (step: 0.002, duration: 20.0, sample_period: 0.02),";
    assert!(text.contains(from));
    text.replace(from, time)
}

#[test]
fn on_theorem_1s_chains_tight_dormand_prince_matches_fine_rk4() {
    // the chains are linear between switches: RK4 at 0.25 ms is exact to ~1e-12 m here
    let (fine, rk) = run_with_stats(&chains_with("time: (step: 0.00025, duration: 20.0, sample_period: 0.02),"));
    let (dp, stats) = run_with_stats(&chains_with(
        "time: (step: 0.002, duration: 20.0, sample_period: 0.02, \
         integrator: DormandPrince(rtol: 1e-10, atol: 1e-10)),",
    ));
    let difference = max_position_difference(&fine, &dp);
    assert!(difference < 1e-7, "largest position difference {difference:e} m");
    assert_eq!(rk.integrator, "Rk4");
    assert_eq!(stats.integrator, "DormandPrince");
    // fewer evaluations than the fine RK4 for the same accuracy
    assert!(stats.evaluations < rk.evaluations / 2, "DP {} vs RK4 {}", stats.evaluations, rk.evaluations);
    assert_eq!(stats.evaluations, 1 + 7 * stats.steps + 6 * stats.rejected_steps);
}

#[test]
fn on_the_paper_scenario_tight_dormand_prince_agrees_with_rk4_at_a_tenth_of_a_millisecond() {
    let (rk4, rk) = run_with_stats(&paper_with("time: (step: 0.0001, duration: 20.0, sample_period: 0.01),"));
    let (dp, stats) = run_with_stats(&paper_with(
        "time: (step: 0.001, duration: 20.0, sample_period: 0.01, \
         integrator: DormandPrince(rtol: 1e-10, atol: 1e-10)),",
    ));
    assert_eq!(rk4.t.len(), 2001);
    let difference = max_position_difference(&rk4, &dp);
    assert!(difference < 1e-6, "largest position difference {difference:e} m");
    // RK4: one evaluation at each of the 200 001 accepted states, three more per step
    assert_eq!(rk.steps, 200_000);
    assert_eq!(rk.rejected_steps, 0);
    assert_eq!(rk.evaluations, 1 + 4 * rk.steps);
    assert_eq!(stats.evaluations, 1 + 7 * stats.steps + 6 * stats.rejected_steps);
}

#[test]
fn dormand_prince_lands_on_switching_and_sampling_times_and_counts_its_rejections() {
    let (trace, stats) = run_with_stats(&paper_with(
        "time: (step: 0.001, duration: 20.0, sample_period: 0.01, \
         integrator: DormandPrince(rtol: 1e-4, atol: 1e-4, max_step: 0.05)),",
    ));
    // every sample at exactly k · 0.01 s (the run's own sampling grid), the last at 20 s
    assert_eq!(trace.t.len(), 2001);
    for (k, &t) in trace.t.iter().enumerate() {
        assert_eq!(t, (k as f64 * 0.01).min(20.0), "sample {k}");
    }
    // the switches, each at its time exactly, the one at 20 s (the final time) not made
    let switches: Vec<f64> = trace.after_switch.iter().map(|&(t, _)| t).collect();
    assert_eq!(switches, vec![5.0, 10.0, 15.0]);
    assert_eq!(trace.graph[trace.at(4.99)], 0);
    assert_eq!(trace.graph[trace.at(5.0)], 1);
    assert_eq!(trace.graph[trace.at(15.0)], 3);
    // a loose tolerance on the stiff attitude loops: the controller overshoots and retries
    assert!(stats.rejected_steps > 0, "no rejected step");
    assert!(stats.rejected_steps < stats.steps / 4, "{} rejected of {}", stats.rejected_steps, stats.steps);
    // at least one step per sampling interval, and every step ends on t = 20 s
    // (measured: 9109 steps, 1450 rejected; bound 20 % above)
    assert!(stats.steps >= 2000 && stats.steps < 11_000, "{} steps", stats.steps);
    assert_eq!(stats.t_final, 20.0);
    // k1 at every accepted state (first stages, and the final state), six trial stages per try
    assert_eq!(stats.evaluations, 1 + 7 * stats.steps + 6 * stats.rejected_steps);
    // still a faithful run of the paper: the formation converges
    let last = trace.t.len() - 1;
    assert!(trace.max_formation_error(last) < 1e-3, "{}", trace.max_formation_error(last));
}

#[test]
fn a_rk4_run_reports_no_rejections_and_its_step_count() {
    let (trace, stats) = run_with_stats(&chains_with("time: (step: 0.002, duration: 1.0, sample_period: 0.02),"));
    assert_eq!(trace.t.len(), 51);
    // 1.3 s switch is past the end; 500 steps of 2 ms land on every 20 ms sample
    assert_eq!(stats.steps, 500);
    assert_eq!(stats.rejected_steps, 0);
    assert_eq!(stats.evaluations, 1 + 4 * 500);
}
