//! Assembling a network from a spec: resolve templates, build every part, check the wiring and
//! the graphs, lay out the state, compile the topologies.

use std::collections::{BTreeSet, HashMap, HashSet};
use std::ops::Range;

use nalgebra::Vector3;

use crate::build::{
    Access, BuildContext, FORMATION_OFFSET, FORMATION_OFFSET_DERIVATIVES, MESSAGE_AGE, PACKET_LOST, Part, Port, World,
};
use crate::error::{BuildError, SpecError};
use crate::formation::MAX_OFFSET_ORDER;
use crate::graph::list;
use crate::inner_loop::InnerLoopSpec;
use crate::model::{AgentKind, AgentSlot, Edge, Model, Topology};
use crate::observer::{AgentObserverSpec, ObserverSpec};
use crate::plant::Plant;
use crate::plant::PlantSpec;
use crate::protocol::ProtocolSpec;
use crate::schedule::Outline;
use crate::sensor::{EdgeSensorSpec, SensorSpec};
use crate::signal::{Bus, NOT_PACKED, SignalLayouts, SliceSignal};
use crate::spec::{AgentParts as AgentPartsSpec, AgentSpec, LoadedSpec, Locator, NetworkSpec};

/// Where a part's spec is written: in the agent itself or in its template.
#[derive(Clone, Copy)]
enum Source<'s> {
    Agent(&'s str),
    Template(&'s str),
}

impl Source<'_> {
    /// `agents `a`.field`, or `templates `t`.field (used by agents ...)` with every agent that
    /// takes part `k` from the template.
    fn describe(&self, agent: &str, field: &str, resolved: &[Resolved<'_>], k: usize) -> String {
        match self {
            Source::Agent(_) => format!("agents `{agent}`.{field}"),
            Source::Template(t) => format!("templates `{t}`.{field} ({})", template_users(resolved, t, k)),
        }
    }

    fn anchors(&self) -> Vec<String> {
        match self {
            Source::Agent(name) => vec!["agents".into(), format!("\"{name}\"")],
            Source::Template(t) => vec!["templates".into(), format!("\"{t}\"")],
        }
    }
}

/// Turns spec problems into [`SpecError::Invalid`], locating them in the text when possible.
struct Reporter<'a> {
    loaded: &'a LoadedSpec,
}

impl Reporter<'_> {
    fn invalid(
        &self,
        field: impl Into<String>,
        message: impl Into<String>,
        anchors: &[String],
        path: &str,
    ) -> SpecError {
        let (file, source, mut tokens) = self.loaded.text_of(anchors);
        tokens.extend(path_tokens(path));
        let location = locate_best(&Locator::new(source), &tokens);
        SpecError::Invalid { file: file.to_path_buf(), field: field.into(), message: message.into(), location }
    }

    fn build(&self, context: String, anchors: &[String], err: BuildError) -> SpecError {
        let path = match &err {
            BuildError::Field { field, .. } => field.clone(),
            BuildError::Signal { name, .. } => name.clone(),
            BuildError::Contract { .. } | BuildError::Other(_) => String::new(),
        };
        self.invalid(context, err.to_string(), anchors, &path)
    }
}

/// The words of a field path worth searching for: `graphs[1].receives.uav2` gives
/// `graphs`, `receives`, `uav2`.
fn path_tokens(path: &str) -> Vec<String> {
    path.split(|c: char| !(c.is_alphanumeric() || c == '_' || c == '-'))
        .filter(|t| !t.is_empty() && !t.chars().all(|c| c.is_ascii_digit()))
        .map(str::to_string)
        .collect()
}

/// Finds as many of the tokens as can be found in order (each as `"token"` or as a word) and
/// returns the place of the last one found.
fn locate_best(locator: &Locator<'_>, tokens: &[String]) -> Option<crate::error::Location> {
    let mut found: Vec<String> = Vec::new();
    let mut at = None;
    for t in tokens {
        let quoted = if t.starts_with('"') { t.clone() } else { format!("\"{t}\"") };
        for candidate in [quoted, t.trim_matches('"').to_string()] {
            let mut seq: Vec<&str> = found.iter().map(String::as_str).collect();
            seq.push(&candidate);
            if let Some(loc) = locator.find(&seq) {
                at = Some(loc);
                found.push(candidate);
                break;
            }
        }
    }
    at
}

/// "used by agent `a`" or "used by agents `a`, `b` and 3 more": the agents that take part `k`
/// from template `t`.
fn template_users(resolved: &[Resolved<'_>], t: &str, k: usize) -> String {
    let names: Vec<String> = resolved
        .iter()
        .filter(|r| matches!(r.parts[k].0, Some(Source::Template(u)) if u == t))
        .map(|r| r.spec.name.clone())
        .collect();
    match names.len() {
        0 => "used by no agent".into(),
        1 => format!("used by agent `{}`", names[0]),
        _ => format!("used by agents {}", list(&names)),
    }
}

/// The index in [`Resolved::parts`] of the spec a part is built from (`None` for the parts of an
/// agent's reference link, which is always the agent's own).
fn part_index(part: Part) -> Option<usize> {
    match part {
        Part::Plant => Some(PLANT),
        Part::Sensor(_) => Some(SENSORS),
        Part::AgentObserver => Some(AGENT_OBSERVER),
        Part::EdgeSensor(_) => Some(EDGE_SENSORS),
        Part::EdgeObserver => Some(OBSERVER),
        Part::Protocol => Some(PROTOCOL),
        Part::InnerLoop => Some(INNER_LOOP),
        Part::ReferenceSensor(_) | Part::ReferenceObserver | Part::Engine | Part::Reference => None,
    }
}

/// Where agent `i`'s part is written, in words (with its plugin), and the anchors that find it in
/// the text: the template it comes from, with all the agents that use it, or the agent.
fn part_place(resolved: &[Resolved<'_>], i: usize, part: Part, plugin: &str) -> (String, Vec<String>) {
    let res = &resolved[i];
    let field = format!("{part} ({plugin})");
    match part_index(part) {
        Some(k) => {
            let src = res.source(k);
            (src.describe(&res.spec.name, &field, resolved, k), src.anchors())
        }
        None => (format!("agents `{}`.{field}", res.spec.name), Source::Agent(&res.spec.name).anchors()),
    }
}

fn valid_name(name: &str) -> bool {
    !name.is_empty() && name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
}

/// The parts of one agent, each with where it was written.
struct Resolved<'s> {
    spec: &'s AgentSpec,
    parts: [(Option<Source<'s>>, &'static str); 7],
    specs: PartSpecs<'s>,
}

/// The spec of each part of an agent.
#[derive(Clone, Copy, Default)]
struct PartSpecs<'s> {
    plant: Option<&'s dyn PlantSpec>,
    sensors: Option<&'s [Box<dyn SensorSpec>]>,
    agent_observer: Option<&'s dyn AgentObserverSpec>,
    edge_sensors: Option<&'s [Box<dyn EdgeSensorSpec>]>,
    observer: Option<&'s dyn ObserverSpec>,
    protocol: Option<&'s dyn ProtocolSpec>,
    inner_loop: Option<&'s dyn InnerLoopSpec>,
}

