//! Specs: a whole network written in RON, as the user writes it.
//!
//! A [`NetworkSpec`] is what the file says; [`crate::model::Model::assemble`] turns it into
//! a network that can run, or says precisely what is wrong. See `docs/spec-reference.md` and
//! `specs/paper_section5.ron` for a commented example.

mod load;
mod locate;
pub(crate) mod number;
mod text;

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

pub use load::{LoadedSpec, MAX_GROUP_SIZE, Origin, load_spec, parse_spec, parse_spec_with, text_error};
pub use locate::Locator;
pub use number::{Finite, InvalidNumber, NonNegative, Positive, PositiveOrInfinite, RelativeTolerance, finite_vector};
pub use text::{MAX_SPEC_BYTES, TextError, read_spec_text, spec_text_from_bytes};

use crate::formation::FormationSpec;
use crate::inner_loop::InnerLoopSpec;
use crate::medium::MediumSpec;
use crate::observer::{AgentObserverSpec, InactiveEdgePolicy, ObserverSpec};
use crate::plant::{InitialCondition, PlantSpec};
use crate::protocol::ProtocolSpec;
use crate::reference::ReferenceSpec;
use crate::schedule::ScheduleSpec;
use crate::sensor::{EdgeSensorSpec, SensorSpec};

/// A network, as written in a spec file.
#[derive(Debug, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct NetworkSpec {
    /// A name for the run (defaults to the file's stem).
    #[serde(default)]
    pub name: Option<String>,
    /// One line on what the scenario is.
    #[serde(default)]
    pub description: Option<String>,
    /// The seed of every random part of the run (a `RandomSwitching` schedule, say); a part
    /// with a seed of its own keeps it. A sweep writes each run's seed here.
    #[serde(default)]
    pub seed: Option<u64>,
    /// Step, duration and sampling.
    pub time: TimeSpec,
    /// Constants of the world.
    pub world: WorldSpec,
    /// Files whose templates and references this spec uses: each path is relative to the
    /// folder of this spec, or absolute (a crate outside cohort's repository includes cohort's
    /// `specs/parts/paper_vehicles.ron` by its absolute path, or by a path relative to its
    /// spec). An included file holds only `templates` and `references` and includes nothing; a
    /// name defined twice is an error.
    #[serde(default)]
    pub include: Vec<String>,
    /// Parts shared by several agents, by template name.
    #[serde(default)]
    pub templates: BTreeMap<String, AgentParts>,
    /// Reference trajectories (virtual leaders), by name.
    #[schemars(schema_with = "crate::registry::plugin_map")]
    #[serde(default)]
    pub references: BTreeMap<String, Box<dyn ReferenceSpec>>,
    /// The agents, in order: their index is their number in the graph.
    pub agents: Vec<AgentSpec>,
    /// Groups of agents of one template, appended to `agents` in order.
    #[serde(default)]
    pub groups: Vec<GroupSpec>,
    /// The desired formation (offsets p_i); none means every offset is zero.
    #[schemars(schema_with = "crate::registry::plugin_field")]
    #[serde(default)]
    pub formation: Option<Box<dyn FormationSpec>>,
    /// The communication graphs over time, and what observers of inactive edges do.
    pub topology: TopologySpec,
    /// What the run's summary reports.
    #[serde(default)]
    pub report: ReportSpec,
    /// What the recording for the Rerun viewer holds.
    #[serde(default)]
    pub recording: RecordingSpec,
    /// Where a run stops as physically meaningless (checked at every sample).
    #[serde(default)]
    pub bounds: BoundsSpec,
}

/// The bounds past which a run is physically meaningless and stops with an error (as it does
/// when a number becomes NaN), checked on every node's pose and every recorded signal at each
/// sample. The defaults are far beyond any vehicle's: they catch a run gone wild (a thrust of
/// 1e18 N, a formation error of 1e12 m), not a demanding one.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct BoundsSpec {
    /// The largest distance from the origin, m.
    pub position: PositiveOrInfinite,
    /// The largest speed, m/s.
    pub speed: PositiveOrInfinite,
    /// The largest magnitude of any recorded signal (inputs, errors, estimates).
    pub signal: PositiveOrInfinite,
    /// Stop when a pitch reaches ±π/2, where roll-pitch-yaw angles are singular (T(η) of the
    /// paper's (4) is not defined there, so the model means nothing past it).
    pub stop_at_euler_singularity: bool,
}

