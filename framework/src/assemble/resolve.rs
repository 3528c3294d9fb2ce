//! Resolving templates: each agent's parts, from the agent itself or from the template it names,
//! each with where it was written (for errors) and an identity (for sharing built parts).

use super::parts::{PartSpecs, Slot};
use super::report::Reporter;
use crate::build::Part;
use crate::error::SpecError;
use crate::graph::list;
use crate::plant::PlantSpec;
use crate::spec::{AgentSpec, NetworkSpec};

/// Where a part's spec is written: in agent `i` itself or in template `t` (each with its name
/// and its index: the agents' order, the templates' sorted order).
#[derive(Clone, Copy, Debug)]
pub(super) enum Source<'s> {
    Agent(&'s str, usize),
    Template(&'s str, usize),
}

impl Source<'_> {
    /// `agents `a`.field`, or `templates `t`.field (used by agents ...)` with every agent that
    /// takes the part of `slot` from the template.
    pub(super) fn describe(&self, agent: &str, field: &str, resolved: &[Resolved<'_>], slot: Slot) -> String {
        match self {
            Source::Agent(..) => format!("agents `{agent}`.{field}"),
            Source::Template(t, _) => format!("templates `{t}`.{field} ({})", template_users(resolved, t, slot)),
        }
    }

    /// The quoted keys that find the place in the text.
    pub(super) fn anchors(&self) -> Vec<String> {
        match self {
            Source::Agent(name, _) => vec!["agents".into(), format!("\"{name}\"")],
            Source::Template(t, _) => vec!["templates".into(), format!("\"{t}\"")],
        }
    }
}

/// The parts of one agent, each with where it was written.
pub(super) struct Resolved<'s> {
    pub(super) spec: &'s AgentSpec,
    /// The agent's index.
    pub(super) index: usize,
    /// Where the part of each slot was written (`None`: not given).
    pub(super) sources: [Option<Source<'s>>; Slot::COUNT],
    /// The plant's spec: every agent has one.
    pub(super) plant: &'s dyn PlantSpec,
    /// The specs of its parts (the plant's among them).
    pub(super) specs: PartSpecs<'s>,
}

/// The identity of an agent's part specs: agents with equal keys share their built parts. A
/// part written in a template is the template's (by index), one written in an agent the agent's;
/// a reference link is always the agent's own.
#[derive(Clone, Copy, PartialEq, Eq, Hash)]
pub(super) struct KindKey {
    parts: [Option<(bool, usize)>; Slot::COUNT],
    reference_link: Option<usize>,
}

impl<'s> Resolved<'s> {
    /// Where the part of `slot` is written, or would be: the agent, if nobody gives it.
    pub(super) fn source(&self, slot: Slot) -> Source<'s> {
        self.sources[slot as usize].unwrap_or(Source::Agent(&self.spec.name, self.index))
    }

    pub(super) fn kind_key(&self) -> KindKey {
        KindKey {
            parts: self.sources.map(|s| match s? {
                Source::Agent(_, i) => Some((false, i)),
                Source::Template(_, t) => Some((true, t)),
            }),
            reference_link: self.spec.reference.as_ref().map(|_| self.index),
        }
    }
}

/// Each agent's parts: its own, else its template's. Every agent has a plant.
pub(super) fn resolve_templates<'s>(
    spec: &'s NetworkSpec,
    report: &Reporter<'_>,
) -> Result<Vec<Resolved<'s>>, SpecError> {
    let mut out = Vec::new();
    for (index, a) in spec.agents.iter().enumerate() {
        let template = match &a.template {
            None => None,
            Some(t) => {
                let Some(k) = spec.templates.keys().position(|name| name == t) else {
                    let names: Vec<String> = spec.templates.keys().cloned().collect();
                    return Err(report.invalid(
                        format!("agents `{}`.template", a.name),
                        format!(
                            "names `{t}`, which is not a template; the templates are {}",
                            if names.is_empty() { "none".into() } else { list(&names) }
                        ),
                        &["agents".into(), format!("\"{}\"", a.name)],
                        "template",
                    ));
                };
                Some((t.as_str(), k, &spec.templates[t]))
            }
        };
        let own = PartSpecs::of_agent(a);
        let from_template = template.map(|(_, _, t)| PartSpecs::of_template(t)).unwrap_or_default();
        let sources = Slot::ALL.map(|slot| {
            if own.has(slot) {
                Some(Source::Agent(&a.name, index))
            } else if from_template.has(slot) {
                template.map(|(t, k, _)| Source::Template(t, k))
            } else {
                None
            }
        });
        let specs = own.or(from_template);
        let Some(plant) = specs.plant else {
            return Err(report.invalid(
                format!("agents `{}`.plant", a.name),
                "the agent has no plant: give it a `plant`, or a `template` that has one",
                &["agents".into(), format!("\"{}\"", a.name)],
                "",
            ));
        };
        out.push(Resolved { spec: a, index, sources, plant, specs });
    }
    Ok(out)
}

/// "used by agent `a`" or "used by agents `a`, `b` and 3 more": the agents that take the part of
/// `slot` from template `t`.
fn template_users(resolved: &[Resolved<'_>], t: &str, slot: Slot) -> String {
    let names: Vec<String> = resolved
        .iter()
        .filter(|r| matches!(r.sources[slot as usize], Some(Source::Template(u, _)) if u == t))
        .map(|r| r.spec.name.clone())
        .collect();
    match names.len() {
        0 => "used by no agent".into(),
        1 => format!("used by agent `{}`", names[0]),
        _ => format!("used by agents {}", list(&names)),
    }
}

/// Where agent `i`'s part is written, in words (with its plugin), and the anchors that find it in
/// the text: the template it comes from, with all the agents that use it, or the agent.
pub(super) fn part_place(resolved: &[Resolved<'_>], i: usize, part: Part, plugin: &str) -> (String, Vec<String>) {
    let res = &resolved[i];
    let field = format!("{part} ({plugin})");
    match Slot::of(part) {
        Some(slot) => {
            let src = res.source(slot);
            (src.describe(&res.spec.name, &field, resolved, slot), src.anchors())
        }
        None => (format!("agents `{}`.{field}", res.spec.name), Source::Agent(&res.spec.name, i).anchors()),
    }
}