impl<'s> PartSpecs<'s> {
    fn of_agent(a: &'s AgentSpec) -> Self {
        PartSpecs {
            plant: a.plant.as_deref(),
            sensors: a.sensors.as_deref(),
            agent_observer: a.agent_observer.as_deref(),
            edge_sensors: a.edge_sensors.as_deref(),
            observer: a.observer.as_deref(),
            protocol: a.protocol.as_deref(),
            inner_loop: a.inner_loop.as_deref(),
        }
    }

    fn of_template(t: &'s AgentPartsSpec) -> Self {
        PartSpecs {
            plant: t.plant.as_deref(),
            sensors: t.sensors.as_deref(),
            agent_observer: t.agent_observer.as_deref(),
            edge_sensors: t.edge_sensors.as_deref(),
            observer: t.observer.as_deref(),
            protocol: t.protocol.as_deref(),
            inner_loop: t.inner_loop.as_deref(),
        }
    }

    /// Each part from `self` if given, else from `fallback`.
    fn or(self, fallback: PartSpecs<'s>) -> Self {
        PartSpecs {
            plant: self.plant.or(fallback.plant),
            sensors: self.sensors.or(fallback.sensors),
            agent_observer: self.agent_observer.or(fallback.agent_observer),
            edge_sensors: self.edge_sensors.or(fallback.edge_sensors),
            observer: self.observer.or(fallback.observer),
            protocol: self.protocol.or(fallback.protocol),
            inner_loop: self.inner_loop.or(fallback.inner_loop),
        }
    }
}

impl<'s> Resolved<'s> {
    fn source(&self, k: usize) -> Source<'s> {
        self.parts[k].0.unwrap_or(Source::Agent(&self.spec.name))
    }
}

const PLANT: usize = 0;
const SENSORS: usize = 1;
const AGENT_OBSERVER: usize = 2;
const EDGE_SENSORS: usize = 3;
const OBSERVER: usize = 4;
const PROTOCOL: usize = 5;
const INNER_LOOP: usize = 6;

