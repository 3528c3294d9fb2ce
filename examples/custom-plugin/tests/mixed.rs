//! Both ways: a paper quadrotor follows this crate's point mass, and a second point mass follows
//! the quadrotor (`mixed.ron`), in a rotating formation. The point mass publishes what the
//! paper's law and range observer subscribe (their contracts); the second-order law (F1) makes
//! the leader's error to the reference obey ë = −k_v ė − k_p e exactly, so (F2) holds at every
//! sample.

use cohort::prelude::*;
use nalgebra::Vector3;

// Link the plugins the spec names.
use cohort_example_unicycle as _;
use cohort_plugins as _;

/// The leader's position and the reference's, at every sample.
#[derive(Default)]
struct Trace {
    t: Vec<f64>,
    leader: Vec<Vector3<f64>>,
    reference: Vec<(Vector3<f64>, Vector3<f64>)>,
}

impl Recorder for Trace {
    fn start(&mut self, _net: &RunView<'_>) -> Result<(), cohort::error::RecordError> {
        Ok(())
    }

    fn sample(&mut self, t: f64, net: &RunView<'_>) -> Result<(), cohort::error::RecordError> {
        self.t.push(t);
        self.leader.push(net.body(0).position);
        let r = net.body(net.agent_count());
        self.reference.push((r.position, r.velocity));
        Ok(())
    }
}

fn load() -> LoadedSpec {
    // the spec includes cohort's specs/parts/ by a path relative to itself
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("mixed.ron");
    load_spec(&path).unwrap_or_else(|e| panic!("mixed.ron loads: {e}"))
}

#[test]
fn a_paper_quadrotor_follows_a_point_mass_and_a_point_mass_follows_it() {
    let loaded = load();
    let net = Model::assemble(&loaded).unwrap_or_else(|e| panic!("mixed.ron assembles: {e}"));
    // every part declares what its contract says (the point mass and its law, and the paper's)
    cohort::contract::verify(&loaded, &net).unwrap_or_else(|e| panic!("contracts: {e}"));
    let mut sim = Simulation::new(net, loaded.spec.time.clone());
    let mut trace = Trace::default();
    let mut summary = SummaryRecorder::new(loaded.name(), loaded.spec.report.clone());
    sim.run(&mut [&mut trace, &mut summary], |_| {}).expect("the run");
    let s = summary.into_summary().expect("a summary");

    // (F2) for the leader against the reference: e = p_1 − p_r (its offset is 0), from
    // e(0) = (−2, 1, −1) m and ė(0) = −v_r(0) = (0, −1, 0) m/s, with λ = k_v / 2 = 2
    let (p_r0, v_r0) = trace.reference[0];
    let e0 = trace.leader[0] - p_r0;
    assert_eq!(e0, Vector3::new(-2.0, 1.0, -1.0));
    assert!((v_r0 - Vector3::new(0.0, 1.0, 0.0)).norm() < 1e-15);
    let lambda = 2.0;
    let mut worst: f64 = 0.0;
    for (k, &t) in trace.t.iter().enumerate() {
        let predicted = (e0 + (-v_r0 + lambda * e0) * t) * (-lambda * t).exp();
        let e = trace.leader[k] - trace.reference[k].0;
        let deviation = (e - predicted).norm() / e0.norm();
        // NaN-propagating: `f64::max` would drop a NaN deviation
        worst = if deviation.is_nan() || worst.is_nan() { f64::NAN } else { worst.max(deviation) };
    }
    let duration = loaded.spec.time.duration;
    assert!(trace.t.last().is_some_and(|t| (t - duration).abs() < 1e-9), "the run reached {duration} s");
    assert!(worst < 1e-9, "the leader deviates from (F2) by {worst:e} of |e(0)|");

    // the quadrotor, following a point mass through bearings and a range observer, forms
    let by_name = |n: &str| s.agents.iter().find(|a| a.name == n).unwrap();
    let uav = by_name("uav1");
    assert!(uav.final_formation_error.unwrap() < 1e-3, "uav1: {:?}", uav.final_formation_error);
    let settle = s.formation[1].after.expect("the formation settles below 1 cm");
    assert!((5.5..7.5).contains(&settle), "every formation error < 0.01 m after {settle} s");
    let range = s.range.as_ref().expect("a range observer");
    assert!(range.settle.as_ref().and_then(|r| r.after).is_some_and(|t| t < 1.0), "{range:?}");
    assert!(range.final_edges_above_tolerance.is_empty());
    // the second point mass follows the quadrotor's slot exactly (its law feeds forward the
    // quadrotor's actual acceleration and the offsets' derivatives)
    assert!(by_name("pm2").final_formation_error.unwrap() < 1e-9);
    assert!(by_name("pm1").final_formation_error.unwrap() < 1e-9);
}

#[test]
fn a_leader_that_does_not_publish_what_the_quadrotor_subscribes_is_explained_in_terms_of_contracts() {
    // uav1 follows a unicycle instead, which publishes `kinematic_velocity`, not `velocity`
    let text = std::fs::read_to_string(std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("mixed.ron"))
        .unwrap()
        .replace(
            r#"(name: "pm1", template: "point_mass", initial: (position: (-1.0, 1.0, 9.0)),"#,
            r#"(name: "pm1", plant: {"Unicycle": (hand_offset: 0.4, altitude: 9.0)}, sensors: [{"Attitude": ()}],
         protocol: {"HandPointConsensus": (alpha: 1.0, neighbor_velocity: Velocity)}, initial: (position: (-1.0, 1.0, 9.0)),"#,
        );
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("mixed.ron");
    let err = parse_spec(text, &path).and_then(|l| Model::assemble(&l).map(|_| ())).expect_err("rejected");
    let message = err.to_string();
    assert!(
        message.contains("agents `uav1`.observer (RangeObserver)") || message.contains("templates `quadrotor`."),
        "{message}"
    );
    assert!(
        message.contains("but agent `pm1` does not publish it (it publishes `euler`, `kinematic_velocity`)"),
        "{message}"
    );
    assert!(message.contains("known plugins that publish it: `PointMass` (plant)"), "{message}");
}