impl Default for BoundsSpec {
    fn default() -> Self {
        BoundsSpec {
            position: const { PositiveOrInfinite::of(1e7) },
            speed: const { PositiveOrInfinite::of(1e5) },
            signal: const { PositiveOrInfinite::of(1e12) },
            stop_at_euler_singularity: true,
        }
    }
}

/// The recording for the Rerun viewer (see `record::rerun`, behind the `rerun` feature).
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct RecordingSpec {
    /// The recording period, s (default: the spec's sample period). Any positive period works;
    /// the integrator lands on every recording time.
    pub period: Option<Positive>,
    /// The trails behind the agents.
    pub trail: TrailSpec,
    /// The time-series panels of the layout, in order.
    pub panels: Vec<Panel>,
    /// Above this many agents, the 3D view draws all agents as one batched entity and the
    /// plots show aggregates plus the first `max_series` agents.
    pub max_agent_entities: usize,
    /// The most agents (or edges) drawn one by one in a plot.
    pub max_series: usize,
    /// The length of the bearing rays drawn from each agent, m.
    pub bearing_length: NonNegative,
}

impl Default for RecordingSpec {
    fn default() -> Self {
        RecordingSpec {
            period: None,
            trail: TrailSpec::default(),
            panels: vec![Panel::Formation, Panel::Attitude, Panel::Ranges, Panel::Inputs, Panel::Graph],
            max_agent_entities: 50,
            max_series: 12,
            bearing_length: const { NonNegative::of(2.0) },
        }
    }
}

/// Trails: the path of each agent over the last `length` seconds, one point every `period`.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct TrailSpec {
    /// How far back the trail reaches, s (0: no trail).
    pub length: NonNegative,
    /// The time between trail points (and trail updates), s.
    pub period: f64,
}

impl Default for TrailSpec {
    fn default() -> Self {
        TrailSpec { length: const { NonNegative::of(10.0) }, period: 0.1 }
    }
}

/// A time-series panel of the recording's layout.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq, Eq, schemars::JsonSchema)]
pub enum Panel {
    /// |ξ_i − ξ_id| per agent (the paper's Fig. 5).
    Formation,
    /// Euler angles with their desired values, one tab per angle (Fig. 6).
    Attitude,
    /// Range estimates against true ranges per receiving agent, and their errors (Fig. 7).
    Ranges,
    /// The plants' inputs, one tab per input (Fig. 8).
    Inputs,
    /// The index of the active graph.
    Graph,
    /// Every other recorded signal, one tab per signal.
    Signals,
}

/// The time grid of a run.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct TimeSpec {
    /// The RK4 step, s (shortened where a switching or sampling time falls inside a step;
    /// under `DormandPrince` only the run's cost estimate uses it).
    pub step: f64,
    /// The simulated duration, s.
    pub duration: f64,
    /// The period at which outputs are recorded, s (t = 0 and the final time are recorded too).
    pub sample_period: f64,
    /// How the run integrates: fixed-step `Rk4` (the default) or the adaptive `DormandPrince`.
    #[serde(default, skip_serializing_if = "IntegratorSpec::is_rk4")]
    pub integrator: IntegratorSpec,
}

/// The integrator of a run. Either lands exactly on every switching and sampling time.
#[derive(Clone, Copy, Debug, Default, Serialize, Deserialize, PartialEq, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub enum IntegratorSpec {
    /// Classic fourth-order Runge–Kutta with fixed steps of `time.step`.
    #[default]
    Rk4,
    /// Adaptive Dormand–Prince 5(4) with error control: a step is accepted when the scaled RMS
    /// norm of its error estimate, over the state's components, with component i scaled by
    /// `atol + rtol·max(|x_i|, |x_new_i|)`, is at most 1. `time.step` is unused, except by the
    /// run's cost estimate (`--no-limits`).
    DormandPrince {
        /// Relative tolerance (0 ≤ rtol < 1).
        rtol: RelativeTolerance,
        /// Absolute tolerance (> 0), in the state's units.
        atol: Positive,
        /// The shortest step, s (default 1e-10 × duration): a step that would have to be
        /// shorter stops the run with an error.
        #[serde(default)]
        min_step: Option<Positive>,
        /// The longest step, s (default: no limit but the switching and sampling times).
        #[serde(default)]
        max_step: Option<Positive>,
        /// The first step, s (default: 0.01 ‖x(0)‖/‖F(0, x(0))‖ in the scaled norm, within the
        /// limits).
        #[serde(default)]
        initial_step: Option<Positive>,
    },
}

