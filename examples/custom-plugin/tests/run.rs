//! The example spec, run in memory, against what the theory says of it.
//!
//! On a fixed graph the hand-point law (H1) makes each unicycle's formation error δ_i (the error
//! to the slot its neighbours define) obey δ̇_i = −α δ_i exactly, whatever its neighbours do, so
//! |δ_i(t)| = e^{−α t} |δ_i(0)| (H2); along a chain of unicycles with one α behind a reference,
//! the errors to the slots add up: E_k(t) = e^{−α t} Σ_{i on the chain to k} δ_i(0). The
//! quadrotors must still meet the paper's claim (every formation error below 1 cm after 10 s).

use std::sync::OnceLock;

use cohort::prelude::*;
use nalgebra::Vector3;

// Link the plugins the specs name.
use cohort_example_unicycle as _;
use cohort_plugins as _;

/// The formation errors and positions of every agent at every sample.
#[derive(Default)]
struct Trace {
    names: Vec<String>,
    t: Vec<f64>,
    /// `[agent][sample]`: ξ_i − ξ_id, m.
    error: Vec<Vec<Vector3<f64>>>,
    /// `[agent][sample]`: ξ_i, m.
    position: Vec<Vec<Vector3<f64>>>,
}

impl Trace {
    fn agent(&self, name: &str) -> usize {
        self.names.iter().position(|n| n == name).unwrap_or_else(|| panic!("no agent {name}"))
    }
}

impl Recorder for Trace {
    fn start(&mut self, net: &RunView<'_>) -> Result<(), cohort::error::RecordError> {
        self.names = net.agent_names().to_vec();
        self.error = vec![Vec::new(); self.names.len()];
        self.position = vec![Vec::new(); self.names.len()];
        Ok(())
    }

    fn sample(&mut self, t: f64, net: &RunView<'_>) -> Result<(), cohort::error::RecordError> {
        self.t.push(t);
        for i in 0..self.names.len() {
            let error = net.formation_error(i, t).ok_or_else(|| {
                cohort::error::RecordError::Other(format!("{} has no neighbour at {t} s", self.names[i]))
            })?;
            self.error[i].push(error);
            self.position[i].push(net.body(i).position);
        }
        Ok(())
    }
}

fn run(loaded: &LoadedSpec) -> Trace {
    let network = Model::assemble(loaded).unwrap_or_else(|e| panic!("the spec assembles: {e}"));
    let mut sim = Simulation::new(network, loaded.spec.time.clone());
    let mut trace = Trace::default();
    sim.run(&mut [&mut trace], |_| {}).unwrap_or_else(|e| panic!("the run completes: {e}"));
    let duration = loaded.spec.time.duration;
    assert!(trace.t.last().is_some_and(|t| (t - duration).abs() < 1e-9), "the run reached {duration} s");
    trace
}

/// The larger of two numbers, NaN if either is (`f64::max` drops a NaN, so that a fold with it
/// over a trace gone NaN would pass any upper bound).
fn nan_max(a: f64, b: f64) -> f64 {
    if a.is_nan() || b.is_nan() { f64::NAN } else { a.max(b) }
}

fn spec_path() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("spec.ron")
}

fn spec_text() -> String {
    std::fs::read_to_string(spec_path()).expect("the example spec is readable")
}

/// The example spec, loaded, and its run (once for all the tests of this file).
fn example() -> &'static (LoadedSpec, Trace) {
    static RUN: OnceLock<(LoadedSpec, Trace)> = OnceLock::new();
    RUN.get_or_init(|| {
        let loaded = load_spec(spec_path()).unwrap_or_else(|e| panic!("the example spec loads: {e}"));
        let trace = run(&loaded);
        (loaded, trace)
    })
}

/// The α of the `HandPointConsensus` agent `name` runs, read back from the spec (the agent's own
/// protocol, else its template's).
fn alpha_of(loaded: &LoadedSpec, name: &str) -> f64 {
    let agent = loaded.spec.agents.iter().find(|a| a.name == name).expect("the agent is in the spec");
    let template = agent.template.as_ref().and_then(|t| loaded.spec.templates.get(t));
    let protocol = agent.protocol.as_ref().or(template.and_then(|t| t.protocol.as_ref())).expect("a protocol");
    let json = serde_json::to_value(protocol).expect("a protocol spec serialises");
    json["HandPointConsensus"]["alpha"].as_f64().unwrap_or_else(|| panic!("{name} runs HandPointConsensus: {json}"))
}