impl Model {
    /// Assembles a model from a parsed spec, or says what is wrong with it and where.
    pub fn assemble(loaded: &LoadedSpec) -> Result<Model, SpecError> {
        let spec: &NetworkSpec = &loaded.spec;
        let report = Reporter { loaded };
        let none: [String; 0] = [];

        // ----- names, times, world -----
        check_time(spec, &report)?;
        check_recording(spec, &report)?;
        let b = &spec.bounds;
        for (field, v) in [("position", b.position), ("speed", b.speed), ("signal", b.signal)] {
            if v.is_nan() || v <= 0.0 {
                return Err(report.invalid(
                    format!("bounds.{field}"),
                    format!("must be a positive number (inf: no bound), got {v}"),
                    &["bounds".into()],
                    field,
                ));
            }
        }
        let g = spec.world.gravity;
        if !g.iter().all(|v| v.is_finite()) {
            return Err(report.invalid("world.gravity", "must be three finite numbers", &none, "gravity"));
        }
        let seed = crate::random::RunSeed(spec.seed.unwrap_or(0));
        let world = World { gravity: Vector3::from(g), seed };
        for (k, tol) in spec.report.formation_tolerances.iter().chain(spec.report.range_tolerance.iter()).enumerate() {
            if !(tol.is_finite() && *tol > 0.0) {
                return Err(report.invalid(
                    format!("report (tolerance {k})"),
                    format!("a tolerance must be a positive number, got {tol}"),
                    &none,
                    "report",
                ));
            }
        }
        if spec.agents.is_empty() {
            return Err(report.invalid("agents", "the network has no agent; list at least one", &none, "agents"));
        }
        let agent_names: Vec<String> = spec.agents.iter().map(|a| a.name.clone()).collect();
        let reference_names: Vec<String> = spec.references.keys().cloned().collect();
        let mut seen = BTreeSet::new();
        for name in agent_names.iter().chain(reference_names.iter()) {
            if !valid_name(name) {
                let from_group = loaded.origin.get(&format!("agents/{name}"));
                let (anchors, path, whose) = match from_group {
                    Some(crate::spec::Origin::Group(prefix)) => (
                        vec!["agents".into(), format!("\"{name}\"")],
                        "prefix".to_string(),
                        format!(" (made from the prefix {prefix:?} of a group)"),
                    ),
                    _ => (Vec::new(), format!("\"{name}\""), String::new()),
                };
                return Err(report.invalid(
                    format!("name `{name}`"),
                    format!("a name is made of ASCII letters, digits, `_` and `-`{whose}"),
                    &anchors,
                    &path,
                ));
            }
            if !seen.insert(name.clone()) {
                // a group's agent is found through its group, which comes after the agents
                let from_group = loaded.origin.contains_key(&format!("agents/{name}"));
                let anchors: Vec<String> =
                    if from_group { vec!["agents".into(), format!("\"{name}\"")] } else { vec![] };
                return Err(report.invalid(
                    format!("name `{name}`"),
                    format!("`{name}` is used twice: give each agent and reference a name of its own"),
                    &anchors,
                    if from_group { "" } else { name },
                ));
            }
        }
        let n = agent_names.len();

        for a in &spec.agents {
            if let Some((field, k, v)) = a.initial.first_non_finite() {
                return Err(report.invalid(
                    format!("agents `{}`.initial.{field}[{k}]", a.name),
                    format!("is {v}; an initial condition holds finite numbers only"),
                    &["agents".into(), format!("\"{}\"", a.name)],
                    &format!("initial.{field}"),
                ));
            }
        }

        // ----- templates and references of each agent -----
        let resolved = resolve_templates(spec, &report)?;
        let mut leader_of: Vec<Option<usize>> = vec![None; n];
        for (i, a) in spec.agents.iter().enumerate() {
            if let Some(link) = &a.reference {
                let Some(r) = reference_names.iter().position(|r| *r == link.name) else {
                    return Err(report.invalid(
                        format!("agents `{}`.reference.name", a.name),
                        format!(
                            "names `{}`, which is not a reference; the references are {}",
                            link.name,
                            if reference_names.is_empty() {
                                "none (add a `references` map)".into()
                            } else {
                                list(&reference_names)
                            }
                        ),
                        &[format!("\"{}\"", a.name)],
                        &format!("\"{}\"", link.name),
                    ));
                };
                if !(link.weight.is_finite() && link.weight > 0.0) {
                    return Err(report.invalid(
                        format!("agents `{}`.reference.weight", a.name),
                        format!("must be a positive number, got {}", link.weight),
                        &[format!("\"{}\"", a.name)],
                        "weight",
                    ));
                }
                leader_of[i] = Some(n + r);
            }
        }
        let leaders: Vec<usize> = (0..n).filter(|&i| leader_of[i].is_some()).collect();

        // ----- schedule and formation -----
        let outline = Outline { agents: &agent_names, leaders: &leaders, duration: spec.time.duration, seed };
        let schedule = spec.topology.schedule.build(&outline).map_err(|e| {
            report.build(
                format!("topology.schedule ({})", spec.topology.schedule.typetag_name()),
                &["topology".into(), "schedule".into()],
                e,
            )
        })?;
        if schedule.graphs().is_empty() {
            return Err(report.invalid("topology.schedule", "has no graph", &["topology".into()], "schedule"));
        }
        let formation = match &spec.formation {
            None => None,
            Some(f) => Some(
                f.build(&outline)
                    .map_err(|e| report.build(format!("formation ({})", f.typetag_name()), &["formation".into()], e))?,
            ),
        };

        // ----- edges: the union of the graphs, then each leader's reference -----
        let mut union = BTreeSet::new();
        match schedule.possible_edges() {
            Some(pairs) => union.extend(pairs.into_iter().map(|(j, i)| (i, j))),
            None => {
                for graph in schedule.graphs() {
                    for (j, i, _) in graph.edges() {
                        union.insert((i, j));
                    }
                }
            }
        }
        let slot_counts: Vec<usize> = (0..n).map(|i| schedule.edge_slots(i)).collect();
        let slots = slot_counts.iter().any(|&k| k > 0);
        let mut edges = Vec::new();
        let mut agent_edges = Vec::with_capacity(n);
        let mut reference_weight = Vec::new();
        for (i, leader) in leader_of.iter().enumerate() {
            let start = edges.len();
            for &(_, j) in union.range((i, 0)..(i + 1, 0)) {
                edges.push(Edge { receiver: i, sender: j, reference: false, assigned: true, observer_x: 0..0 });
                reference_weight.push(0.0);
            }
            // free edge slots (their sender is a placeholder until a graph assigns them)
            for _ in 0..slot_counts[i] {
                edges.push(Edge { receiver: i, sender: i, reference: false, assigned: false, observer_x: 0..0 });
                reference_weight.push(0.0);
            }
            if let Some(node) = *leader {
                edges.push(Edge { receiver: i, sender: node, reference: true, assigned: true, observer_x: 0..0 });
                reference_weight.push(spec.agents[i].reference.as_ref().map(|l| l.weight).unwrap_or(1.0));
            }
            agent_edges.push(start..edges.len());
        }

        // ----- build every part -----
        let mut layouts = SignalLayouts::default();
        let formation_signal = match &formation {
            Some(f) => {
                let mut declare = |name: &str, dim: usize| {
                    layouts
                        .edge
                        .declare(Bus::Edge, name, dim, "slice", None)
                        .map(|e| SliceSignal::new(e.offset, dim))
                        .map_err(|m| report.invalid("formation", m, &none, "formation"))
                };
                let offset = declare(FORMATION_OFFSET, f.dim())?;
                let derivatives = declare(FORMATION_OFFSET_DERIVATIVES, f.dim() * (MAX_OFFSET_ORDER + 1))?;
                Some((offset, derivatives))
            }
            None => None,
        };
        // imperfect links: the engine writes each linked edge's message age and loss flag
        let link = &spec.topology.link;
        if let Err((field, message)) = link.validate() {
            return Err(report.invalid(
                format!("topology.link.{field}"),
                message,
                &["topology".into(), "link".into()],
                &field,
            ));
        }
        // links of particular edges: two agents of the spec, an edge some graph may have
        let mut edge_links: Vec<((usize, usize), crate::link::LinkSpec)> = Vec::new();
        for (k, el) in spec.topology.edge_links.iter().enumerate() {
            let path = || vec!["topology".to_string(), "edge_links".to_string()];
            let index = |name: &str, field: &str| {
                agent_names.iter().position(|a| a == name).ok_or_else(|| {
                    report.invalid(
                        format!("topology.edge_links[{k}].{field}"),
                        format!("`{name}` is not an agent of the spec ({})", list(&agent_names)),
                        &path(),
                        name,
                    )
                })
            };
            let (i, j) = (index(&el.agent, "agent")?, index(&el.neighbor, "neighbor")?);
            let model = crate::link::LinkSpec { rate: None, delay: el.delay.clone(), loss: el.loss.clone() };
            if let Err((field, message)) = model.validate() {
                return Err(report.invalid(format!("topology.edge_links[{k}].{field}"), message, &path(), &field));
            }
            let possible = slots || edges.iter().any(|e| !e.reference && e.receiver == i && e.sender == j);
            if !possible {
                return Err(report.invalid(
                    format!("topology.edge_links[{k}]"),
                    format!("no graph of the schedule has the edge {} ← {}", el.agent, el.neighbor),
                    &path(),
                    &el.agent,
                ));
            }
            if edge_links.iter().any(|(ends, _)| *ends == (i, j)) {
                return Err(report.invalid(
                    format!("topology.edge_links[{k}]"),
                    format!("the edge {} ← {} has a link already", el.agent, el.neighbor),
                    &path(),
                    &el.agent,
                ));
            }
            edge_links.push(((i, j), model));
        }
        let link_signals = if link.is_ideal() && edge_links.iter().all(|(_, l)| l.is_ideal()) {
            None
        } else {
            let mut declare = |name: &str, label: &str| {
                let offset = layouts
                    .edge
                    .declare(Bus::Edge, name, 1, "f64", None)
                    .map_err(|m| report.invalid("topology.link", m, &none, "link"))?
                    .offset;
                layouts
                    .edge
                    .set_record(name, vec![label.to_string()], crate::signal::Role::Trace)
                    .map_err(|m| report.invalid("topology.link", m, &none, "link"))?;
                Ok::<usize, SpecError>(offset)
            };
            Some((declare(MESSAGE_AGE, "message_age")?, declare(PACKET_LOST, "packet_lost")?))
        };
        let mut reference_ports: Vec<Vec<Port>> = vec![Vec::new(); reference_names.len()];
        let mut references = Vec::new();
        for (r, (name, rspec)) in spec.references.iter().enumerate() {
            let mut ctx = BuildContext::new(name, Part::Reference, &world, None, &mut layouts, &mut reference_ports[r]);
            let built = rspec.build(&mut ctx).map_err(|e| {
                report.build(
                    format!("references `{name}` ({})", rspec.typetag_name()),
                    &["references".into(), format!("\"{name}\"")],
                    e,
                )
            })?;
            references.push(built);
        }
        // one kind per distinct set of part specs: the agents of one template share theirs
        let mut kinds: Vec<AgentKind> = Vec::new();
        let mut kind_of_key: HashMap<KindKey, u32> = HashMap::new();
        let mut agent_kind = Vec::with_capacity(n);
        for res in &resolved {
            let key = res.kind_key();
            let k = match kind_of_key.get(&key) {
                Some(&k) => k,
                None => {
                    kinds.push(build_kind(res, &resolved, &world, &mut layouts, &report)?);
                    kind_of_key.insert(key, (kinds.len() - 1) as u32);
                    (kinds.len() - 1) as u32
                }
            };
            agent_kind.push(k);
        }
        build_unused_templates(spec, &resolved, &world, &report)?;
        {
            let mut node_ports: Vec<&[Port]> = agent_kind.iter().map(|&k| kinds[k as usize].ports.as_slice()).collect();
            node_ports.extend(reference_ports.iter().map(Vec::as_slice));
            let place = |i: usize, part: Part| {
                let plugin =
                    kinds[agent_kind[i] as usize].names.iter().find(|(p, _)| *p == part).map_or("", |(_, name)| *name);
                part_place(&resolved, i, part, plugin)
            };
            validate_wiring(&agent_names, &reference_names, &node_ports, &edges, &agent_edges, &place, &report)?;
        }

        // ----- state layout: each agent's block, its edges' observers last -----
        let mut offset = 0;
        let mut agents = Vec::with_capacity(n);
        for (i, &k) in agent_kind.iter().enumerate() {
            let kind = &kinds[k as usize];
            let x = offset;
            offset += kind.inner_loop_x.end;
            for e in agent_edges[i].clone() {
                let dim = if edges[e].reference { kind.reference_observer_len } else { kind.edge_observer_len };
                edges[e].observer_x = offset..offset + dim;
                offset += dim;
            }
            agents.push(AgentSlot { kind: k, x, x_len: offset - x, edges: agent_edges[i].clone() });
        }
        let state_dim = offset;
        // the plants' initial states, one after another (the rest of x(0) is computed)
        let mut plant_x0 = Vec::new();
        for (i, (slot, res)) in agents.iter().zip(&resolved).enumerate() {
            let kind = &kinds[slot.kind as usize];
            let name = &agent_names[i];
            let start = plant_x0.len();
            plant_x0.resize(start + kind.plant_x.len(), 0.0);
            kind.plant.initial_state(&res.spec.initial, &mut plant_x0[start..]).map_err(|e| {
                report.build(format!("agents `{name}`.initial"), &["agents".into(), format!("\"{name}\"")], e)
            })?;
        }

        // ----- topologies -----
        let mut topologies = Vec::new();
        let dynamic = schedule.possible_edges().is_some() || slots;
        for graph in schedule.graphs() {
            let topo = Topology::compile(graph, &edges, &agent_edges, &reference_weight, &leaders);
            // a state-dependent schedule's graphs are known only during the run: the summary
            // reports the intervals without a spanning tree
            if !topo.unreachable().is_empty() && !spec.topology.allow_unreachable && !dynamic {
                let missing: Vec<String> = topo.unreachable().iter().map(|&k| agent_names[k].clone()).collect();
                let root = if leaders.is_empty() {
                    "any agent".to_string()
                } else {
                    list(&leaders.iter().map(|&k| agent_names[k].clone()).collect::<Vec<_>>())
                };
                return Err(report.invalid(
                    format!("topology.schedule, graph `{}`", graph.name()),
                    format!(
                        "has no directed spanning tree rooted at {root}: no path reaches {} (the paper's Assumption 1 needs one in every interval; set `allow_unreachable: true` in `topology` to run anyway)",
                        list(&missing)
                    ),
                    &["topology".into(), "schedule".into()],
                    graph.name(),
                ));
            }
            topologies.push(topo);
        }

        let mut sample_periods: Vec<f64> = Vec::new();
        for kind in &kinds {
            let periods = kind
                .sensors
                .iter()
                .filter_map(|s| s.sample_period())
                .chain(kind.edge_sensors.iter().chain(&kind.reference_sensors).filter_map(|s| s.sample_period()));
            for p in periods {
                if !sample_periods.contains(&p) {
                    sample_periods.push(p);
                }
            }
        }
        let ms = layouts.message.stride();
        let (input_index, is) = layouts.message.packed_input_derived();
        let input_pairs: Vec<(u32, u32)> = input_index
            .iter()
            .enumerate()
            .filter(|(_, k)| **k != NOT_PACKED)
            .map(|(full, k)| (full as u32, *k))
            .collect();
        let links = match link_signals {
            None => None,
            Some(_) => {
                let ends = crate::run::state_edge_ends(&edges);
                Some(
                    crate::run::links::LinkModel::new(link, &edge_links, &ends, n, ms, is, spec.time.step)
                        .map_err(|m| report.invalid("topology.link", m, &["topology".into()], "link"))?,
                )
            }
        };
        Ok(Model {
            agent_names,
            reference_names,
            kinds,
            agents,
            references,
            reference_ports,
            edges,
            schedule,
            topologies,
            dynamic,
            slots,
            leaders,
            bounds: spec.bounds.clone(),
            reference_weight,
            policy: spec.topology.inactive_edges,
            formation,
            formation_signal,
            layouts,
            state_dim,
            plant_x0,
            seed,
            links,
            link_signals,
            clocks: sample_periods.into_iter().map(crate::clock::SampleClock::new).collect(),
            input_index,
            input_pairs,
        })
    }
}

