//! Shared helpers of the integration tests: load the paper spec (or a variant of it), run it in
//! memory, and keep the time histories a test asserts on.
#![allow(dead_code)]

pub mod reference;
pub mod toys;

use std::path::PathBuf;

use cohort::prelude::*;
use cohort::signal::SignalEntry;
use nalgebra::Vector3;

// Link the paper's plugins.
use cohort_plugins as _;

/// The repository's root.
pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The text of the paper's spec.
pub fn paper_text() -> String {
    std::fs::read_to_string(root().join("specs/paper_section5.ron")).expect("the paper spec is readable")
}

/// The paper's spec with each `(from, to)` replaced everywhere; every `from` must occur.
pub fn paper_variant(replacements: &[(&str, &str)]) -> String {
    replaced("the paper spec", paper_text(), replacements)
}

/// The paper's spec with `CommandOffset` around the quadrotors' law and an `External` input
/// `command_offset` (zero at t = 0) for it to add.
pub fn paper_with_command_offsets() -> String {
    paper_variant(&[
        (
            r#"protocol: {"SlotineLiFormation": (alpha_1: 2.0, k_1: 3.0, alpha_2: 3.0, k_2: 3.0)},"#,
            r#"protocol: {"CommandOffset": (protocol: {"SlotineLiFormation": (alpha_1: 2.0, k_1: 3.0, alpha_2: 3.0, k_2: 3.0)})},"#,
        ),
        (
            r#"sensors: [{"Attitude": ()}, {"AngularRate": ()}, {"BodyVelocity": ()}],
            edge_sensors: [{"Bearing": ()}],
            // (19)"#,
            r#"sensors: [{"Attitude": ()}, {"AngularRate": ()}, {"BodyVelocity": ()}, {"External": (signal: "command_offset", initial: [0.0, 0.0, 0.0])}],
            edge_sensors: [{"Bearing": ()}],
            // (19)"#,
        ),
    ])
}

