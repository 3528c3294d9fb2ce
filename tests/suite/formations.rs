//! Formations as data: a generated shape gives the same run as its offsets written out, and
//! time-varying formations are tracked with their derivatives fed forward.

use crate::util;

const PAPER_OFFSETS: &str = r#"formation: {"Offsets": (offsets: {
        "uav1": (0.0, 0.0, 0.0),
        "uav2": (5.0, 0.0, 0.0),
        "uav3": (5.0, -5.0, 0.0),
        "uav4": (0.0, -5.0, 0.0),
        "auv5": (2.5, -2.5, -15.0),
    })},"#;

#[test]
fn the_generated_pyramid_is_the_papers_formation() {
    let generated = util::paper_variant(&[(PAPER_OFFSETS, r#"formation: {"Pyramid": (side: 5.0, depth: 15.0)},"#)]);
    let (a, b) = (util::run_text(&generated), util::run_text(&util::paper_text()));
    let end = a.t.len() - 1;
    assert_eq!((a.agents.len(), b.agents.len()), (5, 5));
    for (x, y) in a.agents.iter().zip(&b.agents) {
        assert_eq!(x.position[end], y.position[end], "{}", x.name);
    }
}

#[test]
fn chains_track_a_rotating_ring_exactly() {
    // order-3 chains around a reference at rest, slots on a ring of radius 4 m turning at
    // 0.5 rad/s: (40) with d^(k) fed forward has no steady error
    let agents: Vec<String> = (0..5)
        .map(|i| {
            let link = if i == 0 { ", reference: (name: \"r\")" } else { "" };
            format!("(name: \"a{i}\", template: \"chain\", initial: (position: ({:?}, 0.0, 0.0)){link})", i as f64)
        })
        .collect();
    let text = format!(
        r#"(time: (step: 0.01, duration: 30.0, sample_period: 0.1), world: (gravity: (0.0, 0.0, 0.0)),
        templates: {{"chain": (plant: {{"IntegratorChain": (order: 3, dim: 3)}},
            protocol: {{"GeneralizedSlotineLi": (alpha: [4.0, 4.0], k: [9.0, 6.0])}})}},
        references: {{"r": {{"Constant": (position: (0.0, 0.0, 2.0))}}}},
        agents: [{}],
        formation: {{"Rotating": (shape: {{"Ring": (radius: 4.0)}}, rate: 0.5)}},
        topology: (schedule: {{"Fixed": (graph: (name: "star", receives: {{"a1": ["a0"], "a2": ["a1"], "a3": ["a0"], "a4": ["a3"]}}))}}))"#,
        agents.join(", ")
    );
    let trace = util::run_text(&text);
    let end = trace.t.len() - 1;
    // at t = 0 the largest error is a3's, which hears a0: x_3 − x_0 − (p_3 − p_0) with x_i = (i, 0, 0)
    // and slot k at 4 (cos 2πk/5, sin 2πk/5, 0)
    let angle = std::f64::consts::TAU * 3.0 / 5.0;
    let initial = (3.0 - 4.0 * (angle.cos() - 1.0)).hypot(4.0 * angle.sin());
    let e0 = trace.max_formation_error(0);
    assert!((e0 - initial).abs() < 1e-9, "initial formation error {e0}, not {initial}");
    assert!(trace.max_formation_error(end) < 1e-8, "{}", trace.max_formation_error(end));
    // and the slots did turn: agent 0 has gone round its ring 30·0.5/2π ≈ 2.4 times
    let p = trace.agent("a0").position[end];
    let angle = p.y.atan2(p.x);
    let expected = (15.0f64 + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI;
    assert!((angle - expected).abs() < 1e-6, "{angle} vs {expected}");
}

#[test]
fn the_papers_vehicles_hold_a_breathing_pyramid() {
    let text = util::paper_variant(&[(
        PAPER_OFFSETS,
        r#"formation: {"Breathing": (shape: {"Pyramid": (side: 5.0, depth: 15.0)}, amplitude: 0.1, frequency: 0.5)},"#,
    )]);
    let trace = util::run_text(&text);
    // the pyramid's size swings by ±10 %, the formation follows it within centimetres
    for k in (0..trace.t.len()).filter(|&k| trace.t[k] >= 12.0) {
        assert!(trace.max_formation_error(k) < 0.02, "at {}: {}", trace.t[k], trace.max_formation_error(k));
    }
    // and the square's diagonal is 5√2 (1 + 0.1 sin(0.5 t)), swinging by ±0.7 m
    let (a, b) = (trace.agent("uav1"), trace.agent("uav3"));
    let diagonal = 5.0 * 2f64.sqrt();
    for k in (0..trace.t.len()).filter(|&k| trace.t[k] >= 12.0) {
        let expected = diagonal * (1.0 + 0.1 * (0.5 * trace.t[k]).sin());
        let size = (a.position[k] - b.position[k]).norm();
        assert!((size - expected).abs() < 0.04, "at {}: {size} vs {expected}", trace.t[k]);
    }
}
