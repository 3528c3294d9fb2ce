//! Assembling a model from a spec, as a pipeline of small stages, each in its own file:
//!
//! ```text
//!  LoadedSpec ─ check ─ resolve ─ schedule, formation ─ edges ─ engine signals ─ references,
//!  (parsed:     names,   templates   (their plugins'     (union,   (formation       kinds
//!   numbers     times,   → each       build)              slots,    offsets,         (build every
//!   valid by    initial  agent's                          links)    link age/loss)   part once
//!   type)       states   parts                                                       per kind)
//!        ─ wiring ─ layout ─ Model
//!          (every    (state vector, x0 of the plants, topologies, clocks,
//!           read     packing of input-derived messages, link model)
//!           written)
//! ```
//!
//! Each stage returns what it established in a type ([`check::Checked`], [`resolve::Resolved`],
//! [`edges::Edges`], …) for the next to use, and every error says where in the spec it is
//! ([`report::Reporter`]).

mod check;
mod edges;
mod engine_signals;
mod kinds;
mod layout;
mod parts;
mod report;
mod resolve;
mod wiring;

use crate::build::Part;
use crate::error::SpecError;
use crate::model::Model;
use crate::run::links::LinkModel;
use crate::schedule::Outline;
use crate::signal::SignalLayouts;
use crate::spec::LoadedSpec;

use self::edges::Edges;
use self::report::Reporter;
use self::wiring::Wiring;

impl Model {
    /// Assembles a model from a parsed spec, or says what is wrong with it and where.
    pub fn assemble(loaded: &LoadedSpec) -> Result<Model, SpecError> {
        let spec = &loaded.spec;
        let report = Reporter { loaded };
        let checked = check::check(loaded, &report)?;
        let resolved = resolve::resolve_templates(spec, &report)?;
        let leaders = checked.leaders();
        let n = checked.agent_names.len();
        let world = &checked.world;

        // the schedule and the formation
        let outline =
            Outline { agents: &checked.agent_names, leaders: &leaders, duration: spec.time.duration, seed: world.seed };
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

        // the edges and what the engine writes on them
        let mut edges = Edges::of(spec, &checked, schedule.as_ref());
        let mut layouts = SignalLayouts::default();
        let formation_signal = engine_signals::declare_formation(formation.as_deref(), &mut layouts, &report)?;
        let edge_links = edges::edge_links(spec, &checked, &edges, &report)?;
        let link_signals =
            engine_signals::declare_link_signals(&spec.topology.link, &edge_links, &mut layouts, &report)?;

        // every part, built once per kind
        let (references, reference_ports) = kinds::build_references(spec, world, &mut layouts, &report)?;
        let (kinds, agent_kind) = kinds::build_kinds(&resolved, world, &mut layouts, &report)?;
        let update_marks = engine_signals::declare_update_marks(&kinds, &mut layouts);
        kinds::build_unused_templates(spec, &resolved, world, &report)?;
        {
            let mut ports: Vec<&[crate::build::Port]> =
                agent_kind.iter().map(|&k| kinds[k as usize].ports.as_slice()).collect();
            ports.extend(reference_ports.iter().map(Vec::as_slice));
            let kind_of =
                agent_kind.iter().map(|&k| k as usize).chain(kinds.len()..kinds.len() + reference_ports.len());
            let place = |i: usize, part: Part| {
                let names = &kinds[agent_kind[i] as usize].names;
                let plugin = names.iter().find(|(p, _)| *p == part).map_or("", |(_, name)| *name);
                resolve::part_place(&resolved, i, part, plugin)
            };
            Wiring {
                agents: &checked.agent_names,
                references: &checked.reference_names,
                ports,
                kind_of: kind_of.collect(),
                edges: &edges.edges,
                agent_edges: &edges.agent_edges,
                place: &place,
                report: &report,
            }
            .check()?;
        }

        // the layout of the run
        let state = layout::lay_out_state(&kinds, &agent_kind, &mut edges);
        let plant_x0 = layout::plant_initial_states(&kinds, &state, &resolved, &report)?;
        let dynamic = schedule.possible_edges().is_some() || edges.slots;
        let topologies = layout::compile_topologies(spec, &checked, schedule.as_ref(), &edges, dynamic, &report)?;
        let packing = layout::input_packing(&layouts);
        let links = match link_signals {
            None => None,
            Some(_) => {
                let ends = crate::run::state_edge_ends(&edges.edges);
                let ms = layouts.message.stride();
                Some(
                    LinkModel::new(&spec.topology.link, &edge_links, &ends, n, ms, packing.len, spec.time.step)
                        .map_err(|m| report.invalid("topology.link", m, &["topology".into()], "link"))?,
                )
            }
        };
        let unfelt_media = world.media.unfelt();
        Ok(Model {
            unfelt_media,
            agent_names: checked.agent_names,
            reference_names: checked.reference_names,
            clocks: layout::sample_clocks(&kinds),
            kinds,
            largest_block: state.agents.iter().map(|a| a.x_len).max().unwrap_or(0),
            agents: state.agents,
            references,
            reference_ports,
            edges: edges.edges,
            schedule,
            topologies,
            dynamic,
            slots: edges.slots,
            leaders,
            bounds: spec.bounds.clone(),
            reference_weight: edges.reference_weight,
            policy: spec.topology.inactive_edges,
            formation,
            formation_signal,
            layouts,
            state_dim: state.state_dim,
            plant_x0,
            seed: world.seed,
            links,
            link_signals,
            update_marks,
            input_index: packing.index,
            input_pairs: packing.pairs,
        })
    }
}
