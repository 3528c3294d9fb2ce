//! The graph schedules in a running network: random switching (seeded) under Theorem 1, and
//! range-limited communication whose graph follows the agents.

use crate::util;

use cohort::prelude::*;

/// Chains of order 2 in R^3 behind a reference, offsets p_i = (−3i, 0, 0), starting at `x0`.
fn spec(x0: &[f64], reference: &str, schedule: &str, topology_extra: &str, duration: f64) -> String {
    let agents: Vec<String> = x0
        .iter()
        .enumerate()
        .map(|(i, x)| {
            let link = if i == 0 { ", reference: (name: \"r\")" } else { "" };
            format!("(name: \"a{i}\", template: \"chain\", initial: (position: ({x:?}, 0.0, 0.0)){link})")
        })
        .collect();
    let offsets: Vec<String> = (0..x0.len()).map(|i| format!("\"a{i}\": ({:?}, 0.0, 0.0)", -3.0 * i as f64)).collect();
    format!(
        r#"(time: (step: 0.01, duration: {duration:?}, sample_period: 0.05), world: (gravity: (0.0, 0.0, 0.0)),
        templates: {{"chain": (plant: {{"IntegratorChain": (order: 2, dim: 3)}},
            protocol: {{"GeneralizedSlotineLi": (alpha: [2.0], k: [3.0])}})}},
        references: {{"r": {reference}}},
        agents: [{}],
        formation: {{"Offsets": (offsets: {{{}}})}},
        topology: ({topology_extra} schedule: {schedule}))"#,
        agents.join(", "),
        offsets.join(", ")
    )
}

fn run_with_summary(text: &str) -> (util::Trace, cohort::record::Summary) {
    let loaded = util::parse(text);
    let net = Model::assemble(&loaded).unwrap_or_else(|e| panic!("{e}"));
    let mut sim = Simulation::new(net, loaded.spec.time.clone());
    let mut trace = util::Trace::default();
    let mut summary = SummaryRecorder::new("schedules", loaded.spec.report.clone());
    sim.run(&mut [&mut trace, &mut summary], |_| {}).unwrap();
    trace.assert_complete(loaded.spec.time.duration);
    (trace, summary.into_summary().unwrap())
}