fn check_time(spec: &NetworkSpec, report: &Reporter<'_>) -> Result<(), SpecError> {
    let t = &spec.time;
    for (field, v) in [("step", t.step), ("duration", t.duration), ("sample_period", t.sample_period)] {
        if !(v.is_finite() && v > 0.0) {
            return Err(report.invalid(
                format!("time.{field}"),
                format!("must be a positive number of seconds, got {v}"),
                &["time".into()],
                field,
            ));
        }
    }
    if t.step > t.duration {
        return Err(report.invalid(
            "time.step",
            format!(
                "is {} s, longer than the whole run (`duration: {}`); a step is at most the duration",
                t.step, t.duration
            ),
            &["time".into()],
            "step",
        ));
    }
    const MAX_SAMPLES: f64 = 1e8;
    if t.duration / t.sample_period > MAX_SAMPLES || t.duration / t.step > 1e11 {
        return Err(report.invalid(
            "time",
            format!(
                "{} s at a step of {} s sampled every {} s is more than this program will run (at most 1e11 steps and 1e8 samples)",
                t.duration, t.step, t.sample_period
            ),
            &["time".into()],
            "duration",
        ));
    }
    check_integrator(t, report)
}

/// The Dormand–Prince tolerances and step limits: finite, positive, in order.
fn check_integrator(t: &crate::spec::TimeSpec, report: &Reporter<'_>) -> Result<(), SpecError> {
    let crate::spec::IntegratorSpec::DormandPrince { rtol, atol, min_step, max_step, initial_step } = t.integrator
    else {
        return Ok(());
    };
    let at = ["time".to_string()];
    let bad = |field: &str, message: String| {
        report.invalid(format!("time.integrator.{field}"), message, &at, &format!("integrator.{field}"))
    };
    if !(rtol.is_finite() && (0.0..1.0).contains(&rtol)) {
        return Err(bad("rtol", format!("must be a relative tolerance, 0 ≤ rtol < 1 (1e-6, say), got {rtol}")));
    }
    if !(atol.is_finite() && atol > 0.0) {
        return Err(bad("atol", format!("must be a positive absolute tolerance (1e-8, say), got {atol}")));
    }
    for (field, v) in [("min_step", min_step), ("max_step", max_step), ("initial_step", initial_step)] {
        if let Some(v) = v
            && !(v.is_finite() && v > 0.0)
        {
            return Err(bad(field, format!("must be a positive number of seconds, got {v}")));
        }
    }
    let min = min_step.unwrap_or(1e-10 * t.duration);
    let max = max_step.unwrap_or(t.duration);
    if min > max {
        return Err(bad("min_step", format!("is {min} s, longer than max_step ({max} s); min_step ≤ max_step")));
    }
    if min > t.duration {
        return Err(bad("min_step", format!("is {min} s, longer than the whole run (`duration: {}`)", t.duration)));
    }
    if let Some(h) = initial_step
        && !(min..=max).contains(&h)
    {
        return Err(bad("initial_step", format!("is {h} s, outside [min_step, max_step] = [{min}, {max}] s")));
    }
    Ok(())
}

