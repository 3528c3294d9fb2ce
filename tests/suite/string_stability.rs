//! String stability of the position law (44) along a chain of paper quadrotors
//! (`SlotineLiFormation`'s `feedforward`, plugins/src/protocols/slotine_li_formation.rs).
//!
//! A leader starts 0.5 m beside and above its reference; the 19 followers of the chain
//! q0 ← q1 ← … ← q19 start in their slots relative to it, so that every follower's disagreement
//! with its predecessor, e_k = ξ_k − ξ_{k−1} − (p_k − p_{k−1}), is zero at first and only the
//! leader's correction can disturb it.
//!
//! - With the paper's ξ̈_j fed forward, each hop answers its predecessor through
//!   T(s) = L (s² + C) / (s² + L C), whose gain exceeds 1 on a band of frequencies because the
//!   attitude loop L lags: the disagreement grows down the chain.
//! - With `feedforward: Commanded` the disagreement obeys s² e = −L C e on its own (T = 1 for
//!   identical vehicles): it stays zero all the way down, to the integrator's error (nanometres
//!   here, where the paper's law reaches a millimetre at the tail).

use crate::util;

/// The chain's spec, the paper's quadrotor with the given `feedforward`.
fn chain(feedforward: &str) -> String {
    let n = 20;
    let mut agents = String::new();
    let mut receives = String::new();
    for k in 0..n {
        let reference = if k == 0 { ", reference: (name: \"r\", sensors: [{\"RelativePosition\": ()}])" } else { "" };
        agents.push_str(&format!(
            "(name: \"q{k}\", template: \"chained\", initial: (position: ({:?}, 0.0, 5.5)){reference}),\n",
            0.5 - 3.0 * k as f64
        ));
        if k > 0 {
            receives.push_str(&format!("\"q{k}\": [\"q{}\"], ", k - 1));
        }
    }
    format!(
        r#"(time: (step: 0.002, duration: 6.0, sample_period: 0.01), world: (gravity: (0.0, 0.0, -9.81)),
        templates: {{"chained": (
            plant: {{"SpatialVehicle": (mass: 1.0, inertia: (0.0127, 0.0125, 0.0227), linear_damping: (0.0, 0.0, 0.0),
                angular_damping: (0.0, 0.0, 0.0), buoyancy: 0.0, thrust_axis: Z, model: RigidBody)}},
            sensors: [{{"Attitude": ()}}, {{"AngularRate": ()}}, {{"BodyVelocity": ()}}],
            edge_sensors: [{{"Bearing": ()}}],
            observer: {{"RangeObserver": (alpha: 5.0, gamma: 5.0, sign: Tanh(1000.0), initial_range: Desired)}},
            protocol: {{"SlotineLiFormation": (alpha_1: 2.0, k_1: 3.0, alpha_2: 3.0, k_2: 3.0, feedforward: {feedforward})}},
            inner_loop: {{"AttitudeCascade": (lambda_1: 3.0, k_3: 20.0, lambda_2: 3.0, k_4: 20.0, sign: Tanh(50.0),
                desired_rate: DirtyDerivative(time_constant: 0.01))}},
        )}},
        references: {{"r": {{"Constant": (position: (0.0, 0.0, 5.0))}}}},
        agents: [{agents}],
        formation: {{"Line": (spacing: 3.0, direction: (-1.0, 0.0, 0.0))}},
        topology: (schedule: {{"Fixed": (graph: (name: "chain", receives: {{{receives}}}))}}))"#
    )
}

/// max_t |e_k(t)| for each follower k = 1 … 19.
fn peak_disagreements(feedforward: &str) -> Vec<f64> {
    let trace = util::run_text(&chain(feedforward));
    assert_eq!(trace.agents.len(), 20);
    (1..trace.agents.len())
        .map(|k| {
            let (ahead, behind) = (&trace.agents[k - 1].position, &trace.agents[k].position);
            util::max_of(ahead.iter().zip(behind).map(|(a, b)| (b - a - nalgebra::Vector3::new(-3.0, 0.0, 0.0)).norm()))
        })
        .collect()
}

fn show(peaks: &[f64]) -> String {
    peaks.iter().map(|p| format!("{p:.2e}")).collect::<Vec<_>>().join(" ")
}

#[test]
fn the_measured_feedforward_amplifies_a_pulse_down_the_chain() {
    let peaks = peak_disagreements("Measured");
    eprintln!("peak disagreements, Measured: {}", show(&peaks));
    assert!(peaks[0] > 1e-4, "the leader's correction disturbs its follower: {:.3e} m", peaks[0]);
    assert!(peaks.windows(2).all(|w| w[1] > w[0]), "the peak grows at every hop: {}", show(&peaks));
    assert!(peaks[18] > 2.0 * peaks[0], "19 hops amplify it: {:.3e} m against {:.3e} m", peaks[18], peaks[0]);
    // measured: 4.83e-4 m at the first hop, 1.46e-3 m at the tail; bound ±10 %
    assert!((peaks[0] - 4.83e-4).abs() < 0.1 * 4.83e-4, "first hop {:.3e} m", peaks[0]);
    assert!((peaks[18] - 1.46e-3).abs() < 0.1 * 1.46e-3, "tail {:.3e} m", peaks[18]);
}

#[test]
fn the_commanded_feedforward_keeps_every_disagreement_at_zero() {
    let peaks = peak_disagreements("Commanded");
    let worst = util::max_of(peaks.iter().copied());
    assert!(
        worst < 1e-7,
        "T = 1: the followers copy the leader to integration error, yet one strays {worst:.3e} m: {}",
        show(&peaks)
    );
}
