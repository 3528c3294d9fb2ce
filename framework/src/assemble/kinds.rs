//! Building the parts: each reference, and each agent kind (the parts of every agent that has
//! the same part specs, built once and shared).

use std::collections::{HashMap, HashSet};

use super::parts::Slot;
use super::report::Reporter;
use super::resolve::{Resolved, Source};
use crate::build::{BuildContext, Part, Port, World};
use crate::error::{BuildError, SpecError};
use crate::model::AgentKind;
use crate::plant::Plant;
use crate::reference::Reference;
use crate::signal::SignalLayouts;
use crate::spec::{AgentSpec, NetworkSpec};

/// The references, in the order of their names, with the ports each declared.
pub(super) fn build_references(
    spec: &NetworkSpec,
    world: &World,
    layouts: &mut SignalLayouts,
    report: &Reporter<'_>,
) -> Result<(Vec<Box<dyn Reference>>, Vec<Vec<Port>>), SpecError> {
    let mut ports: Vec<Vec<Port>> = vec![Vec::new(); spec.references.len()];
    let mut references = Vec::with_capacity(spec.references.len());
    for (r, (name, rspec)) in spec.references.iter().enumerate() {
        let mut ctx = BuildContext::new(name, Part::Reference, world, None, layouts, &mut ports[r]);
        let built = rspec.build(&mut ctx).map_err(|e| {
            report.build(
                format!("references `{name}` ({})", rspec.typetag_name()),
                &["references".into(), format!("\"{name}\"")],
                e,
            )
        })?;
        references.push(built);
    }
    Ok((references, ports))
}

/// One kind per distinct set of part specs (the agents of one template share theirs), and the
/// kind of each agent.
pub(super) fn build_kinds(
    resolved: &[Resolved<'_>],
    world: &World,
    layouts: &mut SignalLayouts,
    report: &Reporter<'_>,
) -> Result<(Vec<AgentKind>, Vec<u32>), SpecError> {
    let mut kinds: Vec<AgentKind> = Vec::new();
    let mut kind_of_key = HashMap::new();
    let mut agent_kind = Vec::with_capacity(resolved.len());
    for res in resolved {
        let k = match kind_of_key.get(&res.kind_key()) {
            Some(&k) => k,
            None => {
                kinds.push(build_kind(res, resolved, world, layouts, report)?);
                let k = (kinds.len() - 1) as u32;
                kind_of_key.insert(res.kind_key(), k);
                k
            }
        };
        agent_kind.push(k);
    }
    Ok((kinds, agent_kind))
}

/// Builds the templates that no agent uses (with a plant), on signal layouts of their own, so
/// that a bad value in one is an error now rather than when an agent first uses it.
pub(super) fn build_unused_templates(
    spec: &NetworkSpec,
    resolved: &[Resolved<'_>],
    world: &World,
    report: &Reporter<'_>,
) -> Result<(), SpecError> {
    let used: HashSet<&str> = spec.agents.iter().filter_map(|a| a.template.as_deref()).collect();
    for (index, (t, parts)) in spec.templates.iter().enumerate() {
        let (false, Some(plant)) = (used.contains(t.as_str()), parts.plant.as_deref()) else {
            continue;
        };
        let nobody = AgentSpec::of_template(String::new(), t, Default::default());
        let res = Resolved {
            spec: &nobody,
            index: usize::MAX,
            sources: [Some(Source::Template(t, index)); Slot::COUNT],
            plant,
            specs: super::parts::PartSpecs::of_template(parts),
        };
        build_kind(&res, resolved, world, &mut SignalLayouts::default(), report)?;
    }
    Ok(())
}

/// Builds the parts of an agent (and of every agent with the same specs): the plant first,
/// then the parts that may look at it, from the inner loop back to the sensors.
fn build_kind(
    res: &Resolved<'_>,
    resolved: &[Resolved<'_>],
    world: &World,
    layouts: &mut SignalLayouts,
    report: &Reporter<'_>,
) -> Result<AgentKind, SpecError> {
    let name = res.spec.name.as_str();
    let mut ports = Vec::new();
    let ctx_err = |slot: Slot, plugin: &str, e: BuildError| {
        let src = res.source(slot);
        let mut anchors = src.anchors();
        anchors.push(slot.field().to_string());
        report.build(src.describe(name, &format!("{} ({plugin})", slot.field()), resolved, slot), &anchors, e)
    };
    let (specs, plant_spec) = (res.specs, res.plant);
    let plant: Box<dyn Plant> = {
        let mut ctx = BuildContext::new(name, Part::Plant, world, None, layouts, &mut ports);
        plant_spec.build(&mut ctx).map_err(|e| ctx_err(Slot::Plant, plant_spec.typetag_name(), e))?
    };
    let p: &dyn Plant = plant.as_ref();
    let mut names = vec![(Part::Plant, plant_spec.typetag_name())];
    macro_rules! build_one {
        ($slot:expr, $part:expr, $spec:expr) => {{
            match $spec {
                None => None,
                Some(s) => {
                    let mut ctx = BuildContext::new(name, $part, world, Some(p), layouts, &mut ports);
                    names.push(($part, s.typetag_name()));
                    Some(s.build(&mut ctx).map_err(|e| ctx_err($slot, s.typetag_name(), e))?)
                }
            }
        }};
    }
    macro_rules! build_list {
        ($slot:expr, $part:ident, $specs:expr) => {{
            let mut out = Vec::new();
            for (idx, s) in $specs.iter().enumerate() {
                let mut ctx = BuildContext::new(name, Part::$part(idx), world, Some(p), layouts, &mut ports);
                names.push((Part::$part(idx), s.typetag_name()));
                out.push(s.build(&mut ctx).map_err(|e| ctx_err($slot, s.typetag_name(), e))?);
            }
            out
        }};
    }
    let inner_loop = build_one!(Slot::InnerLoop, Part::InnerLoop, specs.inner_loop);
    let protocol = build_one!(Slot::Protocol, Part::Protocol, specs.protocol);
    let link = res.spec.reference.as_ref();
    let reference_observer =
        build_one!(Slot::Observer, Part::ReferenceObserver, link.and_then(|l| l.observer.as_deref()));
    let edge_observer = build_one!(Slot::Observer, Part::EdgeObserver, specs.observer);
    let reference_sensors =
        build_list!(Slot::EdgeSensors, ReferenceSensor, link.map(|l| l.sensors.as_slice()).unwrap_or(&[]));
    let edge_sensors = build_list!(Slot::EdgeSensors, EdgeSensor, specs.edge_sensors.unwrap_or(&[]));
    let agent_observer = build_one!(Slot::AgentObserver, Part::AgentObserver, specs.agent_observer);
    let sensors = build_list!(Slot::Sensors, Sensor, specs.sensors.unwrap_or(&[]));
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