fn check_recording(spec: &NetworkSpec, report: &Reporter<'_>) -> Result<(), SpecError> {
    let r = &spec.recording;
    let at = ["recording".to_string()];
    if let Some(p) = r.period
        && !(p.is_finite() && p > 0.0)
    {
        return Err(report.invalid(
            "recording.period",
            format!("must be a positive number of seconds, got {p}"),
            &at,
            "period",
        ));
    }
    let trail = &r.trail;
    if !(trail.length.is_finite() && trail.length >= 0.0) {
        return Err(report.invalid(
            "recording.trail.length",
            format!("must be a number of seconds >= 0 (0: no trail), got {}", trail.length),
            &at,
            "length",
        ));
    }
    if trail.length > 0.0 && !(trail.period.is_finite() && trail.period > 0.0) {
        return Err(report.invalid(
            "recording.trail.period",
            format!("must be a positive number of seconds, got {} (for no trail, set `length: 0`)", trail.period),
            &at,
            "period",
        ));
    }
    if trail.length > 0.0 && trail.length / trail.period > 1e6 {
        return Err(report.invalid(
            "recording.trail",
            format!(
                "would keep {:.0} points per agent; at most 1e6 (lengthen `period` or shorten `length`)",
                trail.length / trail.period
            ),
            &at,
            "trail",
        ));
    }
    if !(r.bearing_length.is_finite() && r.bearing_length >= 0.0) {
        return Err(report.invalid(
            "recording.bearing_length",
            format!("must be a number of metres >= 0, got {}", r.bearing_length),
            &at,
            "bearing_length",
        ));
    }
    Ok(())
}

