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

/// The issue's team with its AUVs replaced by quadrotors, for 10 s: the hull with thrust along
/// body y (Case 2 of the attitude resolution, φ_d = asin(μ_z / (u cos θ)), (30)) is asked for
/// more than it can give, and the arcsin argument is clipped into [−1, 1], while the run itself
/// reaches its final time.
fn clipping_team() -> String {
    util::user_team_variant(&[
        ("path: Spline", "path: Stop"),
        ("duration: 20.0", "duration: 10.0"),
        (r#"(name: "a1", template: "auv""#, r#"(name: "a1", template: "quadrotor""#),
        (r#"(name: "a2", template: "auv""#, r#"(name: "a2", template: "quadrotor""#),
    ])
}

/// A run whose status is `ok` but whose attitude resolution clipped its arcsin argument says so:
/// which agent, when, for how long and how far past 1 (`flags[].peaks`, `warnings`, and a
/// `warning:` line instead of a note in the printed summary).
#[test]
fn a_clipped_arcsin_argument_is_a_warning_of_an_ok_run() {
    let loaded = util::parse(&clipping_team());
    let net = Model::assemble(&loaded).unwrap_or_else(|e| panic!("the spec assembles: {e}"));
    let mut sim = Simulation::new(net, loaded.spec.time.clone());
    let mut recorder = SummaryRecorder::new(loaded.name(), loaded.spec.report.clone());
    sim.run(&mut [&mut recorder], |_| {}).expect("the run reaches its final time");
    let summary = recorder.into_summary().expect("a summary");
    let h1 = summary.agents.iter().find(|a| a.name == "h1").unwrap();
    let peak = h1.peaks["asin_argument"];
    assert!(peak > 1.0, "h1's arcsin argument peaks at {peak}");
    let flag = summary.flags.iter().find(|f| f.agent == "h1" && f.flag == "attitude_clipped").expect("the clip flag");
    // the largest argument, above 1, was necessarily taken at a sample where it was clipped
    let while_raised = flag.peaks["asin_argument"];
    assert_eq!(while_raised.value, peak);
    assert!(flag.first <= while_raised.t && while_raised.t <= flag.last);
    assert!(flag.samples >= 1 && flag.time_raised > 0.0);
    // no quadrotor clips (Case 3's argument is at most 1 in magnitude), so h1's is the one warning
    assert!(summary.flags.iter().all(|f| f.agent == "h1" || f.flag != "attitude_clipped"), "{:?}", summary.flags);
    assert_eq!(summary.warnings.len(), 1, "{:?}", summary.warnings);
    let expected = format!(
        "h1 raised `attitude_clipped` from {:.3} s to {:.3} s, in {} samples ({:.3} s in all), with |asin_argument| up to {peak:.3} (at {:.3} s)",
        flag.first, flag.last, flag.samples, flag.time_raised, while_raised.t
    );
    assert_eq!(summary.warnings[0], expected);
    let table = summary.table();
    assert!(table.contains(&format!("  warning: {expected}\n")), "{table}");
    assert!(!table.contains("note: h1 raised `attitude_clipped`"), "{table}");
}