/// Issue 27's team as `specs/waypoints_spline.ron` writes it (three quadrotors, two AUVs and a
/// hull with thrust along body y, on a route of waypoints, under range-limited graphs), its
/// include made absolute so that the text may be written anywhere, with each `(from, to)`
/// replaced everywhere; every `from` must occur.
pub fn user_team_variant(replacements: &[(&str, &str)]) -> String {
    let text = std::fs::read_to_string(root().join("specs/waypoints_spline.ron")).expect("the team's spec is readable");
    let parts = format!(r#"include: ["{}"]"#, root().join("specs/parts/paper_vehicles.ron").display());
    let text = replaced("specs/waypoints_spline.ron", text, &[(r#"include: ["parts/paper_vehicles.ron"]"#, &parts)]);
    replaced("specs/waypoints_spline.ron", text, replacements)
}

fn replaced(what: &str, mut text: String, replacements: &[(&str, &str)]) -> String {
    for (from, to) in replacements {
        assert!(text.contains(from), "{what} has no `{from}`");
        text = text.replace(from, to);
    }
    text
}

/// The larger of two numbers, NaN if either is: `f64::max` returns the other number when one is
/// NaN, so a fold with it over a trace that went NaN would pass any upper bound.
pub fn nan_max(a: f64, b: f64) -> f64 {
    if a.is_nan() || b.is_nan() { f64::NAN } else { a.max(b) }
}

/// The largest of some numbers, NaN if any is; panics on none (a bound over nothing proves
/// nothing).
pub fn max_of(values: impl IntoIterator<Item = f64>) -> f64 {
    let mut values = values.into_iter();
    let first = values.next().expect("a maximum over at least one number");
    values.fold(first, nan_max)
}

/// Parses spec text.
pub fn parse(text: &str) -> LoadedSpec {
    parse_spec(text.to_string(), "test.ron").unwrap_or_else(|e| panic!("the spec parses: {e}"))
}

/// One edge with an observer, over time.
#[derive(Debug, Default)]
pub struct EdgeTrace {
    pub receiver: String,
    pub sender: String,
    pub active: Vec<bool>,
    pub range: Vec<f64>,
    pub estimate: Vec<f64>,
}

impl EdgeTrace {
    pub fn error(&self, k: usize) -> f64 {
        (self.estimate[k] - self.range[k]).abs()
    }
}

/// One agent over time.
#[derive(Debug, Default)]
pub struct AgentTrace {
    pub name: String,
    pub position: Vec<Vector3<f64>>,
    pub euler: Vec<Vector3<f64>>,
    pub formation_error: Vec<f64>,
    pub desired: Vec<Vector3<f64>>,
    pub desired_rate: Vec<Vector3<f64>>,
}

/// What a run recorded at its samples, and right after its switches.
#[derive(Debug, Default)]
pub struct Trace {
    pub t: Vec<f64>,
    pub graph: Vec<usize>,
    pub agents: Vec<AgentTrace>,
    pub edges: Vec<EdgeTrace>,
    /// (t, largest active-edge range error) right after each switch.
    pub after_switch: Vec<(f64, f64)>,
    edge_ids: Vec<usize>,
    estimate: Option<SignalEntry>,
    desired: Option<SignalEntry>,
    desired_rate: Option<SignalEntry>,
}

impl Trace {
    pub fn agent(&self, name: &str) -> &AgentTrace {
        self.agents.iter().find(|a| a.name == name).unwrap_or_else(|| panic!("no agent {name}"))
    }

    /// The index of the sample at time t.
    pub fn at(&self, t: f64) -> usize {
        self.t.iter().position(|s| (s - t).abs() < 1e-9).unwrap_or_else(|| panic!("no sample at {t}"))
    }

    /// The largest range error over the edges active at sample k: NaN if any of them is NaN,
    /// and a panic if no observed edge is active there.
    pub fn max_active_range_error(&self, k: usize) -> f64 {
        let active: Vec<f64> = self.edges.iter().filter(|e| e.active[k]).map(|e| e.error(k)).collect();
        assert!(!active.is_empty(), "no observed edge is active at t = {}", self.t[k]);
        max_of(active)
    }

    /// The largest formation error over the agents at sample k: NaN if any agent's is NaN (an
    /// agent without a neighbour has none), and a panic if there are no agents.
    pub fn max_formation_error(&self, k: usize) -> f64 {
        max_of(self.agents.iter().map(|a| a.formation_error[k]))
    }

    /// Asserts that the run sampled from t = 0 up to `duration` (it did not stop early) and that
    /// every recorded position, attitude, range and range estimate is a finite number.
    pub fn assert_complete(&self, duration: f64) {
        assert_eq!(self.t.first(), Some(&0.0), "the run sampled t = 0");
        let last = *self.t.last().expect("samples");
        assert!((last - duration).abs() < 1e-9, "the run stopped at {last} s, not at {duration} s");
        for a in &self.agents {
            assert_eq!(a.position.len(), self.t.len(), "{}: a position at every sample", a.name);
            let bad = a.position.iter().chain(&a.euler).position(|v| !v.iter().all(|c| c.is_finite()));
            assert!(bad.is_none(), "{}: a position or attitude is not finite", a.name);
        }
        for e in &self.edges {
            assert_eq!(e.range.len(), self.t.len(), "{}←{}: a range at every sample", e.receiver, e.sender);
            let bad = e.range.iter().chain(&e.estimate).find(|v| !v.is_finite());
            assert!(bad.is_none(), "{}←{}: a range or estimate is {bad:?}", e.receiver, e.sender);
        }
    }
}

impl Recorder for Trace {
    fn start(&mut self, net: &RunView<'_>) -> Result<(), cohort::error::RecordError> {
        self.agents = net.agent_names().iter().map(|n| AgentTrace { name: n.clone(), ..Default::default() }).collect();
        self.estimate = net.layouts().edge.find("range_estimate").cloned();
        self.desired = net.layouts().agent.find("desired_attitude").cloned();
        self.desired_rate = net.layouts().agent.find("desired_attitude_rate").cloned();
        for (k, e) in net.edges().iter().enumerate() {
            if e.has_observer && !e.from_reference {
                self.edge_ids.push(k);
                self.edges.push(EdgeTrace {
                    receiver: net.node_name(e.receiver).to_string(),
                    sender: net.node_name(e.sender).to_string(),
                    ..Default::default()
                });
            }
        }
        Ok(())
    }

    fn switched(&mut self, t: f64, net: &RunView<'_>) -> Result<(), cohort::error::RecordError> {
        let estimate = self.estimate.as_ref().map(|e| e.offset).unwrap_or(0);
        let worst = self
            .edge_ids
            .iter()
            .filter(|&&e| net.edge_active(e))
            .map(|&e| (net.edge_bus(e)[estimate] - net.edge_range(e)).abs())
            .fold(0.0, nan_max);
        self.after_switch.push((t, worst));
        Ok(())
    }

    fn sample(&mut self, t: f64, net: &RunView<'_>) -> Result<(), cohort::error::RecordError> {
        self.t.push(t);
        self.graph.push(net.active_graph());
        for (i, a) in self.agents.iter_mut().enumerate() {
            let b = net.body(i);
            a.position.push(b.position);
            a.euler.push(b.euler);
            a.formation_error.push(net.formation_error(i, t).map(|e| e.norm()).unwrap_or(f64::NAN));
            let bus = net.agent_bus(i);
            let read = |e: &SignalEntry| Vector3::new(bus[e.offset], bus[e.offset + 1], bus[e.offset + 2]);
            if let (Some(d), Some(r)) = (&self.desired, &self.desired_rate) {
                a.desired.push(read(d));
                a.desired_rate.push(read(r));
            }
        }
        let estimate = self.estimate.as_ref().map(|e| e.offset);
        for (trace, &e) in self.edges.iter_mut().zip(&self.edge_ids) {
            trace.active.push(net.edge_active(e));
            trace.range.push(net.edge_range(e));
            trace.estimate.push(estimate.map(|o| net.edge_bus(e)[o]).unwrap_or(f64::NAN));
        }
        Ok(())
    }
}

/// Assembles and runs a spec, keeping its trace.
pub fn run(loaded: &LoadedSpec) -> Trace {
    let network = Model::assemble(loaded).unwrap_or_else(|e| panic!("the spec assembles: {e}"));
    let mut sim = Simulation::new(network, loaded.spec.time.clone());
    let mut trace = Trace::default();
    sim.run(&mut [&mut trace], |_| {}).unwrap_or_else(|e| panic!("the run completes: {e}"));
    trace.assert_complete(loaded.spec.time.duration);
    trace
}

/// Runs spec text.
pub fn run_text(text: &str) -> Trace {
    run(&parse(text))
}

/// A spec of `n` paper quadrotors on a square grid 3 m apart, the first one following the
/// paper's circle, agent k receiving from agent (k − 1)/2 (a binary tree), for `duration` s at
/// `step`.
pub fn swarm_text(n: usize, step: f64, duration: f64) -> String {
    let text = paper_text();
    let start = text.find("    templates: {").expect("the paper spec has templates");
    let end = text.find("        // AUV:").expect("the quadrotor template comes first");
    let quadrotor = &text[start..end];
    let side = (n as f64).sqrt().ceil() as usize;
    let slot = |k: usize| (3.0 * (k % side) as f64, -3.0 * (k / side) as f64);
    let mut agents = String::new();
    let mut offsets = String::new();
    let mut receives = String::new();
    for k in 0..n {
        let (x, y) = slot(k);
        let reference =
            if k == 0 { ", reference: (name: \"circle\", sensors: [{\"RelativePosition\": ()}])" } else { "" };
        agents.push_str(&format!(
            "(name: \"q{k}\", template: \"quadrotor\", initial: (position: ({:?}, {:?}, 7.0)){reference}),\n",
            x + 1.0 + 0.3 * ((k * 7) % 5) as f64,
            y + 0.2 * ((k * 3) % 4) as f64
        ));
        offsets.push_str(&format!("\"q{k}\": ({x:?}, {y:?}, 0.0), "));
        if k > 0 {
            receives.push_str(&format!("\"q{k}\": [\"q{}\"], ", (k - 1) / 2));
        }
    }
    format!(
        "(name: \"swarm{n}\", time: (step: {step:?}, duration: {duration:?}, sample_period: {step:?}),\n\
         world: (gravity: (0.0, 0.0, -9.81)),\n{quadrotor}    }},\n\
         references: {{\"circle\": {{\"Circle\": (center: (0.0, 0.0, 10.0), radius: 1.0, angular_rate: 1.0, euler: (0.0, 0.0, 1.0))}}}},\n\
         agents: [{agents}],\n formation: {{\"Offsets\": (offsets: {{{offsets}}})}},\n\
         topology: (schedule: {{\"Fixed\": (graph: (name: \"tree\", receives: {{{receives}}}))}}))"
    )
}

/// The steady errors of a run: (largest active range error, RMS over the samples from `from` s
/// on, NaN for a network without range observers; largest formation error there), or, when the
/// run stopped early (a vehicle's pitch reached ±90°, say), `Err((the time it reached, why))`.
/// Callers must say which they expect: a stopped run is not a large error.
pub fn steady_errors(text: &str, from: f64) -> Result<(f64, f64), (f64, String)> {
    let loaded = parse(text);
    let network = Model::assemble(&loaded).unwrap_or_else(|e| panic!("the spec assembles: {e}"));
    let mut sim = Simulation::new(network, loaded.spec.time.clone());
    let mut trace = Trace::default();
    if let Err(e) = sim.run(&mut [&mut trace], |_| {}) {
        println!("  stopped: {e}");
        return Err((sim.last_run().t_final, e.to_string()));
    }
    trace.assert_complete(loaded.spec.time.duration);
    let from = trace.at(from);
    let n = (trace.t.len() - from) as f64;
    let rms = if trace.edges.is_empty() {
        f64::NAN
    } else {
        ((from..trace.t.len()).map(|k| trace.max_active_range_error(k).powi(2)).sum::<f64>() / n).sqrt()
    };
    let formation = max_of((from..trace.t.len()).map(|k| trace.max_formation_error(k)));
    Ok((rms, formation))
}

/// Every edge between agents that carries an observer, as (edge index, receiver, sender): what a
/// recorder that compares estimates with the truth goes through.
pub fn observed_agent_edges(net: &RunView<'_>) -> Vec<(usize, usize, usize)> {
    let edges = net.edges();
    let observed = edges.iter().enumerate().filter(|(_, e)| e.has_observer && !e.from_reference);
    observed.map(|(k, e)| (k, e.receiver, e.sender)).collect()
}