#[test]
fn theorem_1_holds_under_random_switching() {
    let x0 = [1.0, -4.0, -2.0, -12.0, 3.0, -20.0];
    let schedule = r#"{"RandomSwitching": (seed: 42, graphs: 5, min_dwell: 0.3, max_dwell: 1.5, extra_edges: 0.3)}"#;
    let text = spec(&x0, r#"{"Constant": (position: (0.0, 1.0, 0.0))}"#, schedule, "", 20.0);
    let (trace, summary) = run_with_summary(&text);
    assert!(summary.unreachable.is_empty(), "every random graph has a spanning tree");
    let switches = trace.graph.windows(2).filter(|w| w[0] != w[1]).count();
    // dwell times of 0.3 to 1.5 s over 20 s: at most 20/0.3 switches (measured: 20)
    assert!(switches > 10 && switches <= 66, "it switches: {switches} times");
    let end = trace.t.len() - 1;
    // the first random graph's largest disagreement at the start positions: measured 16 m (sums
    // of the integers above, so exact)
    let e0 = trace.max_formation_error(0);
    assert!(e0 > 10.0 && (e0 - 16.0).abs() < 1e-9, "initial formation error {e0}");
    assert!(trace.max_formation_error(end) < 1e-5, "{}", trace.max_formation_error(end));
}

#[test]
fn range_limited_edges_follow_the_agents_and_gaps_are_reported() {
    // a0..a3 spaced 3 m apart along x behind a reference that moves off at 1 m/s; they connect
    // within 4 m and disconnect beyond 5 m. a4 starts 40 m away: no edge ever reaches it.
    let x0 = [0.0, -3.0, -6.0, -9.0, -52.0];
    let reference = r#"{"Waypoints": (knots: [(0.0, (0.0, 0.0, 0.0)), (10.0, (10.0, 0.0, 0.0))])}"#;
    let schedule = r#"{"RangeLimited": (connect_range: 4.0, disconnect_range: 5.0)}"#;
    let text = spec(&x0, reference, schedule, "", 15.0);
    let (trace, summary) = run_with_summary(&text);
    // the graph at t = 0: each of a1..a3 hears its predecessor (and successor), a4 nobody
    assert_eq!(summary.unreachable.len(), 1, "{:?}", summary.unreachable);
    assert_eq!((summary.unreachable[0].from, summary.unreachable[0].agents.clone()), (0.0, vec!["a4".to_string()]));
    let end = trace.t.len() - 1;
    for i in 0..4 {
        let e = trace.agents[i].formation_error[end];
        assert!(e < 1e-3, "a{i} keeps its place in the convoy: {e}");
    }
    assert!(trace.agent("a4").formation_error[end].is_nan(), "a4 never had a neighbour");
    assert!((trace.agent("a4").position[end].x + 52.0).abs() < 1e-12, "and never moved");
}

#[test]
fn a_range_limited_graph_changes_when_agents_cross_the_ranges() {
    // a1 starts out of range (6 m behind a0) and a0's reference comes back to it: the edge
    // a1 ← a0 appears when they are within 4 m, a change the recorded graph index shows.
    let x0 = [0.0, -6.0];
    let reference = r#"{"Waypoints": (knots: [(0.0, (0.0, 0.0, 0.0)), (4.0, (-4.0, 0.0, 0.0))])}"#;
    let schedule = r#"{"RangeLimited": (connect_range: 4.0, disconnect_range: 5.0)}"#;
    let (trace, summary) = run_with_summary(&spec(&x0, reference, schedule, "", 10.0));
    let changes: Vec<f64> =
        trace.graph.windows(2).zip(&trace.t[1..]).filter(|(w, _)| w[0] != w[1]).map(|(_, t)| *t).collect();
    assert_eq!(changes.len(), 1, "one change: {changes:?}");
    // the leader moves as p(s) = −4(10s³ − 15s⁴ + 6s⁵): the distance falls under 4 m when the
    // leader has come 2 m back, at s = 1/2, t = 2 s (the follower has not moved yet)
    assert!((changes[0] - 2.0).abs() < 0.1, "at {}", changes[0]);
    assert_eq!(summary.unreachable.len(), 1, "a1 was unreachable until then");
    let end = trace.t.len() - 1;
    assert!(trace.agents[1].formation_error[end] < 1e-2);
}

/// Four paper quadrotors in a line, 4 m apart, behind a hovering reference, with range observers.
fn quadrotor_line(schedule: &str) -> String {
    format!(
        r#"(time: (step: 0.002, duration: 6.0, sample_period: 0.05), world: (gravity: (0.0, 0.0, -9.81)),
        include: ["{parts}"],
        references: {{"r": {{"Constant": (position: (0.0, 0.0, 5.0))}}}},
        agents: [
            (name: "a0", template: "quadrotor", initial: (position: (0.3, 0.2, 4.8)),
             reference: (name: "r", sensors: [{{"RelativePosition": ()}}])),
            (name: "a1", template: "quadrotor", initial: (position: (-3.3, 0.1, 5.1))),
            (name: "a2", template: "quadrotor", initial: (position: (-7.2, -0.2, 4.9))),
            (name: "a3", template: "quadrotor", initial: (position: (-11.4, 0.1, 5.2))),
        ],
        formation: {{"Line": (spacing: 4.0, direction: (-1.0, 0.0, 0.0))}},
        topology: (inactive_edges: Run, schedule: {schedule}))"#,
        parts = util::root().join("specs/parts/paper_vehicles.ron").display()
    )
}

#[test]
fn edge_slots_give_the_run_of_the_same_fixed_graph() {
    // each follower hears only its nearest agent in range (at the start the gaps grow down the
    // line, 3.6, 3.9 and 4.2 m, so that is its predecessor) and keeps hearing it while in range:
    // the graph is the chain a0 ← a1 ← a2 ← a3 throughout
    let slots = quadrotor_line(r#"{"RangeLimited": (connect_range: 5.0, disconnect_range: 6.0, max_neighbors: 1)}"#);
    let chain =
        quadrotor_line(r#"{"Fixed": (graph: (name: "chain", receives: {"a1": ["a0"], "a2": ["a1"], "a3": ["a2"]}))}"#);
    let (loaded_slots, loaded_chain) = (util::parse(&slots), util::parse(&chain));
    let net = Model::assemble(&loaded_slots).unwrap();
    assert_eq!(net.edge_count(), 3 + 1, "one slot per follower and the leader's reference edge");
    let run = |loaded: &LoadedSpec| {
        let mut sim = Simulation::new(Model::assemble(loaded).unwrap(), loaded.spec.time.clone());
        sim.run(&mut [], |_| {}).unwrap();
        sim.state().to_vec()
    };
    let (a, b) = (run(&loaded_slots), run(&loaded_chain));
    assert_eq!(a.len(), b.len());
    let gap = util::max_of(a.iter().zip(&b).map(|(x, y)| (x - y).abs()));
    assert!(gap < 1e-12, "the slot run departs from the fixed chain by {gap}");
    let (trace, _) = run_with_summary(&slots);
    let end = trace.t.len() - 1;
    assert!((1..4).all(|i| trace.agents[i].formation_error[end] < 0.05), "the line forms");
}
