//! A summary does not hide a failure: an edge whose range observer never gets excitation keeps
//! its range error to the end, and the summary says so, even when a switch falls on the final
//! time (the paper's convention: G_k holds on [t_k, t_end], so the last sample is taken in the
//! graph that held until then).

use crate::util;

use cohort::prelude::*;

/// Three paper quadrotors in a line, translating together along x behind a reference. uav3 starts
/// 0.7 m farther from uav2 than its slot, along the line: its observer of uav3←uav2 starts from the
/// desired range (0.7 m short), and as everything moves along that line its bearing never changes,
/// so the estimate is never corrected. G1 (0 to 5 s) leaves uav3 with its reference only, G2 (5 to
/// 10 s) adds uav3←uav2; the period puts a switch back to G1 exactly at the end.
fn spec() -> String {
    let parts = util::root().join("specs/parts/paper_vehicles.ron");
    format!(
        r#"(
    name: "unexcited_edge",
    time: (step: 0.001, duration: 10.0, sample_period: 0.01),
    world: (gravity: (0.0, 0.0, -9.81)),
    report: (formation_tolerances: [0.05], range_tolerance: 0.01),
    include: ["{}"],
    references: {{"line": {{"Waypoints": (knots: [(0.0, (0.0, 0.0, 10.0)), (10.0, (10.0, 0.0, 10.0))])}}}},
    agents: [
        (name: "uav1", template: "quadrotor", initial: (position: (0.0, 0.0, 10.0)),
         reference: (name: "line", sensors: [{{"RelativePosition": ()}}])),
        (name: "uav2", template: "quadrotor", initial: (position: (3.0, 0.0, 10.0))),
        (name: "uav3", template: "quadrotor", initial: (position: (6.7, 0.0, 10.0)),
         reference: (name: "line", sensors: [{{"RelativePosition": ()}}])),
    ],
    formation: {{"Offsets": (offsets: {{"uav1": (0.0, 0.0, 0.0), "uav2": (3.0, 0.0, 0.0), "uav3": (6.0, 0.0, 0.0)}})}},
    topology: (
        inactive_edges: Run,
        schedule: {{"Periodic": (period: 5.0, graphs: [
            (name: "G1", receives: {{"uav2": ["uav1"]}}),
            (name: "G2", receives: {{"uav2": ["uav1"], "uav3": ["uav2"]}}),
        ])}},
    ),
)"#,
        parts.display()
    )
}

#[test]
fn an_unexcited_edge_is_reported_at_the_end_even_when_a_switch_falls_on_the_final_time() {
    // an absolute include path works from anywhere (the spec lives in a temporary folder)
    let dir = std::env::temp_dir().join(format!("cohort-summary-honesty-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("unexcited_edge.ron");
    std::fs::write(&path, spec()).unwrap();
    let loaded = load_spec(&path).unwrap_or_else(|e| panic!("the spec loads: {e}"));
    let net = Model::assemble(&loaded).unwrap_or_else(|e| panic!("the spec assembles: {e}"));
    let mut sim = Simulation::new(net, loaded.spec.time.clone());
    let mut recorder = SummaryRecorder::new(loaded.name(), loaded.spec.report.clone());
    sim.run(&mut [&mut recorder], |_| {}).expect("the run");
    let summary = recorder.into_summary().expect("a summary");
    let range = summary.range.as_ref().expect("range observers");

    // the switch at 10 s is not made: only the one at 5 s happened, and the final sample is in G2
    assert_eq!(range.after_switches.len(), 1);
    assert_eq!((range.after_switches[0].t, range.after_switches[0].graph.as_str()), (5.0, "G2"));
    // uav3←uav2 kept its initial error of 0.7 m; it is active at the end, so both maxima show it
    assert!((range.final_max_error - 0.7).abs() < 0.05, "active: {}", range.final_max_error);
    assert!(range.final_max_error_all_edges == range.final_max_error, "all: {}", range.final_max_error_all_edges);
    assert_eq!(range.final_edges_above_tolerance.len(), 1);
    let edge = &range.final_edges_above_tolerance[0];
    assert_eq!((edge.agent.as_str(), edge.neighbor.as_str(), edge.active), ("uav3", "uav2", true));
    assert!(edge.error == range.final_max_error, "{}", edge.error);
    // uav3 settles between its slot (the reference's view) and 0.7 m off (uav2's wrong one)
    let uav3 = summary.agents[2].final_formation_error.unwrap();
    assert!(uav3 > 0.2 && uav3 < 0.5, "uav3 ends {uav3} m from its slot");
    assert_eq!(summary.formation[0].after, None);

    let table = summary.table();
    println!("{table}");
    assert!(table.contains("formation errors never below 0.05 m for good (largest at the end: "), "{table}");
    assert!(
        table.contains(&format!("warning: uav3←uav2 ends with a range error of {:.3e} m, above 0.01 m\n", edge.error)),
        "{table}"
    );
    assert!(table.contains("largest range error at the end: 6."), "{table}");
    assert!(!table.contains("not reached"), "{table}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn an_edge_outside_the_final_graph_is_still_reported() {
    // the same run ending at 7.5 s with G1 and G2 swapped: uav3←uav2 is not in the final graph
    let text = spec()
        .replace(r#"(name: "G1", receives: {"uav2": ["uav1"]}),"#, "")
        .replace(r#"(name: "G2", receives: {"uav2": ["uav1"], "uav3": ["uav2"]}),"#, r#"(name: "G2", receives: {"uav2": ["uav1"], "uav3": ["uav2"]}), (name: "G1", receives: {"uav2": ["uav1"]}),"#)
        .replace("duration: 10.0", "duration: 7.5");
    let loaded = util::parse(&text);
    let net = Model::assemble(&loaded).unwrap();
    let mut sim = Simulation::new(net, loaded.spec.time.clone());
    let mut recorder = SummaryRecorder::new(loaded.name(), loaded.spec.report.clone());
    sim.run(&mut [&mut recorder], |_| {}).unwrap();
    let summary = recorder.into_summary().unwrap();
    let range = summary.range.as_ref().unwrap();
    // the only active observed edge at the end is uav2←uav1, exact from the start
    assert!(range.final_max_error < 1e-6, "{}", range.final_max_error);
    // uav3←uav2 kept its initial error of 0.7 m, as in the run above
    assert!((range.final_max_error_all_edges - 0.7).abs() < 0.05, "{}", range.final_max_error_all_edges);
    assert_eq!(range.final_edges_above_tolerance.len(), 1);
    let edge = &range.final_edges_above_tolerance[0];
    assert!(edge.error == range.final_max_error_all_edges, "{}", edge.error);
    assert_eq!((edge.agent.as_str(), edge.neighbor.as_str(), edge.active), ("uav3", "uav2", false));
    assert!(summary.table().contains("(not in the final graph)"));
}
