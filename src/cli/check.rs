//! `cohort check SPEC`: validate a spec without running it, and show the network it assembles.

use std::fmt::Write as _;
use std::path::PathBuf;

use clap::Args;
use cohort::budget::{Limits, RunEstimate};
use cohort::build::Part;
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
    super::say(describe(&loaded, &net, &estimate));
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

/// How many agents, intervals and edges of a graph `check` lists before it counts the rest.
const SHOWN: usize = 12;

/// ", ... and K more {what}" when a list of `len` shows only its first `shown`.
fn more(len: usize, shown: usize, what: &str) -> String {
    if len > shown { format!(", ... and {} more {what}", len - shown) } else { String::new() }
}

/// The network, in words.
pub fn describe(loaded: &LoadedSpec, net: &Model, estimate: &RunEstimate) -> String {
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
    }
    if n > SHOWN {
        let following = followed.iter().filter(|l| !l.is_empty()).count();
        let _ = writeln!(out, "  ... and {} more agents ({following} of all {n} follow a reference)", n - SHOWN);
    }
    let schedule = net.schedule();
    let _ = writeln!(out, "\ngraph schedule: {} graph(s)", schedule.graphs().len());
    let slots: Vec<usize> = (0..n).map(|i| schedule.edge_slots(i)).collect();
    let most = slots.iter().copied().max().unwrap_or(0);
    if most > 0 {
        let _ = writeln!(
            out,
            "  state-dependent: the graph forms during the run; each agent receives from at most {most} agents at a time, through {} edge slots in all, each with its observer; the summary reports intervals without a spanning tree",
            slots.iter().sum::<usize>()
        );
    } else if schedule.possible_edges().is_some() {
        let _ = writeln!(
            out,
            "  state-dependent: the graph forms during the run among {} possible edges; the summary reports intervals without a spanning tree",
            edges.iter().filter(|e| !e.from_reference).count()
        );
    } else {
        // the first intervals only: a schedule may switch millions of times
        let mut starts = vec![0.0];
        while starts.len() <= SHOWN {
            match schedule.next_switch(*starts.last().unwrap_or(&0.0)) {
                Some(s) if s < t.duration => starts.push(s),
                _ => break,
            }
        }
        let shown = starts.len().min(SHOWN);
        for (k, start) in starts.iter().take(shown).enumerate() {
            let end = starts.get(k + 1).copied().unwrap_or(t.duration);
            let g = schedule.graph_at(*start);
            let _ = writeln!(out, "  [{}, {}) s: {}", seconds(*start), seconds(end), net.topologies()[g].name());
        }
        if starts.len() > shown {
            let at_least = if estimate.switches_capped { "more than " } else { "" };
            let _ = writeln!(out, "  ... {at_least}{} switches in all", estimate.switches);
        }
    }
    // a slot schedule's graphs exist only during the run
    let listed = if most > 0 { 0 } else { SHOWN };
    for (g, topo) in schedule.graphs().iter().zip(net.topologies()).take(listed) {
        let names = net.agent_names();
        let list: Vec<String> = g
            .edges()
            .iter()
            .take(2 * SHOWN)
            .map(|&(j, i, w)| {
                let weight = if w == 1.0 { String::new() } else { format!(" ({w})") };
                format!("{}←{}{weight}", names[i], names[j])
            })
            .collect();
        let more_edges = more(g.edges().len(), 2 * SHOWN, "edges");
        let list = if list.is_empty() { "no edge".to_string() } else { list.join(", ") };
        let _ = writeln!(out, "  {}: {list}{more_edges}", g.name());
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
    if most == 0 && schedule.graphs().len() > SHOWN {
        let _ = writeln!(out, "  ... and {} more graphs", schedule.graphs().len() - SHOWN);
    }
    let layouts = net.layouts();
    let _ = writeln!(out, "\nsignals (numbers per buffer)");
    for (name, bus) in [("message", &layouts.message), ("agent", &layouts.agent), ("edge", &layouts.edge)] {
        let names: Vec<&str> = bus.entries().iter().map(|e| e.name.as_str()).collect();
        let _ = writeln!(out, "  {name} bus, {}: {}", bus.stride(), names.join(", "));
    }
    out
}
