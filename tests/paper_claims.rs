//! The paper's Section 5 claims, asserted on the real run of `specs/paper_section5.ron`
//! (SCENARIO.md, "What the closed loop must show"), and the variants SCENARIO.md and ERRATA.md
//! describe: r̂(0) = 1 m, the freeze policy, the reduced model, the exact desired-attitude rate.

mod util;

use std::f64::consts::FRAC_PI_2;
use std::sync::OnceLock;

use util::Trace;

fn paper() -> &'static Trace {
    static RUN: OnceLock<Trace> = OnceLock::new();
    RUN.get_or_init(|| util::run_text(&util::paper_text()))
}

/// Every sample at or after `from`.
fn samples_from(trace: &Trace, from: f64) -> impl Iterator<Item = usize> + '_ {
    (0..trace.t.len()).filter(move |&k| trace.t[k] >= from - 1e-9)
}

#[test]
fn the_run_covers_20_s_sampled_every_10_ms() {
    let trace = paper();
    assert_eq!(trace.t.len(), 2001);
    assert_eq!(trace.t[0], 0.0);
    assert!((trace.t[2000] - 20.0).abs() < 1e-12);
}

#[test]
fn formation_errors_are_below_5_cm_from_8_s_and_below_1_cm_from_10_s() {
    let trace = paper();
    for (from, tol) in [(8.0, 0.05), (10.0, 0.01)] {
        for k in samples_from(trace, from) {
            assert!(
                trace.max_formation_error(k) < tol,
                "at t = {}: formation error {} >= {tol}",
                trace.t[k],
                trace.max_formation_error(k)
            );
        }
    }
    // and they were not small to begin with: the agents start metres away from their slots
    assert!(trace.max_formation_error(0) > 5.0);
}

#[test]
fn active_range_errors_are_below_1_cm_from_1_s() {
    let trace = paper();
    for k in samples_from(trace, 1.0) {
        assert!(trace.max_active_range_error(k) < 0.01, "at t = {}", trace.t[k]);
    }
    // the observers start from the desired ranges, which are off by metres
    assert!(trace.max_active_range_error(0) > 1.0);
}

#[test]
fn no_range_error_appears_at_the_switches() {
    let trace = paper();
    let times: Vec<f64> = trace.after_switch.iter().map(|s| s.0).collect();
    // the switch at 20 s falls on the final time and is not made: G4 holds on [15, 20]
    assert_eq!(times, vec![5.0, 10.0, 15.0]);
    for (t, err) in &trace.after_switch {
        assert!(*err < 1e-4, "right after the switch at {t} s the largest active range error is {err}");
    }
}

#[test]
fn quadrotor_yaws_reach_the_leaders_1_rad() {
    let trace = paper();
    let end = trace.t.len() - 1;
    for name in ["uav1", "uav2", "uav3", "uav4"] {
        let psi = trace.agent(name).euler[end].z;
        assert!((psi - 1.0).abs() < 1e-6, "{name}: yaw {psi} at 20 s");
    }
}

#[test]
fn the_auv_yaw_grows_at_1_rad_per_s() {
    // the formation turns at the leader's 1 rad/s, and the AUV heads along its circle
    let trace = paper();
    let auv = trace.agent("auv5");
    let (a, b) = (trace.at(10.0), trace.at(20.0));
    let rate = (auv.euler[b].z - auv.euler[a].z) / 10.0;
    assert!((rate - 1.0).abs() < 1e-3, "yaw rate {rate} rad/s");
    assert!(auv.euler[b].z > std::f64::consts::PI, "the yaw is not wrapped");
}

#[test]
fn roll_and_pitch_stay_below_half_pi() {
    let trace = paper();
    for a in &trace.agents {
        for e in &a.euler {
            assert!(e.x.abs() < FRAC_PI_2 && e.y.abs() < FRAC_PI_2, "{}: {e}", a.name);
        }
    }
}

#[test]
fn the_auv_roll_tracks_its_neighbours_roll() {
    // (45) in Case 1: the AUV's roll follows the roll of the quadrotor it receives from
    let trace = paper();
    let neighbour = ["uav4", "uav2", "uav3", "uav1"]; // G1..G4, SCENARIO.md
    let auv = trace.agent("auv5");
    let mut worst: f64 = 0.0;
    for k in samples_from(trace, 10.0) {
        let j = trace.agent(neighbour[trace.graph[k]]);
        worst = worst.max((auv.euler[k].x - j.euler[k].x).abs());
    }
    // the neighbour's roll itself is about 0.015 rad on the circle
    assert!(worst < 1e-3, "largest roll difference {worst} rad");
    let end = trace.t.len() - 1;
    assert!(auv.euler[end].x.abs() > 0.01, "the roll is not trivially zero");
}

