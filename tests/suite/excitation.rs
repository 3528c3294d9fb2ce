//! Remark 1 and Proposition 1: the excitation monitor of the range observer, and a
//! pre-excitation phase that makes an otherwise unexcited edge converge.

use crate::util;

use cohort::prelude::*;

const OBSERVER: &str =
    r#"observer: {"RangeObserver": (alpha: 5.0, gamma: 5.0, sign: Tanh(1000.0), initial_range: Desired)}"#;
const PROTOCOL: &str = r#"protocol: {"SlotineLiFormation": (alpha_1: 2.0, k_1: 3.0, alpha_2: 3.0, k_2: 3.0)}"#;

/// Two paper quadrotors on a line of sight: `lead` hovers at its reference (0, 0, 10); `f`, at
/// rest 8 m away along x, is to keep 5 m from it, and its observer starts at r̂(0) = |d| = 5 m.
/// Its estimate says it is in formation, so it never moves: Φ ≡ 0 and r̃ = −3 m for ever.
fn line_of_sight(observer: &str, protocol: &str, duration: f64) -> String {
    let text = util::paper_text();
    let start = text.find("    templates: {").expect("the paper spec has templates");
    let end = text.find("        // AUV:").expect("the quadrotor template comes first");
    let quadrotor = text[start..end].replace(OBSERVER, observer).replace(PROTOCOL, protocol);
    assert!(quadrotor.contains(observer) && quadrotor.contains(protocol));
    format!(
        r#"(name: "line_of_sight", time: (step: 0.001, duration: {duration:?}, sample_period: 0.01),
    world: (gravity: (0.0, 0.0, -9.81)),
    report: (formation_tolerances: [0.01], range_tolerance: 0.01),
{quadrotor}    }},
    references: {{"hover": {{"Constant": (position: (0.0, 0.0, 10.0))}}}},
    agents: [
        (name: "lead", template: "quadrotor", initial: (position: (0.0, 0.0, 10.0)),
         reference: (name: "hover", sensors: [{{"RelativePosition": ()}}])),
        (name: "f", template: "quadrotor", initial: (position: (8.0, 0.0, 10.0))),
    ],
    formation: {{"Offsets": (offsets: {{"lead": (0.0, 0.0, 0.0), "f": (5.0, 0.0, 0.0)}})}},
    topology: (schedule: {{"Fixed": (graph: (name: "pair", receives: {{"f": ["lead"]}}))}}),
)"#
    )
}

const MONITORED: &str = r#"observer: {"RangeObserver": (alpha: 5.0, gamma: 5.0, sign: Tanh(1000.0), initial_range: Desired, excitation: Some((window: 1.0, resolution: 0.1)))}"#;

fn summarise(text: &str) -> (Summary, util::Trace) {
    let loaded = util::parse(text);
    let network = Model::assemble(&loaded).unwrap_or_else(|e| panic!("the spec assembles: {e}"));
    let mut sim = Simulation::new(network, loaded.spec.time.clone());
    let mut summary = SummaryRecorder::new("test", loaded.spec.report.clone());
    let mut trace = util::Trace::default();
    sim.run(&mut [&mut summary, &mut trace], |_| {}).unwrap_or_else(|e| panic!("the run completes: {e}"));
    trace.assert_complete(loaded.spec.time.duration);
    (summary.into_summary().expect("a summary"), trace)
}

#[test]
fn an_edge_on_its_line_of_sight_is_never_excited_and_the_summary_says_so() {
    let (summary, trace) = summarise(&line_of_sight(MONITORED, PROTOCOL, 10.0));
    let x = summary.excitation.as_ref().expect("the monitor is summarised");
    assert_eq!(x.edges.len(), 1);
    let e = &x.edges[0];
    assert_eq!((e.agent.as_str(), e.neighbor.as_str()), ("f", "lead"));
    assert!((e.initial_error - 3.0).abs() < 1e-9, "|r̃(0)| = {}", e.initial_error);
    // Φ ≡ 0: no excitation at all, the estimate stays where it started
    assert_eq!(e.capacity, 0.0);
    assert_eq!(e.sufficed_at, None);
    assert_eq!(x.all_sufficed_at, None);
    assert!((e.final_error - 3.0).abs() < 1e-6, "final range error {}", e.final_error);
    assert!((trace.max_formation_error(trace.t.len() - 1) - 3.0).abs() < 1e-3);
    let text = summary.table();
    assert!(text.contains("warning: f←lead was never excited enough"), "{text}");
}

