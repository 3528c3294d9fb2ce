//! `cohort check SPEC`: validate a spec without running it, and show the network it assembles.

use std::fmt::Write as _;
use std::path::PathBuf;

use clap::Args;
use cohort::build::Part;
use cohort::prelude::*;
use cohort::spec::Origin;

use super::report::Failure;

/// The arguments of `cohort check`.
#[derive(Args)]
pub struct CheckArgs {
    /// The spec file (RON).
    pub spec: PathBuf,
}

/// Assembles the spec and prints the network; a spec error exits with code 2, as `run` does.
pub fn check(args: CheckArgs) -> Result<(), Failure> {
    let loaded = load_spec(&args.spec)?;
    let net = Network::assemble(&loaded)?;
    super::say(describe(&loaded, &net));
    Ok(())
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

/// The network, in words.
pub fn describe(loaded: &LoadedSpec, net: &Network) -> String {
    let mut out = String::new();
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
    for (k, (path, _)) in loaded.included.iter().enumerate() {
        let defined: Vec<&str> =
            loaded.origin.iter().filter(|(_, o)| **o == Origin::Included(k)).map(|(key, _)| key.as_str()).collect();
        let _ = writeln!(out, "  includes {}: {}", path.display(), defined.join(", "));
    }
    let _ = writeln!(out, "\nagents");
    for i in 0..n {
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
        let leader: Vec<String> = edges
            .iter()
            .filter(|e| e.receiver == i && e.from_reference)
            .map(|e| net.node_name(e.sender).to_string())
            .collect();
        if !leader.is_empty() {
            let _ = writeln!(out, "  {:<10} follows the reference `{}`", "", leader.join("`, `"));
        }
    }
    let schedule = net.schedule();
    let _ = writeln!(out, "\ngraph schedule: {} graph(s)", schedule.graphs().len());
    if schedule.possible_edges().is_some() {
        let _ = writeln!(
            out,
            "  state-dependent: the graph forms during the run among {} possible edges; the summary reports intervals without a spanning tree",
            edges.iter().filter(|e| !e.from_reference).count()
        );
    } else {
        let mut starts = vec![0.0];
        starts.extend(schedule.switches_until(t.duration));
        starts.retain(|s| *s < t.duration);
        let shown = starts.len().min(12);
        for (k, start) in starts.iter().take(shown).enumerate() {
            let end = starts.get(k + 1).copied().unwrap_or(t.duration);
            let g = schedule.graph_at(*start);
            let _ = writeln!(out, "  [{}, {}) s: {}", seconds(*start), seconds(end), net.topologies()[g].name());
        }
        if starts.len() > shown {
            let _ = writeln!(out, "  ... and {} more intervals", starts.len() - shown);
        }
    }
    for (g, topo) in schedule.graphs().iter().zip(net.topologies()) {
        let list: Vec<String> = g
            .edges()
            .iter()
            .map(|&(j, i, w)| {
                let weight = if w == 1.0 { String::new() } else { format!(" ({w})") };
                format!("{}←{}{weight}", net.agent_names()[i], net.agent_names()[j])
            })
            .collect();
        let _ = writeln!(out, "  {}: {}", g.name(), if list.is_empty() { "no edge".into() } else { list.join(", ") });
        let order: Vec<&str> = topo.order().iter().map(|&k| net.agent_names()[k as usize].as_str()).collect();
        let tree = if topo.unreachable().is_empty() {
            "a spanning tree from the leaders".to_string()
        } else {
            let missing: Vec<&str> = topo.unreachable().iter().map(|&k| net.agent_names()[k].as_str()).collect();
            format!("NO spanning tree (unreachable: {})", missing.join(", "))
        };
        let cycle = if topo.has_cycle() { "; has a cycle (some messages arrive one step late)" } else { "" };
        let _ = writeln!(out, "    {tree}; evaluated {}{cycle}", order.join(" → "));
    }
    let layouts = net.layouts();
    let _ = writeln!(out, "\nsignals (numbers per buffer)");
    for (name, bus) in [("message", &layouts.message), ("agent", &layouts.agent), ("edge", &layouts.edge)] {
        let names: Vec<&str> = bus.entries().iter().map(|e| e.name.as_str()).collect();
        let _ = writeln!(out, "  {name} bus, {}: {}", bus.stride(), names.join(", "));
    }
    out
}