#[test]
fn with_initial_ranges_of_1_m_the_observers_converge_within_about_4_s() {
    let trace = util::run_text(&util::paper_variant(&[("initial_range: Desired", "initial_range: Value(1.0)")]));
    // all 13 observers run (run policy): every edge, active or not
    let worst_after = |from: f64| {
        samples_from(&trace, from)
            .map(|k| trace.edges.iter().map(|e| e.error(k)).fold(0.0, f64::max))
            .fold(0.0, f64::max)
    };
    assert_eq!(trace.edges.len(), 13);
    assert!(trace.edges.iter().map(|e| e.error(0)).fold(0.0, f64::max) > 10.0);
    assert!(worst_after(4.0) < 0.01, "{}", worst_after(4.0));
    assert!(worst_after(2.0) > 0.01, "convergence takes a few seconds from 1 m");
}

#[test]
fn with_the_freeze_policy_centimetre_residuals_remain() {
    // ERRATA.md: an observer that runs only while its edge is active loses its excitation; with
    // tanh for sign its error never dies out. The run completes, errors appear at the switches,
    // centimetre residuals remain at 20 s, and the AUV's pitch stays as far from ±π/2 as under
    // the run policy (measured: switch errors 5.7e-2, 4.0e-2, 3.9e-2 m; at 20 s the largest
    // active range error 3.9e-2 m and formation error 3.9e-2 m; the AUV's |θ| at most 0.504 rad).
    let trace = util::run_text(&util::paper_variant(&[("inactive_edges: Run", "inactive_edges: Freeze")]));
    assert_eq!(trace.t.len(), 2001, "the run covers its 20 s");
    let times: Vec<f64> = trace.after_switch.iter().map(|s| s.0).collect();
    assert_eq!(times, vec![5.0, 10.0, 15.0]);
    for (t, err) in &trace.after_switch {
        assert!((1e-2..1e-1).contains(err), "right after the switch at {t} s the largest active range error is {err}");
    }
    let end = trace.t.len() - 1;
    let range = trace.max_active_range_error(end);
    let formation = trace.max_formation_error(end);
    assert!((1e-2..1e-1).contains(&range), "largest active range error at 20 s: {range} m");
    assert!((1e-2..1e-1).contains(&formation), "largest formation error at 20 s: {formation} m");
    // the leader knows its reference exactly: its error is the run policy's
    let leader = trace.agent("uav1").formation_error[end];
    assert!(leader < 1e-3, "the leader's formation error at 20 s: {leader} m");
    assert!(formation > 10.0 * paper().max_formation_error(end));
    let auv = trace.agent("auv5");
    assert!(auv.euler.iter().all(|e| e.iter().all(|v| v.is_finite())), "the AUV's attitude is finite");
    let pitch = auv.euler.iter().map(|e| e.y.abs()).fold(0.0, f64::max);
    assert!(pitch < 0.6, "the AUV's largest |pitch| is {pitch} rad (π/2 = 1.571)");
}

#[test]
fn the_rigid_body_and_the_reduced_model_agree() {
    let reduced = util::run_text(&util::paper_variant(&[("model: RigidBody", "model: Reduced")]));
    let rigid = paper();
    let mut worst: f64 = 0.0;
    for (a, b) in rigid.agents.iter().zip(&reduced.agents) {
        for (p, q) in a.position.iter().zip(&b.position) {
            worst = worst.max((p - q).norm());
        }
    }
    assert!(worst < 1e-4, "largest position difference {worst} m");
}

#[test]
fn the_exact_desired_attitude_rate_also_meets_the_claims_and_is_the_derivative() {
    let exact = util::run_text(&util::paper_variant(&[(
        "desired_rate: DirtyDerivative(time_constant: 0.01)",
        "desired_rate: Exact",
    )]));
    for (from, tol) in [(8.0, 0.05), (10.0, 0.01)] {
        assert!(samples_from(&exact, from).all(|k| exact.max_formation_error(k) < tol));
    }
    let end = exact.t.len() - 1;
    assert!(exact.max_formation_error(end) < paper().max_formation_error(end));

    // η̇_d against a central difference of the recorded η_d, away from the switches (where η_d
    // jumps): the exact rate matches to the difference's own O(h²) error, the dirty derivative
    // lags by its time constant.
    let mismatch = |trace: &Trace| {
        let mut worst: f64 = 0.0;
        for k in 1..trace.t.len() - 1 {
            let t = trace.t[k];
            if t < 2.0 || (t / 5.0 - (t / 5.0).round()).abs() * 5.0 < 0.05 {
                continue;
            }
            let h = trace.t[k + 1] - trace.t[k - 1];
            for a in &trace.agents {
                let fd = (a.desired[k + 1] - a.desired[k - 1]) / h;
                worst = worst.max((fd - a.desired_rate[k]).norm());
            }
        }
        worst
    };
    let (e, d) = (mismatch(&exact), mismatch(paper()));
    assert!(e < 1e-3 && e < d / 10.0, "exact rate mismatch {e}, dirty {d}");
}
