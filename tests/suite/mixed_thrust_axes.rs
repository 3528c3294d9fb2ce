//! All three thrust axes in one network (`specs/mixed_thrust_axes.ron`): quadrotors (z, Case 3),
//! an AUV (x, Case 1) and an AUV-like hull with its thrust along y (Case 2) converge together.

use crate::util;

use std::f64::consts::FRAC_PI_2;

use cohort::prelude::load_spec;

fn run() -> util::Trace {
    let loaded = load_spec(util::root().join("specs/mixed_thrust_axes.ron")).unwrap_or_else(|e| panic!("{e}"));
    util::run(&loaded)
}

#[test]
fn every_case_converges_to_its_slot() {
    let trace = run();
    assert_eq!(trace.agents.len(), 6);
    for (from, tol) in [(8.0, 0.05), (10.0, 0.01)] {
        for k in (0..trace.t.len()).filter(|&k| trace.t[k] >= from) {
            assert!(trace.max_formation_error(k) < tol, "at {}: {}", trace.t[k], trace.max_formation_error(k));
        }
    }
    for a in &trace.agents {
        assert!(a.euler.iter().all(|e| e.x.abs() < FRAC_PI_2 && e.y.abs() < FRAC_PI_2), "{}", a.name);
    }
}

#[test]
fn the_body_y_vehicle_follows_its_neighbours_pitch_and_turns_with_the_formation() {
    let trace = run();
    let y = trace.agent("auv6");
    // Case 2: pitch is the independently controlled angle, following the neighbour of (45).
    // When the neighbour changes, so does the target: with α_2 = 1 the error obeys
    // ë + 2ė + e = 0 on the sliding manifold (a double pole at −1, (1 + t)e^{−t} = 0.04 after
    // 5 s), and k_2 = 2 adds a mode at −2: over each 5 s interval the error falls by more than
    // a factor of 6.
    let neighbour = ["uav2", "uav3", "auv5", "uav4"]; // G1..G4 in the spec
    for (start, end) in [(10.0, 14.99), (15.0, 19.99)] {
        let (a, b) = (trace.at(start), trace.at(end));
        let j = trace.agent(neighbour[trace.graph[a]]);
        let (e0, e1) = ((y.euler[a].y - j.euler[a].y).abs(), (y.euler[b].y - j.euler[b].y).abs());
        assert!(e1 < e0 / 6.0 && e1 < 0.03, "pitch error {e0} at {start} s, {e1} at {end} s");
    }
    // roll and yaw come from the attitude resolution (29)-(31): the hull turns at the leader's
    // 1 rad/s, its thrust axis (body y) along the circle. Case 2's yaw also holds the term
    // atan2(cos φ, sin φ sin θ), which moves by about 0.04 rad as the pitch swings by 0.2 rad
    // at a roll of 0.2: over 10 s, 0.004 rad/s at most.
    let (a, b) = (trace.at(10.0), trace.at(20.0));
    let rate = (y.euler[b].z - y.euler[a].z) / 10.0;
    assert!((rate - 1.0).abs() < 5e-3, "yaw rate {rate}");
    for k in a..=b {
        assert!((y.desired[k].x - y.euler[k].x).abs() < 1e-3, "roll tracks its desired value");
    }
}