/// The unicycles of the example.
const UNICYCLES: [&str; 3] = ["ugv1", "ugv2", "ugv3"];

/// The largest |  |δ_i(t)| − e^{−α t} |δ_i(0)|  | over the run, relative to |δ_i(0)|.
fn worst_deviation_from_h2(trace: &Trace, i: usize, alpha: f64) -> f64 {
    let horizontal = |k: usize| trace.error[i][k].xy().norm();
    let initial = horizontal(0);
    (0..trace.t.len())
        .map(|k| (horizontal(k) - (-alpha * trace.t[k]).exp() * initial).abs() / initial)
        .fold(0.0, nan_max)
}

/// What rounding leaves of a position of a few metres after 20,000 steps, m.
const ROUNDING: f64 = 1e-12;

#[test]
fn every_unicycles_error_decays_as_exp_minus_alpha_t() {
    let (loaded, trace) = example();
    for name in UNICYCLES {
        let i = trace.agent(name);
        let alpha = alpha_of(loaded, name);
        let initial = trace.error[i][0].xy().norm();
        assert!(initial > 2.0, "{name} starts {initial} m from its slot: the test needs a visible decay");
        // (H2) at every sample, to RK4's accuracy with 1 ms steps
        let worst = worst_deviation_from_h2(trace, i, alpha);
        assert!(worst < 1e-10, "{name}: |δ(t)| deviates from e^(-αt)|δ(0)| by {worst:e} of |δ(0)|");
        // at the end, e^(-αT)|δ(0)| ≈ 2e-9 |δ(0)|, down to rounding
        let end = trace.t.len() - 1;
        let bound = (-alpha * trace.t[end]).exp() * initial + ROUNDING;
        let last = trace.error[i][end].xy().norm();
        assert!(last <= bound, "{name} ends {last:e} m from its slot, more than {bound:e} m");
    }
}

#[test]
fn every_unicycle_enters_one_centimetre_when_the_theory_says() {
    let (loaded, trace) = example();
    let period = loaded.spec.time.sample_period;
    for name in UNICYCLES {
        let i = trace.agent(name);
        let alpha = alpha_of(loaded, name);
        let initial = trace.error[i][0].xy().norm();
        // |δ(t)| = 0.01 m at t* = ln(|δ(0)| / 0.01) / α
        let predicted = (initial / 0.01).ln() / alpha;
        let last_outside =
            (0..trace.t.len()).rev().find(|&k| trace.error[i][k].xy().norm() >= 0.01).expect("outside at t = 0");
        let entered = trace.t[last_outside + 1];
        assert!(
            entered >= predicted && entered - predicted <= period,
            "{name}: within 1 cm after {entered} s, predicted {predicted} s"
        );
    }
}

#[test]
fn the_unicycles_stay_on_the_ground() {
    let (_loaded, trace) = example();
    for name in UNICYCLES {
        let i = trace.agent(name);
        assert!(trace.position[i].iter().all(|p| p.z == 0.0), "{name} left z = 0");
    }
}

#[test]
fn the_quadrotors_still_meet_the_papers_claim() {
    let (_loaded, trace) = example();
    let from = trace.t.iter().position(|&t| t >= 10.0).expect("the run lasts 10 s");
    for name in ["uav1", "uav2", "uav3", "uav4"] {
        let i = trace.agent(name);
        let worst = trace.error[i][from..].iter().map(|e| e.norm()).fold(0.0, nan_max);
        assert!(worst < 0.01, "{name}: formation error up to {worst} m after 10 s");
    }
}

