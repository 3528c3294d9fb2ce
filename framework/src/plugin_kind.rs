//! The kinds of plugins: which spec trait a plugin implements, and where a spec writes it.
//!
//! Its own file so that what names a kind (an error, the registry, a contract) needs nothing else.

use std::fmt;

/// The kinds of plugins.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Kind {
    /// [`crate::plant::PlantSpec`]
    Plant,
    /// [`crate::sensor::SensorSpec`]
    Sensor,
    /// [`crate::sensor::EdgeSensorSpec`]
    EdgeSensor,
    /// [`crate::observer::AgentObserverSpec`]
    AgentObserver,
    /// [`crate::observer::ObserverSpec`]
    Observer,
    /// [`crate::protocol::ProtocolSpec`]
    Protocol,
    /// [`crate::inner_loop::InnerLoopSpec`]
    InnerLoop,
    /// [`crate::reference::ReferenceSpec`]
    Reference,
    /// [`crate::schedule::ScheduleSpec`]
    Schedule,
    /// [`crate::formation::FormationSpec`]
    Formation,
}

impl Kind {
    /// Every kind, in the order of a spec.
    pub const ALL: [Kind; 10] = [
        Kind::Plant,
        Kind::Sensor,
        Kind::EdgeSensor,
        Kind::AgentObserver,
        Kind::Observer,
        Kind::Protocol,
        Kind::InnerLoop,
        Kind::Reference,
        Kind::Schedule,
        Kind::Formation,
    ];

    /// Where in a spec plugins of this kind are written.
    pub fn spec_field(self) -> &'static str {
        match self {
            Kind::Plant => "plant",
            Kind::Sensor => "sensors",
            Kind::EdgeSensor => "edge_sensors, reference.sensors",
            Kind::AgentObserver => "agent_observer",
            Kind::Observer => "observer, reference.observer",
            Kind::Protocol => "protocol",
            Kind::InnerLoop => "inner_loop",
            Kind::Reference => "references",
            Kind::Schedule => "topology.schedule",
            Kind::Formation => "formation",
        }
    }
}

impl fmt::Display for Kind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Kind::Plant => "plants",
            Kind::Sensor => "sensors",
            Kind::EdgeSensor => "edge sensors",
            Kind::AgentObserver => "agent observers",
            Kind::Observer => "edge observers",
            Kind::Protocol => "protocols",
            Kind::InnerLoop => "inner loops",
            Kind::Reference => "references",
            Kind::Schedule => "graph schedules",
            Kind::Formation => "formations",
        })
    }
}
