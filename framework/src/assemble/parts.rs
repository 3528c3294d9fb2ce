//! The parts an agent's spec may give, declared once.
//!
//! An agent (or the template it names) gives each of its parts or leaves it out; the table at
//! the bottom of this file lists them, with their spec field and the plugin trait of their
//! specs. From it come [`Slot`] (which part, by index, with its field's name), [`PartSpecs`]
//! (the specs of one agent, from the agent, its template or both) and the map from the
//! engine's [`Part`] to its slot. Adding a part kind to a spec is one line of that table, plus
//! its field in `AgentSpec` and `AgentParts` and what the engine does with it.

use crate::build::Part;
use crate::inner_loop::InnerLoopSpec;
use crate::observer::{AgentObserverSpec, ObserverSpec};
use crate::plant::PlantSpec;
use crate::protocol::ProtocolSpec;
use crate::sensor::{EdgeSensorSpec, SensorSpec};
use crate::spec::{AgentParts as AgentPartsSpec, AgentSpec};

macro_rules! agent_parts {
    ($($(#[$doc:meta])* $slot:ident => $field:ident: $ty:ty),* $(,)?) => {
        /// A part an agent's spec may give, by its place in a spec.
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
        pub(super) enum Slot {
            $($(#[$doc])* $slot),*
        }

        impl Slot {
            /// Every slot, in the order of a spec.
            pub(super) const ALL: [Slot; Slot::COUNT] = [$(Slot::$slot),*];
            /// How many slots there are.
            pub(super) const COUNT: usize = [$(stringify!($slot)),*].len();

            /// The spec field that gives the part.
            pub(super) fn field(self) -> &'static str {
                match self {
                    $(Slot::$slot => stringify!($field)),*
                }
            }
        }

        /// The spec of each part of an agent (`None`: not given).
        #[derive(Clone, Copy, Default)]
        pub(super) struct PartSpecs<'s> {
            $(pub(super) $field: Option<&'s $ty>),*
        }

        impl<'s> PartSpecs<'s> {
            /// The parts an agent gives itself.
            pub(super) fn of_agent(a: &'s AgentSpec) -> Self {
                PartSpecs { $($field: a.$field.as_deref()),* }
            }

            /// The parts a template gives.
            pub(super) fn of_template(t: &'s AgentPartsSpec) -> Self {
                PartSpecs { $($field: t.$field.as_deref()),* }
            }

            /// Each part from `self` if given, else from `fallback`.
            pub(super) fn or(self, fallback: PartSpecs<'s>) -> Self {
                PartSpecs { $($field: self.$field.or(fallback.$field)),* }
            }

            /// Whether the part of `slot` is given.
            pub(super) fn has(&self, slot: Slot) -> bool {
                match slot {
                    $(Slot::$slot => self.$field.is_some()),*
                }
            }
        }
    };
}

agent_parts! {
    /// `plant`: the vehicle's dynamics.
    Plant => plant: dyn PlantSpec,
    /// `sensors`: on-board sensors.
    Sensors => sensors: [Box<dyn SensorSpec>],
    /// `agent_observer`: the agent's own observer.
    AgentObserver => agent_observer: dyn AgentObserverSpec,
    /// `edge_sensors`: sensors on the edges from other agents.
    EdgeSensors => edge_sensors: [Box<dyn EdgeSensorSpec>],
    /// `observer`: the observer of each edge from another agent.
    Observer => observer: dyn ObserverSpec,
    /// `protocol`: the consensus law.
    Protocol => protocol: dyn ProtocolSpec,
    /// `inner_loop`: from the virtual input to the plant's inputs.
    InnerLoop => inner_loop: dyn InnerLoopSpec,
}

impl Slot {
    /// The slot whose spec builds `part` (`None` for the parts of an agent's reference link,
    /// which is always the agent's own, and for the engine's and references' parts).
    pub(super) fn of(part: Part) -> Option<Slot> {
        match part {
            Part::Plant => Some(Slot::Plant),
            Part::Sensor(_) => Some(Slot::Sensors),
            Part::AgentObserver => Some(Slot::AgentObserver),
            Part::EdgeSensor(_) => Some(Slot::EdgeSensors),
            Part::EdgeObserver => Some(Slot::Observer),
            Part::Protocol => Some(Slot::Protocol),
            Part::InnerLoop => Some(Slot::InnerLoop),
            Part::ReferenceSensor(_) | Part::ReferenceObserver | Part::Engine | Part::Reference => None,
        }
    }
}

/// The word of a spec that leads to `part`: its slot's field, or `reference` for the parts of
/// the reference link.
pub(super) fn part_token(part: Part) -> &'static str {
    match (Slot::of(part), part) {
        (Some(slot), _) => slot.field(),
        (None, Part::ReferenceSensor(_) | Part::ReferenceObserver) => "reference",
        (None, _) => "",
    }
}