impl IntegratorSpec {
    /// Whether this is the default, `Rk4`.
    pub fn is_rk4(&self) -> bool {
        matches!(self, IntegratorSpec::Rk4)
    }

    /// The integrator's name, as a summary reports it.
    pub fn name(&self) -> &'static str {
        match self {
            IntegratorSpec::Rk4 => "Rk4",
            IntegratorSpec::DormandPrince { .. } => "DormandPrince",
        }
    }
}

/// Constants of the world.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct WorldSpec {
    /// Gravitational acceleration in the inertial frame, m/s².
    pub gravity: [Finite; 3],
    /// The fluids plants move through, by name (`{"water": (mean: (0.3, 0.0, 0.0))}`): a wind or
    /// a current, steady or with gusts. A plant names the one it is immersed in (the paper's
    /// vehicles: quadrotors in `"air"`, the AUV in `"water"`); a world that declares none has
    /// every fluid at rest. The engine only builds them; what a medium does to a plant is the
    /// plant's (a `SpatialVehicle` feels it through its linear drag D_ν). See
    /// `docs/imperfections.md`.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub media: BTreeMap<String, MediumSpec>,
}

/// The parts of an agent. In a template every part is optional; an agent takes each part from
/// its own spec if given there, else from its template.
#[derive(Debug, Default, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct AgentParts {
    /// The physical system.
    #[schemars(schema_with = "crate::registry::plugin_field")]
    #[serde(default)]
    pub plant: Option<Box<dyn PlantSpec>>,
    /// On-board sensors of the agent itself.
    #[schemars(schema_with = "crate::registry::plugin_list")]
    #[serde(default)]
    pub sensors: Option<Vec<Box<dyn SensorSpec>>>,
    /// An estimator of the agent's own quantities.
    #[schemars(schema_with = "crate::registry::plugin_field")]
    #[serde(default)]
    pub agent_observer: Option<Box<dyn AgentObserverSpec>>,
    /// Sensors on every edge from another agent.
    #[schemars(schema_with = "crate::registry::plugin_list")]
    #[serde(default)]
    pub edge_sensors: Option<Vec<Box<dyn EdgeSensorSpec>>>,
    /// The observer on every edge from another agent.
    #[schemars(schema_with = "crate::registry::plugin_field")]
    #[serde(default)]
    pub observer: Option<Box<dyn ObserverSpec>>,
    /// The consensus protocol.
    #[schemars(schema_with = "crate::registry::plugin_field")]
    #[serde(default)]
    pub protocol: Option<Box<dyn ProtocolSpec>>,
    /// The inner loop between the protocol and the plant.
    #[schemars(schema_with = "crate::registry::plugin_field")]
    #[serde(default)]
    pub inner_loop: Option<Box<dyn InnerLoopSpec>>,
}

/// One agent.
#[derive(Debug, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct AgentSpec {
    /// A unique name (`uav1`): letters, digits, `_` and `-`.
    pub name: String,
    /// The template the agent takes its parts from.
    #[serde(default)]
    pub template: Option<String>,
    /// The initial condition.
    #[serde(default)]
    pub initial: InitialCondition,
    /// The reference the agent follows, if it is a leader.
    #[serde(default)]
    pub reference: Option<ReferenceLinkSpec>,
    /// Overrides the template's plant.
    #[schemars(schema_with = "crate::registry::plugin_field")]
    #[serde(default)]
    pub plant: Option<Box<dyn PlantSpec>>,
    /// Overrides the template's sensors.
    #[schemars(schema_with = "crate::registry::plugin_list")]
    #[serde(default)]
    pub sensors: Option<Vec<Box<dyn SensorSpec>>>,
    /// Overrides the template's agent observer.
    #[schemars(schema_with = "crate::registry::plugin_field")]
    #[serde(default)]
    pub agent_observer: Option<Box<dyn AgentObserverSpec>>,
    /// Overrides the template's edge sensors.
    #[schemars(schema_with = "crate::registry::plugin_list")]
    #[serde(default)]
    pub edge_sensors: Option<Vec<Box<dyn EdgeSensorSpec>>>,
    /// Overrides the template's edge observer.
    #[schemars(schema_with = "crate::registry::plugin_field")]
    #[serde(default)]
    pub observer: Option<Box<dyn ObserverSpec>>,
    /// Overrides the template's protocol.
    #[schemars(schema_with = "crate::registry::plugin_field")]
    #[serde(default)]
    pub protocol: Option<Box<dyn ProtocolSpec>>,
    /// Overrides the template's inner loop.
    #[schemars(schema_with = "crate::registry::plugin_field")]
    #[serde(default)]
    pub inner_loop: Option<Box<dyn InnerLoopSpec>>,
}

