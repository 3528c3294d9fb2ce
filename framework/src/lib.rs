//! # cohort
//!
//! A framework for multi-agent control systems: agents made of a plant, sensors, observers, a
//! consensus protocol and an inner loop, connected by a switching directed communication graph,
//! written in a RON spec, assembled once and integrated with fixed-step RK4 (or adaptive
//! Dormand–Prince 5(4)).
//!
//! The framework knows nothing of any particular vehicle or law: those are plugins (see the
//! `cohort-plugins` crate for the paper's), registered with [`plugin`] (`#[cohort::plugin("Name")]`) and named in the spec.
//!
//! | module | what it holds |
//! |---|---|
//! | [`plant`], [`sensor`], [`observer`], [`protocol`], [`inner_loop`], [`reference`](mod@reference) | the part kinds: a spec trait (typetag) and the runtime trait it builds |
//! | [`schedule`], [`graph`], [`formation`] | the graph as a function of time (petgraph), and the desired offsets |
//! | [`signal`], [`build`], [`contract`], [`capability`] | how parts declare and exchange signals, the contracts plugins register, and what a plant's model offers the laws around it |
//! | [`spec`] | the RON spec and its loading |
//! | [`model`], [`assemble`] | the assembled network (immutable, shared by its runs) and the pipeline that builds it from a spec |
//! | [`run`] | the state of one run, its evaluation (the evaluation order, threads, switching), and the view recorders get |
//! | [`integrate`], [`simulate`], [`budget`] | RK4, adaptive Dormand–Prince 5(4) and the run loop (switching, sampling, checks, interrupts); a run's cost estimated before it starts |
//! | [`record`] | CSV files and the summary |
//!
//! A minimal run:
//!
//! ```no_run
//! use cohort::prelude::*;
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! let loaded = load_spec("specs/paper_section5.ron")?;
//! let model = Model::assemble(&loaded)?;
//! let mut sim = Simulation::new(model, loaded.spec.time.clone());
//! let mut csv = CsvRecorder::new("runs/example");
//! sim.run(&mut [&mut csv], |_t| {})?;
//! # Ok(()) }
//! ```

// The expansion of `#[cohort::plugin]` names `::cohort`, in this crate's own tests too.
extern crate self as cohort;

pub use cohort_macros::plugin;

/// What the expansion of [`plugin`] names; not an API.
#[doc(hidden)]
pub mod __private {
    pub use crate::contract::ContractScope;
    pub use inventory;
    pub use schemars;
    pub use typetag;
}

pub mod angle;
pub mod assemble;
pub mod body;
pub mod budget;
pub mod build;
pub mod bus;
pub mod by_lane;
pub mod capability;
pub mod cell_grid;
pub mod clock;
pub mod contract;
pub mod error;
pub mod formation;
pub mod graph;
pub mod harness;
pub mod inner_loop;
pub mod integrate;
pub mod lane;
pub mod link;
pub mod math;
pub mod medium;
pub mod metric;
pub mod model;
pub mod observer;
pub mod parameter;
pub mod plant;
pub mod plugin_kind;
pub mod preflight;
pub mod protocol;
pub mod random;
pub mod record;
pub mod reference;
pub mod registry;
pub mod run;
pub mod run_outcome;
pub mod schedule;
pub mod sensitivity;
pub mod sensor;
pub mod signal;
pub mod signal_use;
pub mod simulate;
pub mod spec;
pub mod spec_language;
pub mod sweep;
pub mod visual;

/// The names a plugin or a driver usually needs.
pub mod prelude {
    pub use crate::body::BodyState;
    pub use crate::build::{Access, BuildContext, Part, Senders, ServedRead, World};
    pub use crate::bus::{AgentBus, Bus, BusBuffer, EdgeBus, MessageBus};
    pub use crate::capability::{Capabilities, Capability};
    pub use crate::clock::SampleClock;
    pub use crate::contract::SignalUse;
    pub use crate::error::{
        BuildError, RunError, SpecError, ensure_all_finite, ensure_finite, ensure_non_negative, ensure_positive,
    };
    pub use crate::formation::{Formation, FormationSpec};
    pub use crate::graph::{CommGraph, GraphSpec};
    pub use crate::inner_loop::{InnerLoop, InnerLoopIo, InnerLoopSpec};
    pub use crate::integrate::{OdeSystem, Rk4};
    pub use crate::metric::{Metric, Reduction};
    pub use crate::model::Model;
    pub use crate::observer::{
        AgentObserver, AgentObserverSpec, EdgeIo, EdgeObserver, InactiveEdgePolicy, ObserverSpec, UpdateEvent,
    };
    pub use crate::plant::{InitialCondition, Plant, PlantSpec};
    pub use crate::protocol::{Neighbor, Neighbors, Protocol, ProtocolIo, ProtocolSpec};
    pub use crate::record::{CsvRecorder, Recorder, Summary, SummaryRecorder, TableFormat, TableRecorder};
    pub use crate::reference::{Reference, ReferenceSpec};
    pub use crate::run::{RunState, RunView, Threads};
    pub use crate::schedule::{GraphSchedule, ScheduleSpec};
    pub use crate::sensor::{EdgeSensor, EdgeSensorSpec, MeasureContext, Sensor, SensorSpec};
    pub use crate::signal::{MessageView, Role, Signal, SignalValue, SliceSignal};
    pub use crate::simulate::{RunStats, Simulation};
    pub use crate::spec::{LoadedSpec, NetworkSpec, load_spec, parse_spec};
}