fn resolve_templates<'s>(spec: &'s NetworkSpec, report: &Reporter<'_>) -> Result<Vec<Resolved<'s>>, SpecError> {
    let mut out = Vec::new();
    for a in &spec.agents {
        let template = match &a.template {
            None => None,
            Some(t) => Some((
                t.as_str(),
                spec.templates.get(t).ok_or_else(|| {
                    let names: Vec<String> = spec.templates.keys().cloned().collect();
                    report.invalid(
                        format!("agents `{}`.template", a.name),
                        format!(
                            "names `{t}`, which is not a template; the templates are {}",
                            if names.is_empty() { "none".into() } else { list(&names) }
                        ),
                        &["agents".into(), format!("\"{}\"", a.name)],
                        "template",
                    )
                })?,
            )),
        };
        let own = PartSpecs::of_agent(a);
        let from_template = template.map(|(_, t)| PartSpecs::of_template(t)).unwrap_or_default();
        let source = |own: bool, in_template: bool| -> Option<Source<'s>> {
            if own {
                Some(Source::Agent(&a.name))
            } else if in_template {
                template.map(|(t, _)| Source::Template(t))
            } else {
                None
            }
        };
        let parts = [
            (source(own.plant.is_some(), from_template.plant.is_some()), "plant"),
            (source(own.sensors.is_some(), from_template.sensors.is_some()), "sensors"),
            (source(own.agent_observer.is_some(), from_template.agent_observer.is_some()), "agent_observer"),
            (source(own.edge_sensors.is_some(), from_template.edge_sensors.is_some()), "edge_sensors"),
            (source(own.observer.is_some(), from_template.observer.is_some()), "observer"),
            (source(own.protocol.is_some(), from_template.protocol.is_some()), "protocol"),
            (source(own.inner_loop.is_some(), from_template.inner_loop.is_some()), "inner_loop"),
        ];
        if parts[PLANT].0.is_none() {
            return Err(report.invalid(
                format!("agents `{}`.plant", a.name),
                "the agent has no plant: give it a `plant`, or a `template` that has one",
                &["agents".into(), format!("\"{}\"", a.name)],
                "",
            ));
        }
        out.push(Resolved { spec: a, parts, specs: own.or(from_template) });
    }
    Ok(out)
}

/// The identity of an agent's part specs: agents with the same key share their built parts.
#[derive(Clone, Copy, PartialEq, Eq, Hash)]
struct KindKey([usize; 8]);

impl Resolved<'_> {
    fn kind_key(&self) -> KindKey {
        fn at<T: ?Sized>(p: Option<&T>) -> usize {
            p.map_or(0, |p| p as *const T as *const () as usize)
        }
        let s = &self.specs;
        KindKey([
            at(s.plant),
            at(s.sensors),
            at(s.agent_observer),
            at(s.edge_sensors),
            at(s.observer),
            at(s.protocol),
            at(s.inner_loop),
            at(self.spec.reference.as_ref()),
        ])
    }
}