impl AgentSpec {
    /// An agent that takes every part from a template.
    pub fn of_template(name: String, template: &str, initial: InitialCondition) -> AgentSpec {
        AgentSpec {
            name,
            template: Some(template.to_string()),
            initial,
            reference: None,
            plant: None,
            sensors: None,
            agent_observer: None,
            edge_sensors: None,
            observer: None,
            protocol: None,
            inner_loop: None,
        }
    }
}

/// What an included file may hold: templates and references.
#[derive(Debug, Default, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct IncludedSpec {
    /// Templates, as in a spec.
    #[serde(default)]
    pub templates: BTreeMap<String, AgentParts>,
    /// References, as in a spec.
    #[schemars(schema_with = "crate::registry::plugin_map")]
    #[serde(default)]
    pub references: BTreeMap<String, Box<dyn ReferenceSpec>>,
}

/// `count` agents of one template, named `prefix` followed by `first_index`, `first_index` + 1,
/// …, with the same initial condition but for their positions, which `layout` spreads from
/// `initial.position`.
#[derive(Debug, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct GroupSpec {
    /// The names' prefix (`q` gives q1, q2, …).
    pub prefix: String,
    /// The number of agents (at most 10 000).
    pub count: usize,
    /// The number of the first agent.
    #[serde(default)]
    pub first_index: usize,
    /// Their template.
    pub template: String,
    /// Their initial condition; its position is where `layout` starts from.
    #[serde(default)]
    pub initial: InitialCondition,
    /// Where the agents start.
    #[serde(default)]
    pub layout: GroupLayout,
}

/// Where the agents of a group start, relative to the group's `initial.position` c.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub enum GroupLayout {
    /// Rows of `columns` agents (0: a single row): agent k at c + (k mod columns) `step` +
    /// ⌊k / columns⌋ `row_step`, m.
    Grid {
        /// From one agent to the next in a row, m.
        #[serde(default)]
        step: [f64; 3],
        /// Agents per row (0: all in one row).
        #[serde(default)]
        columns: usize,
        /// From one row to the next, m.
        #[serde(default)]
        row_step: [f64; 3],
    },
    /// A horizontal circle around c: agent k at c + ρ (cos(φ_0 + kΔ), sin(φ_0 + kΔ), 0).
    Ring {
        /// ρ, m.
        radius: f64,
        /// φ_0, the first agent's angle, rad.
        #[serde(default)]
        phase: f64,
        /// Δ, the angle from one agent to the next, rad (default 2π / count).
        #[serde(default)]
        spacing: Option<f64>,
    },
}

impl Default for GroupLayout {
    fn default() -> Self {
        GroupLayout::Grid { step: [0.0; 3], columns: 0, row_step: [0.0; 3] }
    }
}

impl GroupLayout {
    /// Whether the layout's numbers are finite (a NaN step would put every agent nowhere).
    pub fn check(&self) -> Result<(), String> {
        let finite = match self {
            GroupLayout::Grid { step, row_step, .. } => step.iter().chain(row_step).all(|v| v.is_finite()),
            GroupLayout::Ring { radius, phase, spacing } => {
                radius.is_finite() && phase.is_finite() && spacing.is_none_or(f64::is_finite)
            }
        };
        if finite { Ok(()) } else { Err(format!("must hold finite numbers only (no NaN or inf), got {self:?}")) }
    }

