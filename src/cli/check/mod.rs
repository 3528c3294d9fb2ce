//! `cohort check SPEC`: validate a spec without running it, show the network it assembles, the
//! graph and the formation errors a run starts from, and warn where the run will ask a vehicle
//! for what it cannot give.

mod graphs;
mod warnings;

use std::fmt::Write as _;
use std::path::PathBuf;

use clap::Args;
use cohort::budget::{Limits, RunEstimate};
use cohort::build::Part;
use cohort::preflight::DemandWarning;
use cohort::prelude::*;
use cohort::spec::Origin;

use super::report::Failure;

/// The arguments of `cohort check`.
#[derive(Args)]
pub struct CheckArgs {
    /// The spec file (RON).
    pub spec: PathBuf,
    /// Accept a run larger than cohort's limits (as `run --no-limits` would).
    #[arg(long)]
    pub no_limits: bool,
}

/// Assembles the spec and prints the network; a spec error exits with code 2, as `run` does,
/// and so does a run that `run` would refuse as too large.
pub fn check(args: CheckArgs) -> Result<(), Failure> {
    let loaded = load_spec(&args.spec)?;
    let net = Model::assemble(&loaded)?;
    let estimate = RunEstimate::new(&loaded.spec, &net, cfg!(feature = "rerun"));
    let limits = if args.no_limits { Limits::none() } else { Limits::default() };
    limits.check(&estimate, &loaded)?;
    let t = &loaded.spec.time;
    let found = warnings::warnings(&net, t.duration, t.sample_period);
    // x(0) and the graph at t = 0, as `run` starts them
    let sim = Simulation::new(net, t.clone());
    super::say(describe(&loaded, &sim, &estimate, &found));
    Ok(())
}

/// Agent i's formation slot p_i and its formation error at t = 0 (over its neighbours in the
/// graph the run starts on), when the formation is three-dimensional.
fn formation_line(sim: &Simulation, i: usize) -> Option<String> {
    let net = sim.model();
    if net.formation_dim() != 3 {
        return None;
    }
    let p = net.formation_offset(i, 0.0);
    let error = match sim.view().formation_error(i, 0.0) {
        Some(e) => format!("formation error {:.3} m at t = 0", e.norm()),
        None => "no neighbour at t = 0".to_string(),
    };
    Some(format!("slot ({}, {}, {}) m, {error}", short(p.x), short(p.y), short(p.z)))
}

/// A number to the millimetre, without trailing zeros.
fn short(x: f64) -> String {
    let s = format!("{x:.3}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" { "0".to_string() } else { s.to_string() }
}

fn part_label(part: Part) -> String {
    match part {
        Part::Sensor(_) => "sensor".into(),
        Part::EdgeSensor(_) => "edge sensor".into(),
        Part::ReferenceSensor(_) => "reference sensor".into(),
        other => other.to_string(),
    }
}

/// A time to the millisecond, without trailing zeros (`5`, `3.315`).
fn seconds(t: f64) -> String {
    let s = format!("{t:.3}");
    s.trim_end_matches('0').trim_end_matches('.').to_string()
}

/// How many agents, intervals and edges of a graph `check` lists before it counts the rest.
const SHOWN: usize = 12;

/// ", ... and K more {what}" when a list of `len` shows only its first `shown`.
fn more(len: usize, shown: usize, what: &str) -> String {
    if len > shown { format!(", ... and {} more {what}", len - shown) } else { String::new() }
}

/// The network, in words.
pub fn describe(loaded: &LoadedSpec, sim: &Simulation, estimate: &RunEstimate, warnings: &[DemandWarning]) -> String {
    let mut out = String::new();
    let net = sim.model();
    let n = net.agent_count();
    let edges = net.edges();
    let observed = edges.iter().filter(|e| e.has_observer).count();
    let t = &loaded.spec.time;
    let _ = writeln!(out, "{}: a valid spec", loaded.file.display());
    let _ = writeln!(
        out,
        "  {n} agent{}, {} reference{}, {} edges ({observed} with an observer), a state of {} numbers",
        if n == 1 { "" } else { "s" },
        net.reference_names().len(),
        if net.reference_names().len() == 1 { "" } else { "s" },
        edges.len(),
        net.state_dim()
    );
    let _ = writeln!(
        out,
        "  {} s at a step of {} s ({} steps), sampled every {} s",
        t.duration,
        t.step,
        (t.duration / t.step).ceil(),
        t.sample_period
    );
    let _ = writeln!(out, "  estimate: {}", estimate.describe());
    if net.leaders().is_empty() {
        let _ = writeln!(
            out,
            "  no agent follows a reference: a leaderless formation, which forms around wherever the agents' consensus goes (each formation error is measured from the agent's neighbours)"
        );
    }
    for (k, (path, _)) in loaded.included.iter().enumerate() {
        let defined: Vec<&str> =
            loaded.origin.iter().filter(|(_, o)| **o == Origin::Included(k)).map(|(key, _)| key.as_str()).collect();
        let _ = writeln!(out, "  includes {}: {}", path.display(), defined.join(", "));
    }
    // One pass over the edges for every agent's references: the description stays linear in
    // the network's size, and lists at most SHOWN agents, intervals and edges of each kind.
    let mut followed: Vec<Vec<&str>> = vec![Vec::new(); n];
    for e in edges.iter().filter(|e| e.from_reference) {
        followed[e.receiver].push(net.node_name(e.sender));
    }
    let _ = writeln!(out, "\nagents");
    for (i, references) in followed.iter().enumerate().take(SHOWN) {
        let states: Vec<String> =
            net.agent_state_layout(i).iter().filter(|(_, d)| *d > 0).map(|(p, d)| format!("{p} {d}")).collect();
        let name = &net.agent_names()[i];
        let group = match loaded.origin.get(&format!("agents/{name}")) {
            Some(Origin::Group(prefix)) => format!(" (group `{prefix}`)"),
            _ => String::new(),
        };
        let _ = writeln!(out, "  {name:<10} state: {}{group}", states.join(", "));
        let mut named: Vec<(Part, &str)> = net.part_names(i).to_vec();
        named.sort_by_key(|(p, _)| (p.stage(), *p));
        let parts: Vec<String> = named.iter().map(|(part, name)| format!("{} {name}", part_label(*part))).collect();
        let _ = writeln!(out, "  {:<10} parts: {}", "", parts.join(", "));
        if !references.is_empty() {
            let _ = writeln!(out, "  {:<10} follows the reference `{}`", "", references.join("`, `"));
        }
        if let Some(line) = formation_line(sim, i) {
            let _ = writeln!(out, "  {:<10} {line}", "");
        }
    }
    if n > SHOWN {
        let following = followed.iter().filter(|l| !l.is_empty()).count();
        let _ = writeln!(out, "  ... and {} more agents ({following} of all {n} follow a reference)", n - SHOWN);
    }
    graphs::describe_schedule(&mut out, sim, estimate, t.duration);
    warnings::describe_warnings(&mut out, net, warnings, t.duration);
    let layouts = net.layouts();
    let _ = writeln!(out, "\nsignals (numbers per buffer)");
    for (name, bus) in [("message", &layouts.message), ("agent", &layouts.agent), ("edge", &layouts.edge)] {
        let names: Vec<&str> = bus.entries().iter().map(|e| e.name.as_str()).collect();
        let _ = writeln!(out, "  {name} bus, {}: {}", bus.stride(), names.join(", "));
    }
    out
}