/// Builds the templates that no agent uses (with a plant), on signal layouts of their own, so
/// that a bad value in one is an error now rather than when an agent first uses it.
fn build_unused_templates(
    spec: &NetworkSpec,
    resolved: &[Resolved<'_>],
    world: &World,
    report: &Reporter<'_>,
) -> Result<(), SpecError> {
    let used: HashSet<&str> = spec.agents.iter().filter_map(|a| a.template.as_deref()).collect();
    for (t, parts) in &spec.templates {
        if used.contains(t.as_str()) || parts.plant.is_none() {
            continue;
        }
        let nobody = AgentSpec::of_template(String::new(), t, Default::default());
        let source = Some(Source::Template(t));
        let names = ["plant", "sensors", "agent_observer", "edge_sensors", "observer", "protocol", "inner_loop"];
        let res = Resolved { spec: &nobody, parts: names.map(|n| (source, n)), specs: PartSpecs::of_template(parts) };
        build_kind(&res, resolved, world, &mut SignalLayouts::default(), report)?;
    }
    Ok(())
}

/// Builds the parts of an agent (and of every agent with the same specs).
fn build_kind(
    res: &Resolved<'_>,
    resolved: &[Resolved<'_>],
    world: &World,
    layouts: &mut SignalLayouts,
    report: &Reporter<'_>,
) -> Result<AgentKind, SpecError> {
    let name = res.spec.name.as_str();
    let mut ports = Vec::new();
    let ctx_err = |k: usize, plugin: &str, e: BuildError| {
        let src = res.source(k);
        let mut anchors = src.anchors();
        anchors.push(res.parts[k].1.to_string());
        report.build(src.describe(name, &format!("{} ({plugin})", res.parts[k].1), resolved, k), &anchors, e)
    };
    let specs = res.specs;
    let plant_spec = specs.plant.expect("checked when templates were resolved");
    let plant: Box<dyn Plant> = {
        let mut ctx = BuildContext::new(name, Part::Plant, world, None, layouts, &mut ports);
        plant_spec.build(&mut ctx).map_err(|e| ctx_err(PLANT, plant_spec.typetag_name(), e))?
    };
    let p: &dyn Plant = plant.as_ref();
    let mut names = vec![(Part::Plant, plant_spec.typetag_name())];
    macro_rules! build_one {
        ($k:expr, $part:expr, $spec:expr) => {{
            match $spec {
                None => None,
                Some(s) => {
                    let mut ctx = BuildContext::new(name, $part, world, Some(p), layouts, &mut ports);
                    names.push(($part, s.typetag_name()));
                    Some(s.build(&mut ctx).map_err(|e| ctx_err($k, s.typetag_name(), e))?)
                }
            }
        }};
    }
    macro_rules! build_list {
        ($k:expr, $part:ident, $specs:expr) => {{
            let mut out = Vec::new();
            for (idx, s) in $specs.iter().enumerate() {
                let mut ctx = BuildContext::new(name, Part::$part(idx), world, Some(p), layouts, &mut ports);
                names.push((Part::$part(idx), s.typetag_name()));
                out.push(s.build(&mut ctx).map_err(|e| ctx_err($k, s.typetag_name(), e))?);
            }
            out
        }};
    }
    let inner_loop = build_one!(INNER_LOOP, Part::InnerLoop, specs.inner_loop);
    let protocol = build_one!(PROTOCOL, Part::Protocol, specs.protocol);
    let link = res.spec.reference.as_ref();
    let reference_observer = build_one!(OBSERVER, Part::ReferenceObserver, link.and_then(|l| l.observer.as_deref()));
    let edge_observer = build_one!(OBSERVER, Part::EdgeObserver, specs.observer);
    let reference_sensors =
        build_list!(EDGE_SENSORS, ReferenceSensor, link.map(|l| l.sensors.as_slice()).unwrap_or(&[]));
    let edge_sensors = build_list!(EDGE_SENSORS, EdgeSensor, specs.edge_sensors.unwrap_or(&[]));
    let agent_observer = build_one!(AGENT_OBSERVER, Part::AgentObserver, specs.agent_observer);
    let sensors = build_list!(SENSORS, Sensor, specs.sensors.unwrap_or(&[]));
    let mut offset = 0;
    let mut take = |len: usize| {
        let r = offset..offset + len;
        offset += len;
        r
    };
    let plant_x = take(plant.state_dim());
    let agent_observer_x = take(agent_observer.as_ref().map_or(0, |o| o.state_dim()));
    let protocol_x = take(protocol.as_ref().map_or(0, |p| p.state_dim()));
    let inner_loop_x = take(inner_loop.as_ref().map_or(0, |l| l.state_dim()));
    Ok(AgentKind {
        edge_observer_len: edge_observer.as_ref().map_or(0, |o| o.state_dim()),
        reference_observer_len: reference_observer.as_ref().map_or(0, |o| o.state_dim()),
        plant,
        sensors,
        agent_observer,
        edge_sensors,
        edge_observer,
        reference_sensors,
        reference_observer,
        protocol,
        inner_loop,
        names,
        ports,
        plant_x,
        agent_observer_x,
        protocol_x,
        inner_loop_x,
    })
}

/// Checks that every signal read is written, once, by a part that runs earlier, and that every
/// message signal a receiver reads is published by every node it may receive from.
fn validate_wiring(
    agents: &[String],
    references: &[String],
    ports: &[&[Port]],
    edges: &[Edge],
    agent_edges: &[Range<usize>],
    place: &dyn Fn(usize, Part) -> (String, Vec<String>),
    report: &Reporter<'_>,
) -> Result<(), SpecError> {
    let n = agents.len();
    let providers = |bus: Bus, name: &str| match crate::contract::providers_text(bus, name) {
        Some(p) if bus == Bus::Message => format!("; known plugins that publish it: {p}"),
        Some(p) => format!("; known plugins that write it: {p}"),
        None => "; no known plugin declares that it writes it".into(),
    };
    let node_name = |k: usize| {
        if k < n { agents[k].as_str() } else { references[k - n].as_str() }
    };
    let anchors = |i: usize| vec!["agents".to_string(), format!("\"{}\"", agents[i])];
    let writers = |node: usize, bus: Bus, name: &str| -> Vec<Part> {
        ports[node]
            .iter()
            .filter(|p| p.bus == bus && p.access == Access::Write && p.name == name)
            .map(|p| p.part)
            .collect()
    };
    // Agents of one kind share one ports slice: what depends only on an agent's ports (and on
    // whether it has edges of each kind) is checked once per kind, what depends on a sender
    // once per pair of kinds, so that the check stays linear in a large network.
    let kind = |node: usize| (ports[node].as_ptr() as usize, ports[node].len());
    let mut kinds_checked = HashSet::new();
    for (node, node_ports) in ports.iter().enumerate() {
        if !kinds_checked.insert(kind(node)) {
            continue;
        }
        let mut names = BTreeSet::new();
        for p in node_ports.iter().filter(|p| p.access == Access::Write) {
            // a list of sensors may legitimately repeat a sensor kind; two writers still clash
            if !names.insert((p.bus, p.name.clone(), edge_kind(p.part))) {
                let w = writers(node, p.bus, &p.name);
                return Err(report.invalid(
                    format!("`{}`", node_name(node)),
                    format!(
                        "signal `{}` on the {} bus is written by {} parts ({}); exactly one may write it",
                        p.name,
                        p.bus,
                        w.len(),
                        w.iter().map(|p| p.to_string()).collect::<Vec<_>>().join(", ")
                    ),
                    &if node < n { anchors(node) } else { vec![] },
                    "",
                ));
            }
        }
    }
    let mut agents_checked = HashSet::new();
    let mut pairs_checked = HashSet::new();
    for i in 0..n {
        let has_agent_edges = agent_edges[i].clone().any(|e| !edges[e].reference);
        let has_reference = agent_edges[i].clone().any(|e| edges[e].reference);
        let own_checked = !agents_checked.insert((kind(i), has_agent_edges, has_reference));
        for p in ports[i].iter().filter(|p| p.access == Access::Read) {
            match p.bus {
                Bus::Agent | Bus::Edge if own_checked => {}
                Bus::Agent => {
                    let w = writers(i, Bus::Agent, &p.name);
                    if !w.iter().any(|q| q.write_stage(Bus::Agent) < p.part.stage()) {
                        let hint = if w.is_empty() {
                            "no part of the agent writes it".to_string()
                        } else {
                            format!("it is written only by the {}, which runs later", w[0])
                        };
                        let (context, anchors) = place(i, p.part);
                        return Err(report.invalid(
                            context,
                            format!(
                                "reads `{}` on the agent bus, but {hint}; add a sensor or part that provides it{}",
                                p.name,
                                providers(Bus::Agent, &p.name)
                            ),
                            &anchors,
                            part_token(p.part),
                        ));
                    }
                }
                Bus::Edge => {
                    if p.name == FORMATION_OFFSET || p.name == FORMATION_OFFSET_DERIVATIVES {
                        continue;
                    }
                    for (kind_is_reference, present) in [(false, has_agent_edges), (true, has_reference)] {
                        let applies = match p.part {
                            Part::Protocol => true,
                            Part::EdgeObserver => !kind_is_reference,
                            Part::ReferenceObserver => kind_is_reference,
                            _ => false,
                        };
                        if !present || !applies || !p.from.includes(kind_is_reference) {
                            continue;
                        }
                        let ok = ports[i].iter().any(|q| {
                            q.bus == Bus::Edge
                                && q.access == Access::Write
                                && q.name == p.name
                                && q.part.on_reference_edge() == kind_is_reference
                                && q.part.stage() < p.part.stage()
                        });
                        if !ok {
                            let which = if kind_is_reference {
                                "its edge from the reference (add it to `reference.sensors`)"
                            } else {
                                "its edges from other agents (add an `edge_sensors` entry or an `observer` that provides it)"
                            };
                            let (context, anchors) = place(i, p.part);
                            return Err(report.invalid(
                                context,
                                format!(
                                    "reads `{}` on the edge bus, but nothing writes it on {which}{}",
                                    p.name,
                                    providers(Bus::Edge, &p.name)
                                ),
                                &anchors,
                                part_token(p.part),
                            ));
                        }
                    }
                }
                Bus::Message => {
                    for e in agent_edges[i].clone() {
                        let edge = &edges[e];
                        if pairs_checked.contains(&(kind(i), kind(edge.sender), edge.reference)) {
                            continue;
                        }
                        let applies = p.from.includes(edge.reference)
                            && match p.part {
                                Part::Protocol => true,
                                Part::EdgeObserver => !edge.reference,
                                Part::ReferenceObserver => edge.reference,
                                _ => false,
                            };
                        if !applies || !writers(edge.sender, Bus::Message, &p.name).is_empty() {
                            continue;
                        }
                        let published: Vec<String> = ports[edge.sender]
                            .iter()
                            .filter(|q| q.bus == Bus::Message && q.access == Access::Write)
                            .map(|q| q.name.clone())
                            .collect();
                        let (context, anchors) = place(i, p.part);
                        let sender = if edge.reference { "reference" } else { "agent" };
                        return Err(report.invalid(
                            context,
                            format!(
                                "reads `{}` from the nodes it receives from, but {sender} `{}` does not publish it (it publishes {}){}",
                                p.name,
                                node_name(edge.sender),
                                if published.is_empty() { "nothing".into() } else { list(&published) },
                                providers(Bus::Message, &p.name)
                            ),
                            &anchors,
                            part_token(p.part),
                        ));
                    }
                }
            }
        }
        for e in agent_edges[i].clone() {
            pairs_checked.insert((kind(i), kind(edges[e].sender), edges[e].reference));
        }
    }
    Ok(())
}

/// Writers on different kinds of edges do not clash (the same signal is written on edges from
/// agents by the observer and on the edge from the reference by a sensor).
fn edge_kind(part: Part) -> u8 {
    match part {
        Part::ReferenceSensor(_) | Part::ReferenceObserver => 1,
        _ => 0,
    }
}

fn part_token(part: Part) -> &'static str {
    match part {
        Part::Plant => "plant",
        Part::Sensor(_) => "sensors",
        Part::AgentObserver => "agent_observer",
        Part::EdgeSensor(_) => "edge_sensors",
        Part::EdgeObserver => "observer",
        Part::ReferenceSensor(_) | Part::ReferenceObserver => "reference",
        Part::Protocol => "protocol",
        Part::InnerLoop => "inner_loop",
        Part::Engine | Part::Reference => "",
    }
}