    /// The displacement of agent k of `count` from the group's position.
    pub fn displacement(&self, k: usize, count: usize) -> [f64; 3] {
        match self {
            GroupLayout::Grid { step, columns, row_step } => {
                let columns = if *columns == 0 { count.max(1) } else { *columns };
                let (c, r) = ((k % columns) as f64, (k / columns) as f64);
                std::array::from_fn(|d| c * step[d] + r * row_step[d])
            }
            GroupLayout::Ring { radius, phase, spacing } => {
                let spacing = spacing.unwrap_or(std::f64::consts::TAU / count.max(1) as f64);
                let angle = phase + k as f64 * spacing;
                [radius * angle.cos(), radius * angle.sin(), 0.0]
            }
        }
    }
}

impl GroupSpec {
    /// The group's agents.
    pub fn expand(&self) -> Vec<AgentSpec> {
        (0..self.count)
            .map(|k| {
                let mut initial = self.initial.clone();
                let shift = self.layout.displacement(k, self.count);
                for (p, s) in initial.position.iter_mut().zip(shift) {
                    *p += s;
                }
                AgentSpec::of_template(format!("{}{}", self.prefix, self.first_index + k), &self.template, initial)
            })
            .collect()
    }
}

/// How a leader receives from its reference.
#[derive(Debug, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ReferenceLinkSpec {
    /// The reference's name (a key of `references`).
    pub name: String,
    /// a_i0 > 0, the weight of the edge from the reference in the agent's protocol (the
    /// agents' edges take theirs from the graphs: `("uav1", 0.5)` in `receives`).
    #[serde(default = "one")]
    pub weight: Positive,
    /// Sensors on the edge from the reference (for instance an exact relative position).
    #[schemars(schema_with = "crate::registry::plugin_list")]
    #[serde(default)]
    pub sensors: Vec<Box<dyn EdgeSensorSpec>>,
    /// An observer on the edge from the reference.
    #[schemars(schema_with = "crate::registry::plugin_field")]
    #[serde(default)]
    pub observer: Option<Box<dyn ObserverSpec>>,
}

fn one() -> Positive {
    const { Positive::of(1.0) }
}

/// The communication topology.
#[derive(Debug, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct TopologySpec {
    /// The graph as a function of time.
    #[schemars(schema_with = "crate::registry::plugin_field")]
    pub schedule: Box<dyn ScheduleSpec>,
    /// What the observers of edges outside the current graph do.
    #[serde(default)]
    pub inactive_edges: InactiveEdgePolicy,
    /// Accept graphs in which some agent cannot be reached from a leader (Assumption 1 of the
    /// paper fails); the run then reports the intervals where it fails. By default such a graph
    /// is an error (a state-dependent schedule's graphs are only reported).
    #[serde(default)]
    pub allow_unreachable: bool,
    /// How the messages of the edges between agents travel: a packet rate, delays, losses (see
    /// docs/imperfections.md). By default, ideally: every message at once, and the run is the
    /// same as without links.
    #[serde(default)]
    pub link: crate::link::LinkSpec,
    /// Links of particular edges, in place of `link` (their delay and loss; the packet rate is
    /// the network's): `[(agent: "uav2", neighbor: "uav1", delay: Constant(0.05))]`.
    #[serde(default)]
    pub edge_links: Vec<EdgeLinkSpec>,
}

/// The link of one edge agent ← neighbor.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct EdgeLinkSpec {
    /// The receiving agent.
    pub agent: String,
    /// The sending agent.
    pub neighbor: String,
    /// The delay of its packets.
    #[serde(default)]
    pub delay: crate::link::Delay,
    /// Which of its packets are lost.
    #[serde(default)]
    pub loss: crate::link::Loss,
}

/// What the summary of a run reports.
#[derive(Clone, Debug, Default, Serialize, Deserialize, PartialEq, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ReportSpec {
    /// For each tolerance ε, the time after which every formation error stays below ε, m.
    #[serde(default)]
    pub formation_tolerances: Vec<f64>,
    /// The time after which every active edge's range error |r̂ − r| stays below this, m; also
    /// the tolerance above which the summary lists an edge's range error at the end (default
    /// 0.01 m).
    #[serde(default)]
    pub range_tolerance: Option<f64>,
    /// The distance two vehicles must keep, m: the summary always reports the smallest distance
    /// between two agents over the samples (which pair, and when), and with a safety radius it
    /// warns when that distance falls below it (`separation.below_safety_radius` in
    /// `summary.json`, a warning line in the printed summary).
    #[serde(default)]
    pub safety_radius: Option<Positive>,
}