/// Two unicycles behind a reference circle on the ground: `lead` follows the circle, `follower`
/// follows `lead` (reading its `kinematic_velocity`).
fn chain_text(neighbor_velocity: &str) -> String {
    format!(
        r#"(
    time: (step: 0.001, duration: 8.0, sample_period: 0.01),
    world: (gravity: (0.0, 0.0, -9.81)),
    templates: {{
        "unicycle": (
            plant: {{"Unicycle": (hand_offset: 0.3)}},
            sensors: [{{"Attitude": ()}}],
            edge_sensors: [{{"RelativePosition": ()}}],
            protocol: {{"HandPointConsensus": (alpha: 1.5, neighbor_velocity: {neighbor_velocity})}},
        ),
    }},
    references: {{"ring": {{"Circle": (center: (0.0, 0.0, 0.0), radius: 2.0, angular_rate: 0.5)}}}},
    agents: [
        (name: "lead", template: "unicycle", initial: (position: (3.0, 1.0, 0.0), euler: (0.0, 0.0, 2.0)),
         reference: (name: "ring", sensors: [{{"RelativePosition": ()}}])),
        (name: "follower", template: "unicycle", initial: (position: (-2.0, -1.0, 0.0), euler: (0.0, 0.0, -1.0))),
    ],
    formation: {{"Offsets": (offsets: {{"lead": (0.0, 0.0, 0.0), "follower": (-1.0, 0.0, 0.0)}})}},
    topology: (schedule: {{"Fixed": (graph: (name: "chain", receives: {{"follower": ["lead"]}}))}}),
)"#
    )
}

#[test]
fn along_a_chain_the_errors_to_the_slots_add_up() {
    let loaded = parse_spec(chain_text("KinematicVelocity"), "chain.ron").unwrap_or_else(|e| panic!("{e}"));
    let trace = run(&loaded);
    let alpha = 1.5;
    let (lead, follower) = (trace.agent("lead"), trace.agent("follower"));
    // the slots: ring(t) + p_i, ring(t) = 2 (cos t/2, sin t/2, 0)
    let slot = |k: usize, offset: Vector3<f64>| {
        let t = trace.t[k];
        Vector3::new(2.0 * (0.5 * t).cos(), 2.0 * (0.5 * t).sin(), 0.0) + offset
    };
    let sum0 = trace.error[lead][0] + trace.error[follower][0];
    assert!(sum0.norm() > 3.0, "the follower starts {} m from its slot", sum0.norm());
    for k in 0..trace.t.len() {
        let decay = (-alpha * trace.t[k]).exp();
        // the leader's error is to the reference's slot; the follower's adds the leader's
        let lead_error = trace.position[lead][k] - slot(k, Vector3::zeros());
        let follower_error = trace.position[follower][k] - slot(k, Vector3::new(-1.0, 0.0, 0.0));
        let lead_off = (lead_error - decay * trace.error[lead][0]).norm();
        let follower_off = (follower_error - decay * sum0).norm();
        assert!(
            lead_off < 1e-10 * trace.error[lead][0].norm() + ROUNDING,
            "lead at {} s: {lead_off:e} m off",
            trace.t[k]
        );
        assert!(follower_off < 1e-10 * sum0.norm() + ROUNDING, "follower at {} s: {follower_off:e} m off", trace.t[k]);
    }
}

#[test]
fn a_unicycle_reading_velocity_from_a_unicycle_is_rejected_with_the_missing_signal() {
    let loaded = parse_spec(chain_text("Velocity"), "chain.ron").unwrap_or_else(|e| panic!("{e}"));
    let err = Model::assemble(&loaded).err().expect("lead publishes no `velocity`").to_string();
    assert!(err.contains("velocity") && err.contains("lead"), "{err}");
}

#[test]
fn a_negative_gain_is_rejected_with_its_field() {
    let text =
        spec_text().replace("alpha: 1.0, neighbor_velocity: Velocity", "alpha: -1.0, neighbor_velocity: Velocity");
    let loaded = parse_spec(text, "spec.ron").unwrap_or_else(|e| panic!("{e}"));
    let err = Model::assemble(&loaded).err().expect("α < 0 is rejected").to_string();
    assert!(err.contains("HandPointConsensus") && err.contains("alpha") && err.contains("-1"), "{err}");
}