#[test]
fn a_pre_excitation_phase_excites_the_edge_and_the_formation_follows() {
    // a sway across the line of sight until the monitor has seen R/γ = 4/5 s of excitation
    let wrapped = r#"protocol: {"PreExcitation": (protocol: {"SlotineLiFormation": (alpha_1: 2.0, k_1: 3.0, alpha_2: 3.0, k_2: 3.0)},
            amplitude: 3.0, angular_rate: 2.0, direction: (0.0, 1.0, 0.0), until: Excited(range_error: 4.0))}"#;
    let (summary, trace) = summarise(&line_of_sight(MONITORED, wrapped, 20.0));
    let x = summary.excitation.as_ref().expect("the monitor is summarised");
    let e = &x.edges[0];
    let phase = summary.flags.iter().find(|f| f.flag == "pre_excitation").expect("the phase is a flag");
    println!(
        "phase until {:.2} s, excitation sufficed at {:?}, final range error {:.2e}",
        phase.last, e.sufficed_at, e.final_error
    );
    // the phase lasts at least the excited time Proposition 1 needs, R/γ = 0.8 s, and not much
    // longer (measured: until 1.48 s; bound 10 % above)
    assert!(phase.last >= 0.8 && phase.last < 1.1 * 1.48, "phase ended at {}", phase.last);
    // the excitation sufficed for the actual |r̃(0)| = 3 m before the phase ended (R = 4 m ≥ 3 m)
    let sufficed = e.sufficed_at.expect("excited enough");
    assert!(sufficed <= phase.last, "sufficed at {sufficed}, phase until {}", phase.last);
    // measured 12.5 m of capacity (the sway goes on while the monitor's window fills); bound 10 %
    assert!(e.capacity >= 4.0 && e.capacity < 1.1 * 12.5, "capacity {}", e.capacity);
    // and the observer converged, then the formation law did its work
    assert!(e.final_error < 1e-3, "final range error {}", e.final_error);
    let last = trace.t.len() - 1;
    assert!(trace.max_formation_error(last) < 0.01, "final formation error {}", trace.max_formation_error(last));
    assert!(!summary.table().contains("never excited enough"));
}

#[test]
fn the_monitor_on_the_paper_run_says_when_every_edge_was_excited_enough() {
    let text = util::paper_variant(&[(OBSERVER, MONITORED)]);
    let (summary, trace) = summarise(&text);
    let x = summary.excitation.as_ref().expect("monitored");
    for e in &x.edges {
        println!(
            "{}←{}: |r̃(0)| {:.3}, capacity {:.3}, sufficed at {:?}, final {:.2e}",
            e.agent, e.neighbor, e.initial_error, e.capacity, e.sufficed_at, e.final_error
        );
    }
    // every observed edge between agents: the union of the four graphs
    assert_eq!(x.edges.len(), trace.edges.len());
    // the guarantee may come late or not at all on an edge that converges anyway (it is a lower
    // bound on the progress); where it comes, the edge has converged to the resolution by then
    let range = |e: &cohort::record::EdgeExcitation| {
        trace.edges.iter().find(|t| t.receiver == e.agent && t.sender == e.neighbor).expect("traced")
    };
    let mut guaranteed = 0;
    for e in &x.edges {
        if let Some(t) = e.sufficed_at {
            guaranteed += 1;
            let k = trace.at(t);
            assert!(
                range(e).error(k) <= 0.1 + 1e-9,
                "{}←{}: error {} at {t} s",
                e.agent,
                e.neighbor,
                range(e).error(k)
            );
        }
        assert!(e.final_error < 1e-6);
    }
    assert_eq!(x.edges.len(), 13, "the 13 observed pairs of SCENARIO.md");
    assert!(guaranteed >= x.edges.len() - 2, "{guaranteed} of {}", x.edges.len());
    let text = summary.table();
    assert!(!text.contains("never excited enough"), "{text}");
    // the monitor is a pure observer of the run: the trajectories are the paper's
    let ideal = util::run_text(&util::paper_text());
    assert_eq!((ideal.t.len(), ideal.agents.len(), trace.agents.len()), (2001, 5, 5));
    let worst = util::max_of((0..ideal.t.len()).flat_map(|k| {
        ideal.agents.iter().zip(&trace.agents).map(move |(a, b)| (a.position[k] - b.position[k]).norm())
    }));
    assert_eq!(worst, 0.0, "the monitor changed the run by {worst} m");
}

#[test]
fn a_monitor_with_bad_settings_or_a_phase_without_a_monitor_is_refused() {
    let bad = MONITORED.replace("window: 1.0", "window: -1.0");
    let err = Model::assemble(&util::parse(&line_of_sight(&bad, PROTOCOL, 1.0))).err().expect("refused").to_string();
    assert!(err.contains("excitation.window"), "{err}");
    let wrapped = r#"protocol: {"PreExcitation": (protocol: {"SlotineLiFormation": (alpha_1: 2.0, k_1: 3.0, alpha_2: 3.0, k_2: 3.0)},
            amplitude: 3.0, angular_rate: 2.0, direction: (0.0, 1.0, 0.0), until: Excited(range_error: 4.0))}"#;
    let err = Model::assemble(&util::parse(&line_of_sight(OBSERVER, wrapped, 1.0))).err().expect("refused").to_string();
    assert!(err.contains("reads `excitation_capacity`") && err.contains("`RangeObserver`"), "{err}");
}
