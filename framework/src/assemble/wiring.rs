//! Checking the wiring: every signal a part reads is written, once, by a part that runs earlier
//! on its agent, or, on the message bus, published by every node the agent may receive from.
//!
//! Agents of one kind share their ports: what depends only on an agent's ports (and on
//! whether it has edges of each kind) is checked once per kind, what depends on a sender once
//! per pair of kinds, so that the check stays linear in a large network.

use std::collections::{BTreeSet, HashSet};
use std::ops::Range;

use super::parts::part_token;
use super::report::Reporter;
use crate::build::{Access, FORMATION_OFFSET, FORMATION_OFFSET_DERIVATIVES, Part, Port};
use crate::error::SpecError;
use crate::graph::list;
use crate::model::Edge;
use crate::signal::Bus;

/// What the check looks at: the nodes (agents, then references) with their ports, and the edges.
pub(super) struct Wiring<'a> {
    pub(super) agents: &'a [String],
    pub(super) references: &'a [String],
    /// The ports of each node, agents first.
    pub(super) ports: Vec<&'a [Port]>,
    /// The kind of each node: agents of one kind have the same ports (a reference is a kind
    /// of its own).
    pub(super) kind_of: Vec<usize>,
    pub(super) edges: &'a [Edge],
    pub(super) agent_edges: &'a [Range<usize>],
    /// Where agent i's part is written (words and anchors), for errors.
    pub(super) place: &'a dyn Fn(usize, Part) -> (String, Vec<String>),
    pub(super) report: &'a Reporter<'a>,
}

/// The index of a node's kind.
type KindId = usize;

