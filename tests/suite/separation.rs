//! Separation: the summary's closest approach of two agents, with the pair and the time, its
//! warning below the report's `safety_radius`, and the sweep's `min_separation` column.

use crate::util;

use cohort::prelude::*;
use cohort::sweep::metrics::{MetricColumns, Status};
use cohort::sweep::value::Cell;

/// ω = π/2 rad/s: agent a runs on x = 1 + sin(ωt), agent b on x = −1 − sin(ωt) at y = 0.4, so
/// that they pass each other at t = 3 s (sin(3π/2) = −1), 0.4 m apart; agent c stays 10 m away.
fn near_miss(safety_radius: &str) -> String {
    let w = std::f64::consts::FRAC_PI_2;
    format!(
        r#"(
    name: "near_miss",
    time: (step: 0.01, duration: 5.0, sample_period: 0.01),
    world: (gravity: (0.0, 0.0, 0.0)),
    report: ({safety_radius}),
    agents: [
        (name: "a", plant: {{"ScriptedMotion": (center: (1.0, 0.0, 0.0), amplitude: (1.0, 0.0, 0.0), frequency: {w:?}, spin: 0.0)}}),
        (name: "b", plant: {{"ScriptedMotion": (center: (-1.0, 0.4, 0.0), amplitude: (-1.0, 0.0, 0.0), frequency: {w:?}, spin: 0.0)}}),
        (name: "c", plant: {{"ScriptedMotion": (center: (0.0, 10.0, 0.0), amplitude: (0.0, 0.0, 0.0), frequency: {w:?}, spin: 0.0)}}),
    ],
    topology: (schedule: {{"Fixed": (graph: (name: "G", receives: {{"b": ["a"], "c": ["b"]}}))}}),
)"#
    )
}

fn summary_of(text: &str) -> Summary {
    let loaded = util::parse(text);
    let net = Model::assemble(&loaded).unwrap_or_else(|e| panic!("the spec assembles: {e}"));
    let mut sim = Simulation::new(net, loaded.spec.time.clone());
    let mut recorder = SummaryRecorder::new(loaded.name(), loaded.spec.report.clone());
    sim.run(&mut [&mut recorder], |_| {}).expect("the run");
    recorder.into_summary().expect("a summary")
}

/// The distance of a and b at time t: |(2 + 2 sin ωt, −0.4, 0)|.
fn distance(t: f64) -> f64 {
    let dx = 2.0 + 2.0 * (std::f64::consts::FRAC_PI_2 * t).sin();
    (dx * dx + 0.16).sqrt()
}

#[test]
fn the_closest_approach_is_the_exact_one_with_its_pair_and_time() {
    let summary = summary_of(&near_miss("safety_radius: 0.5"));
    let sep = summary.separation.as_ref().expect("three agents have a separation");
    assert_eq!(sep.agents, ["a".to_string(), "b".to_string()]);
    // the exact minimum over the samples is at the sample t = 3 s, 0.4 m apart
    assert!((sep.t - 3.0).abs() < 1e-9, "at {}", sep.t);
    assert!((sep.min_distance - 0.4).abs() < 1e-12, "{}", sep.min_distance);
    // and it is the smallest of the distances at every sample
    let samples: Vec<f64> = (0..=500).map(|k| k as f64 * 0.01).collect();
    let exact = samples.iter().map(|&t| distance(t)).fold(f64::INFINITY, f64::min);
    assert!((sep.min_distance - exact).abs() < 1e-12, "{} vs {exact}", sep.min_distance);
    // below 0.5 m while |2 + 2 sin ωt| < 0.3: |t − 3| < (2/π) acos(0.85) = 0.353 s
    let below: Vec<f64> = samples.iter().copied().filter(|&t| distance(t) < 0.5).collect();
    assert_eq!(below.len(), 71);
    assert_eq!((sep.samples_below, sep.first_below.map(|t| (t * 100.0).round())), (71, Some(265.0)));
    assert_eq!((sep.safety_radius, sep.below_safety_radius), (Some(0.5), true));
    assert_eq!(summary.warnings.len(), 1, "{:?}", summary.warnings);
    assert!(summary.warnings[0].starts_with("a and b came within 0.400 m of each other at 3.000 s"));

    let table = summary.table();
    assert!(table.contains("  closest approach: a and b, 0.400 m apart at 3.00 s (safety radius 0.5 m)\n"), "{table}");
    assert!(table.contains("  warning: a and b came within 0.400 m"), "{table}");

    // the sweep's column
    let columns = MetricColumns::from_summary(&summary, &[], None);
    let names: Vec<String> = columns.columns().into_iter().map(|c| c.0).collect();
    let k = names.iter().position(|n| n == "min_separation").expect("a min_separation column");
    let cells = columns.cells(Some(&summary), Status::Ok, "", 5.0);
    assert_eq!(cells[k], Cell::Float(sep.min_distance));
}

#[test]
fn above_the_safety_radius_or_without_one_there_is_no_warning() {
    for report in ["safety_radius: 0.3", ""] {
        let summary = summary_of(&near_miss(report));
        let sep = summary.separation.as_ref().unwrap();
        assert!((sep.min_distance - 0.4).abs() < 1e-12);
        assert!(!sep.below_safety_radius && sep.samples_below == 0 && sep.first_below.is_none());
        assert!(summary.warnings.is_empty(), "{:?}", summary.warnings);
        assert!(!summary.table().contains("warning"), "{}", summary.table());
    }
}

#[test]
fn a_safety_radius_must_be_positive() {
    let loaded = parse_spec(near_miss("safety_radius: -1.0"), "near_miss.ron");
    let message = loaded.err().expect("a negative radius is refused").to_string();
    assert!(message.contains("safety_radius"), "{message}");
}
