//! Agent kinds: the parts shared by the agents built from the same specs, and where each agent
//! keeps its numbers.

use std::ops::Range;

use super::edge::Edge;
use crate::build::{Access, Part, Port};
use crate::inner_loop::InnerLoop;
use crate::observer::{AgentObserver, EdgeObserver};
use crate::plant::Plant;
use crate::protocol::Protocol;
use crate::sensor::{EdgeSensor, Sensor};
use crate::signal::Bus;

/// The parts shared by the agents built from the same specs, and the lengths of their states.
pub(crate) struct AgentKind {
    pub plant: Box<dyn Plant>,
    pub sensors: Vec<Box<dyn Sensor>>,
    pub agent_observer: Option<Box<dyn AgentObserver>>,
    pub edge_sensors: Vec<Box<dyn EdgeSensor>>,
    pub edge_observer: Option<Box<dyn EdgeObserver>>,
    pub reference_sensors: Vec<Box<dyn EdgeSensor>>,
    pub reference_observer: Option<Box<dyn EdgeObserver>>,
    pub protocol: Option<Box<dyn Protocol>>,
    pub inner_loop: Option<Box<dyn InnerLoop>>,
    /// The plugin (typetag) name of each part, in the order they are built.
    pub names: Vec<(Part, &'static str)>,
    /// Every signal use the parts declared.
    pub ports: Vec<Port>,
    /// Where each part's state lies in an agent's block, and how long an edge observer's is.
    pub plant_x: Range<usize>,
    pub agent_observer_x: Range<usize>,
    pub protocol_x: Range<usize>,
    pub inner_loop_x: Range<usize>,
    pub edge_observer_len: usize,
    pub reference_observer_len: usize,
}

impl AgentKind {
    /// The observer that runs on an edge of this kind of agent, if any.
    pub fn observer_for(&self, edge: &Edge) -> Option<&dyn EdgeObserver> {
        if edge.reference { self.reference_observer.as_deref() } else { self.edge_observer.as_deref() }
    }

    /// The sensors on an edge of this kind of agent.
    pub fn sensors_for(&self, edge: &Edge) -> &[Box<dyn EdgeSensor>] {
        if edge.reference { &self.reference_sensors } else { &self.edge_sensors }
    }

    /// The first part of this kind written for `f64` alone (no lane form: in lanes it runs one
    /// lane at a time, [`crate::by_lane`]), if any.
    pub fn part_without_lanes(&self) -> Option<Part> {
        self.first_part_without(Form::Lanes)
    }

    /// The first part of this kind without a dual form (whose outputs would carry no
    /// derivative in a sensitivity run), if any.
    pub fn part_without_duals(&self) -> Option<Part> {
        self.first_part_without(Form::Duals)
    }

    fn first_part_without(&self, form: Form) -> Option<Part> {
        macro_rules! lacks {
            ($part:expr) => {
                match form {
                    Form::Lanes => $part.in_lanes().is_none(),
                    Form::Duals => $part.in_duals().is_none(),
                }
            };
        }
        let sensors = |list: &[Box<dyn Sensor>]| list.iter().position(|s| lacks!(s));
        let edge_sensors = |list: &[Box<dyn EdgeSensor>]| list.iter().position(|s| lacks!(s));
        if lacks!(self.plant) {
            return Some(Part::Plant);
        }
        if let Some(k) = sensors(&self.sensors) {
            return Some(Part::Sensor(k));
        }
        if self.agent_observer.as_ref().is_some_and(|o| lacks!(o)) {
            return Some(Part::AgentObserver);
        }
        if let Some(k) = edge_sensors(&self.edge_sensors) {
            return Some(Part::EdgeSensor(k));
        }
        if self.edge_observer.as_ref().is_some_and(|o| lacks!(o)) {
            return Some(Part::EdgeObserver);
        }
        if let Some(k) = edge_sensors(&self.reference_sensors) {
            return Some(Part::ReferenceSensor(k));
        }
        if self.reference_observer.as_ref().is_some_and(|o| lacks!(o)) {
            return Some(Part::ReferenceObserver);
        }
        if self.protocol.as_ref().is_some_and(|p| lacks!(p)) {
            return Some(Part::Protocol);
        }
        if self.inner_loop.as_ref().is_some_and(|l| lacks!(l)) {
            return Some(Part::InnerLoop);
        }
        None
    }

    /// Whether the kind's parts write the agent-bus signal `name`.
    pub fn writes(&self, name: &str) -> bool {
        self.ports.iter().any(|p| p.bus == Bus::Agent && p.access == Access::Write && p.name == name)
    }
}

/// One agent: its kind, where its state block starts, and its edges (sorted by receiver).
#[derive(Clone, Debug)]
pub(crate) struct AgentSlot {
    pub kind: u32,
    pub x: usize,
    pub x_len: usize,
    pub edges: Range<usize>,
}

impl AgentSlot {
    /// The agent's block of x.
    pub fn block(&self) -> Range<usize> {
        self.x..self.x + self.x_len
    }

    /// A range local to the block, in x.
    pub fn at(&self, local: &Range<usize>) -> Range<usize> {
        self.x + local.start..self.x + local.end
    }
}

/// A form of a part over another scalar than `f64`.
#[derive(Clone, Copy)]
enum Form {
    /// Over four lanes (`in_lanes`).
    Lanes,
    /// Over dual numbers (`in_duals`).
    Duals,
}