impl Wiring<'_> {
    /// Checks every node; the first problem found is the error.
    pub(super) fn check(&self) -> Result<(), SpecError> {
        self.check_single_writers()?;
        let mut agents_checked = HashSet::new();
        let mut pairs_checked = HashSet::new();
        for i in 0..self.agents.len() {
            let range = self.agent_edges[i].clone();
            let has_agent_edges = range.clone().any(|e| !self.edges[e].reference);
            let has_reference = range.clone().any(|e| self.edges[e].reference);
            let own_checked = !agents_checked.insert((self.kind(i), has_agent_edges, has_reference));
            // a read that a wrapping part serves is written by that part, just before, in the
            // same evaluation (`BuildContext::build_wrapped_reading`)
            for p in self.ports[i].iter().filter(|p| p.access == Access::Read && p.asked.is_none()) {
                match p.bus {
                    Bus::Agent | Bus::Edge if own_checked => {}
                    Bus::Agent => self.check_agent_read(i, p)?,
                    Bus::Edge => self.check_edge_read(i, p, has_agent_edges, has_reference)?,
                    Bus::Message => self.check_message_read(i, p, &pairs_checked)?,
                }
            }
            for e in range {
                pairs_checked.insert((self.kind(i), self.kind(self.edges[e].sender), self.edges[e].reference));
            }
        }
        Ok(())
    }

    fn kind(&self, node: usize) -> KindId {
        self.kind_of[node]
    }

    fn node_name(&self, k: usize) -> &str {
        let n = self.agents.len();
        if k < n { &self.agents[k] } else { &self.references[k - n] }
    }

    fn writers(&self, node: usize, bus: Bus, name: &str) -> Vec<Part> {
        self.ports[node]
            .iter()
            .filter(|p| p.bus == bus && p.access == Access::Write && p.name == name)
            .map(|p| p.part)
            .collect()
    }

    /// The known plugins that write a signal, as the end of an error.
    fn providers(bus: Bus, name: &str) -> String {
        match crate::contract::providers_text(bus, name) {
            Some(p) if bus == Bus::Message => format!("; known plugins that publish it: {p}"),
            Some(p) => format!("; known plugins that write it: {p}"),
            None => "; no known plugin declares that it writes it".into(),
        }
    }

    fn error_at(&self, i: usize, part: Part, message: String) -> SpecError {
        let (context, anchors) = (self.place)(i, part);
        self.report.invalid(context, message, &anchors, part_token(part))
    }

    /// At most one part of a node writes each signal on each bus (on each kind of edge).
    fn check_single_writers(&self) -> Result<(), SpecError> {
        let n = self.agents.len();
        let mut kinds_checked = HashSet::new();
        for (node, node_ports) in self.ports.iter().enumerate() {
            if !kinds_checked.insert(self.kind(node)) {
                continue;
            }
            let mut names = BTreeSet::new();
            for p in node_ports.iter().filter(|p| p.access == Access::Write) {
                // a list of sensors may legitimately repeat a sensor kind; two writers still clash
                if !names.insert((p.bus, p.name.as_str(), p.part.on_reference_edge())) {
                    let w = self.writers(node, p.bus, &p.name);
                    let anchors = if node < n {
                        vec!["agents".to_string(), format!("\"{}\"", self.agents[node])]
                    } else {
                        vec![]
                    };
                    return Err(self.report.invalid(
                        format!("`{}`", self.node_name(node)),
                        format!(
                            "signal `{}` on the {} bus is written by {} parts ({}); exactly one may write it",
                            p.name,
                            p.bus,
                            w.len(),
                            w.iter().map(|p| p.to_string()).collect::<Vec<_>>().join(", ")
                        ),
                        &anchors,
                        "",
                    ));
                }
            }
        }
        Ok(())
    }

    /// An agent-bus read is written by a part of the agent that runs earlier.
    fn check_agent_read(&self, i: usize, p: &Port) -> Result<(), SpecError> {
        let w = self.writers(i, Bus::Agent, &p.name);
        if w.iter().any(|q| q.write_stage(Bus::Agent) < p.part.stage()) {
            return Ok(());
        }
        let hint = if w.is_empty() {
            "no part of the agent writes it".to_string()
        } else {
            format!("it is written only by the {}, which runs later", w[0])
        };
        Err(self.error_at(
            i,
            p.part,
            format!(
                "reads `{}` on the agent bus, but {hint}; add a sensor or part that provides it{}",
                p.name,
                Self::providers(Bus::Agent, &p.name)
            ),
        ))
    }

    /// An edge-bus read is written, earlier, on every kind of edge (from agents, from the
    /// reference) that the reading part sees and the agent has.
    fn check_edge_read(&self, i: usize, p: &Port, has_agent_edges: bool, has_reference: bool) -> Result<(), SpecError> {
        if p.name == FORMATION_OFFSET || p.name == FORMATION_OFFSET_DERIVATIVES {
            return Ok(());
        }
        for (kind_is_reference, present) in [(false, has_agent_edges), (true, has_reference)] {
            if !present || !p.part.sees_edge(kind_is_reference) || !p.from.includes(kind_is_reference) {
                continue;
            }
            let writer = self.ports[i].iter().find(|q| {
                q.bus == Bus::Edge
                    && q.access == Access::Write
                    && q.name == p.name
                    && q.part.on_reference_edge() == kind_is_reference
                    && q.part.stage() < p.part.stage()
            });
            if let Some(q) = writer {
                self.check_sampled_read(i, p, q, kind_is_reference)?;
            }
            if writer.is_none() {
                let which = if kind_is_reference {
                    "its edge from the reference (add it to `reference.sensors`)"
                } else {
                    "its edges from other agents (add an `edge_sensors` entry or an `observer` that provides it)"
                };
                return Err(self.error_at(
                    i,
                    p.part,
                    format!(
                        "reads `{}` on the edge bus, but nothing writes it on {which}{}",
                        p.name,
                        Self::providers(Bus::Edge, &p.name)
                    ),
                ));
            }
        }
        Ok(())
    }

    /// A read at samples (`BuildContext::require_sampled`) is written by a sampled sensor, and
    /// one that fuses late samples (`BuildContext::buffer_frames`) is written no later than it
    /// buffers, by the only sampled sensor of its edges (its buffer holds their sample times).
    fn check_sampled_read(&self, i: usize, p: &Port, q: &Port, kind_is_reference: bool) -> Result<(), SpecError> {
        if p.needs_samples && q.sample_period.is_none() {
            return Err(self.error_at(
                i,
                p.part,
                format!(
                    "reads `{}` at its samples (it updates at each), but the {} measures it continuously: \
                     give that sensor a sample clock (wrap it in `Noisy` with a `rate`, Hz, as a camera's)",
                    p.name, q.part
                ),
            ));
        }
        let Some(buffered) = p.frames_buffered else {
            return Ok(());
        };
        if q.frames_late > buffered {
            return Err(self.error_at(
                i,
                p.part,
                format!(
                    "fuses `{}` at most {buffered} frame(s) late, but the {} delivers each frame {} frame(s) after it \
                     was taken: buffer at least {} frames (`frame_buffer`)",
                    p.name, q.part, q.frames_late, q.frames_late
                ),
            ));
        }
        let sampled: BTreeSet<Part> = self.ports[i]
            .iter()
            .filter(|s| {
                s.bus == Bus::Edge && s.sample_period.is_some() && s.part.on_reference_edge() == kind_is_reference
            })
            .filter(|s| matches!(s.part, Part::EdgeSensor(_) | Part::ReferenceSensor(_)))
            .map(|s| s.part)
            .collect();
        if buffered > 0 && sampled.len() > 1 {
            return Err(self.error_at(
                i,
                p.part,
                format!(
                    "buffers the sample times of its edge to fuse late frames of `{}`, but the edge has {} sampled \
                     sensors ({}), whose samples would share the buffer: sample only the camera",
                    p.name,
                    sampled.len(),
                    sampled.iter().map(|s| s.to_string()).collect::<Vec<_>>().join(", ")
                ),
            ));
        }
        Ok(())
    }

    /// A message read is published by every node the agent may receive it from.
    fn check_message_read(
        &self,
        i: usize,
        p: &Port,
        pairs_checked: &HashSet<(KindId, KindId, bool)>,
    ) -> Result<(), SpecError> {
        for e in self.agent_edges[i].clone() {
            let edge = &self.edges[e];
            if pairs_checked.contains(&(self.kind(i), self.kind(edge.sender), edge.reference)) {
                continue;
            }
            let applies = p.from.includes(edge.reference) && p.part.sees_edge(edge.reference);
            if !applies || !self.writers(edge.sender, Bus::Message, &p.name).is_empty() {
                continue;
            }
            let published: Vec<String> = self.ports[edge.sender]
                .iter()
                .filter(|q| q.bus == Bus::Message && q.access == Access::Write)
                .map(|q| q.name.clone())
                .collect();
            let sender = if edge.reference { "reference" } else { "agent" };
            return Err(self.error_at(
                i,
                p.part,
                format!(
                    "reads `{}` from the nodes it receives from, but {sender} `{}` does not publish it (it publishes {}){}",
                    p.name,
                    self.node_name(edge.sender),
                    if published.is_empty() { "nothing".into() } else { list(&published) },
                    Self::providers(Bus::Message, &p.name)
                ),
            ));
        }
        Ok(())
    }
}
