//! The graph schedule, in words: its intervals, its graphs, and the graph a run starts on.

use std::fmt::Write as _;

use cohort::budget::RunEstimate;
use cohort::model::Topology;
use cohort::prelude::*;

use super::{SHOWN, more, seconds};

/// The schedule: for a time-driven one its first intervals and its graphs; for a
/// state-dependent one what it may form. Then the graph the run starts on, which
/// `run` evaluates at t = 0 from the initial positions (for a state-dependent schedule the only
/// graph known before the run).
pub fn describe_schedule(out: &mut String, sim: &Simulation, estimate: &RunEstimate, duration: f64) {
    let net = sim.model();
    let n = net.agent_count();
    let edges = net.edges();
    let schedule = net.schedule();
    let slots: Vec<usize> = (0..n).map(|i| schedule.edge_slots(i)).collect();
    let most = slots.iter().copied().max().unwrap_or(0);
    let state_dependent = most > 0 || schedule.possible_edges().is_some();
    if state_dependent {
        let _ = writeln!(out, "\ngraph schedule: state-dependent");
        if most > 0 {
            let _ = writeln!(
                out,
                "  the graph forms during the run; each agent receives from at most {most} agents at a time, through {} edge slots in all, each with its observer; the summary reports intervals without a spanning tree",
                slots.iter().sum::<usize>()
            );
        } else {
            let _ = writeln!(
                out,
                "  the graph forms during the run among {} possible edges; the summary reports intervals without a spanning tree",
                edges.iter().filter(|e| !e.from_reference).count()
            );
        }
    } else {
        let _ = writeln!(out, "\ngraph schedule: {} graph(s)", schedule.graphs().len());
        // the first intervals only: a schedule may switch millions of times
        let mut starts = vec![0.0];
        while starts.len() <= SHOWN {
            match schedule.next_switch(*starts.last().unwrap_or(&0.0)) {
                Some(s) if s < duration => starts.push(s),
                _ => break,
            }
        }
        let shown = starts.len().min(SHOWN);
        for (k, start) in starts.iter().take(shown).enumerate() {
            let end = starts.get(k + 1).copied().unwrap_or(duration);
            let g = schedule.graph_at(*start);
            let _ = writeln!(out, "  [{}, {}) s: {}", seconds(*start), seconds(end), net.topologies()[g].name());
        }
        if starts.len() > shown {
            let at_least = if estimate.switches_capped { "more than " } else { "" };
            let _ = writeln!(out, "  ... {at_least}{} switches in all", estimate.switches);
        }
        for topo in net.topologies().iter().take(SHOWN) {
            describe_graph(out, net, topo, topo.name());
        }
        if schedule.graphs().len() > SHOWN {
            let _ = writeln!(out, "  ... and {} more graphs", schedule.graphs().len() - SHOWN);
        }
    }
    let view = sim.view();
    let first = view.active_topology();
    if state_dependent {
        let _ = writeln!(out, "  at t = 0, from the initial positions (later graphs depend on the run):");
        describe_graph(out, net, first, "");
    } else {
        let _ = writeln!(out, "  at t = 0: {}", first.name());
    }
}

/// One graph: its edges (receiver←sender, with a weight other than 1), whether a spanning tree
/// reaches every agent, and the order the agents are evaluated in.
fn describe_graph(out: &mut String, net: &Model, topo: &Topology, name: &str) {
    let names = net.agent_names();
    let edges = topo.signature();
    let list: Vec<String> = edges
        .iter()
        .take(2 * SHOWN)
        .map(|&(j, i, w)| {
            let weight = if w == 1.0 { String::new() } else { format!(" ({w})") };
            format!("{}←{}{weight}", names[i], names[j])
        })
        .collect();
    let more_edges = more(edges.len(), 2 * SHOWN, "edges");
    let list = if list.is_empty() { "no edge".to_string() } else { list.join(", ") };
    let label = if name.is_empty() { String::new() } else { format!("{name}: ") };
    let count = if name.is_empty() {
        format!("{} edge{}: ", edges.len(), if edges.len() == 1 { "" } else { "s" })
    } else {
        String::new()
    };
    let _ = writeln!(out, "  {label}{count}{list}{more_edges}");
    let order: Vec<&str> = topo.order().iter().take(SHOWN).map(|&k| names[k as usize].as_str()).collect();
    let order = format!("{}{}", order.join(" → "), more(topo.order().len(), SHOWN, "agents"));
    let tree = if topo.unreachable().is_empty() && net.leaders().is_empty() {
        format!("a spanning tree rooted at {}", topo.order().first().map_or("", |&k| names[k as usize].as_str()))
    } else if topo.unreachable().is_empty() {
        "a spanning tree from the leaders".to_string()
    } else {
        let missing: Vec<&str> = topo.unreachable().iter().take(SHOWN).map(|&k| names[k].as_str()).collect();
        format!(
            "NO spanning tree (unreachable: {}{})",
            missing.join(", "),
            more(topo.unreachable().len(), SHOWN, "agents")
        )
    };
    let cycle = if topo.has_cycle() { "; has a cycle (some messages arrive one step late)" } else { "" };
    let _ = writeln!(out, "    {tree}; evaluated {order}{cycle}");
}
