//! The range observer (19)–(20) alone, on a scripted relative motion: Proposition 1's finite
//! time with excitation, and no motion without it.

use crate::util;

/// An observer agent spinning at `spin` at the origin, and a target moving on
/// (4, 0, 1) + `amplitude` sin(t); the observer starts from r̂(0) = r(0) + `offset`.
fn spec(spin: f64, amplitude: [f64; 3], offset: f64, gamma: f64, alpha: f64) -> String {
    let r0 = (16.0f64 + 1.0).sqrt(); // |(4, 0, 1)|: the target starts at its centre
    format!(
        r#"(
    time: (step: 0.001, duration: 2.0, sample_period: 0.005),
    world: (gravity: (0.0, 0.0, 0.0)),
    agents: [
        (name: "observer",
         plant: {{"ScriptedMotion": (center: (0.0, 0.0, 0.0), amplitude: (0.0, 0.0, 0.0), frequency: 1.0, spin: {spin:?})}},
         sensors: [{{"Attitude": ()}}, {{"AngularRate": ()}}, {{"BodyVelocity": ()}}],
         edge_sensors: [{{"Bearing": ()}}],
         observer: {{"RangeObserver": (alpha: {alpha:?}, gamma: {gamma:?}, sign: Tanh(1000.0), initial_range: Value({:?}))}}),
        (name: "target",
         plant: {{"ScriptedMotion": (center: (4.0, 0.0, 1.0), amplitude: ({:?}, {:?}, {:?}), frequency: 1.0, spin: 0.0)}}),
    ],
    topology: (schedule: {{"Fixed": (graph: (name: "G", receives: {{"observer": ["target"]}}))}}),
)"#,
        r0 + offset,
        amplitude[0],
        amplitude[1],
        amplitude[2]
    )
}

#[test]
fn with_excitation_the_estimate_is_exact_after_the_finite_time_of_proposition_1() {
    let (gamma, alpha, offset) = (5.0, 5.0, 1.0);
    let trace = util::run_text(&spec(0.5, [0.0, 2.0, 0.5], offset, gamma, alpha));
    let edge = &trace.edges[0];
    assert!((edge.error(0) - offset).abs() < 1e-12);
    // dr̃/dt = −γ sign(ΦᵀΦ r̃) exactly (the residual of (18) is zero from t = 0), so the error
    // cannot fall faster than γ: |r̃(t)| ≥ |r̃(0)| − γ t ...
    for k in 0..trace.t.len() {
        let bound = offset - gamma * trace.t[k];
        assert!(edge.error(k) >= bound - 1e-9, "at t = {}: {} below the bound {bound}", trace.t[k], edge.error(k));
    }
    // ... and with persistent excitation it reaches zero once the excitation has lasted
    // T_r = |r̃(0)|/γ: allow the filters 3/α to build Φ from Φ(0) = 0.
    let t_r = offset / gamma;
    let reached = trace.at(t_r + 3.0 / alpha);
    for k in reached..trace.t.len() {
        assert!(edge.error(k) < 1e-6, "at t = {}: |r̂ − r| = {}", trace.t[k], edge.error(k));
    }
}

#[test]
fn without_excitation_the_estimate_does_not_move() {
    // no relative motion and no rotation: w = 0 and Φ = 0, so (19) gives dr̂/dt = 0 exactly
    let trace = util::run_text(&spec(0.0, [0.0, 0.0, 0.0], 1.0, 5.0, 5.0));
    let edge = &trace.edges[0];
    let r0 = edge.estimate[0];
    assert!(edge.estimate.iter().all(|r| *r == r0), "the estimate moved");
    assert!((edge.error(trace.t.len() - 1) - 1.0).abs() < 1e-12);
}

#[test]
fn rotation_alone_does_not_excite_the_observer() {
    // the observer spinning in place turns the bearing, but Φ = G1[σ] + α G2[ω × σ] cancels the
    // rotation (15): without translation the range stays unobservable and r̂ stays put
    let trace = util::run_text(&spec(0.8, [0.0, 0.0, 0.0], 1.0, 5.0, 5.0));
    let edge = &trace.edges[0];
    // (Φ = α e with ė = −α e, e(0) = 0; numerically e is RK4's truncation error, so r̂ drifts
    // by γ·1000·|e|²·t, some 1e-8 m, against metres when the target moves.)
    let drift = util::max_of(edge.estimate.iter().map(|r| (r - edge.estimate[0]).abs()));
    assert!(drift < 1e-6, "r̂ moved by {drift}");
    let moving = util::run_text(&spec(0.8, [0.0, 2.0, 0.5], 1.0, 5.0, 5.0));
    assert!(moving.edges[0].error(moving.t.len() - 1) < 1e-6, "with translation it converges");
}
