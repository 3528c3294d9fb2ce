//! What a run's summary holds: the types `summary.json` is written from.

use std::collections::BTreeMap;

use serde::ser::SerializeMap;
use serde::{Serialize, Serializer};

use crate::metric::Metric;
use crate::record::{ExcitationSummary, GraphSwitch, LinkSummary, SeparationSummary};

/// When a quantity entered a tolerance band for good.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct SettleTime {
    /// The tolerance.
    pub tolerance: f64,
    /// The first sample time after which every sample is below the tolerance (0 if always),
    /// `None` if the last sample is not.
    pub after: Option<f64>,
}

/// The largest active-edge range error right after a switch.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct SwitchError {
    /// The switching time, s.
    pub t: f64,
    /// The graph that starts there.
    pub graph: String,
    /// max over the edges of the new graph of |r̂ − r|, m.
    pub max_range_error: f64,
}

/// Range estimation over the run (edges whose observer records a [`Role::Range`] signal).
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct RangeSummary {
    /// When every active edge's |r̂ − r| stayed below the report's tolerance.
    pub settle: Option<SettleTime>,
    /// Right after each switch.
    pub after_switches: Vec<SwitchError>,
    /// max over active edges of |r̂ − r| at the final time, m.
    pub final_max_error: f64,
    /// max over every observed edge, active or not, of |r̂ − r| at the final time, m: an edge
    /// outside the final graph may still hold a wrong estimate.
    pub final_max_error_all_edges: f64,
    /// The tolerance of `final_edges_above_tolerance`: the report's `range_tolerance`, or
    /// [`DEFAULT_RANGE_TOLERANCE`].
    pub tolerance: f64,
    /// The observed edges whose |r̂ − r| at the final time is above `tolerance`, largest first.
    pub final_edges_above_tolerance: Vec<EdgeRangeError>,
}

/// The range tolerance of a summary whose report sets none, m.
pub const DEFAULT_RANGE_TOLERANCE: f64 = 0.01;

/// One edge's range error at the final time.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct EdgeRangeError {
    /// The receiving agent.
    pub agent: String,
    /// The agent it receives from.
    pub neighbor: String,
    /// |r̂ − r|, m.
    pub error: f64,
    /// Whether the edge is in the final graph.
    pub active: bool,
}

/// One agent over the run.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct AgentSummary {
    /// The agent.
    pub name: String,
    /// The metrics its parts declare ([`crate::metric`]; a vehicle's largest |roll| and |pitch|
    /// and final Euler angles), each under its own key, in the order declared.
    #[serde(flatten)]
    pub metrics: MetricValues,
    /// |ξ_i − ξ_id| at the final time, m.
    pub final_formation_error: Option<f64>,
    /// max |u| of each recorded plant input, in its plant's units.
    pub peak_inputs: BTreeMap<String, f64>,
    /// max over the samples of |ξ_i − ξ_id|, m.
    pub peak_formation_error: Option<f64>,
    /// max |·| of each signal recorded as a [`Role::Peak`] (`asin_argument`).
    pub peaks: BTreeMap<String, f64>,
}

/// A flag signal that was raised.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct FlagSummary {
    /// The agent.
    pub agent: String,
    /// The flag's column name.
    pub flag: String,
    /// The first sample time at which it was raised, s.
    pub first: f64,
    /// In how many samples.
    pub samples: u64,
    /// The last sample time at which it was raised, s.
    pub last: f64,
    /// How long it was raised, s: the integral over the run of the flag, taken as 1 at a sample
    /// where it is raised and linear between samples (the trapezoidal rule), so that a flag
    /// raised at every sample from t_a to t_b counts t_b − t_a plus half a sample interval at
    /// each end where it rose or fell inside the run.
    pub time_raised: f64,
    /// The largest |·| at the samples where it was raised of each [`Role::Peak`] signal that the
    /// part raising the flag writes (`asin_argument` beside `attitude_clipped`: how far past
    /// ±1 the arcsin argument went while the attitude was clipped). A flag that comes with such
    /// a peak is a warning of the printed summary and of `warnings`.
    pub peaks: BTreeMap<String, PeakWhileRaised>,
}

/// The largest |·| of a signal at the samples where a flag was raised.
#[derive(Clone, Copy, Debug, Serialize, PartialEq)]
pub struct PeakWhileRaised {
    /// The largest |·|.
    pub value: f64,
    /// The (first) sample time it was reached, s.
    pub t: f64,
}

/// An interval whose graph has no spanning tree from the leaders (Assumption 1 fails).
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct UnreachableInterval {
    /// When the interval starts, s.
    pub from: f64,
    /// The graph.
    pub graph: String,
    /// The agents no leader reaches.
    pub agents: Vec<String>,
}

/// The summary of a run.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct Summary {
    /// The run's name.
    pub name: String,
    /// Simulated time, s.
    pub duration: f64,
    /// Samples taken.
    pub samples: u64,
    /// For each tolerance of the report, when every formation error |ξ_i − ξ_id| stayed below it.
    pub formation: Vec<SettleTime>,
    /// Range estimation, when the network has range observers.
    pub range: Option<RangeSummary>,
    /// The recorded plant inputs, in the order their plants declare them.
    pub inputs: Vec<String>,
    /// Per agent.
    pub agents: Vec<AgentSummary>,
    /// Flags raised during the run.
    pub flags: Vec<FlagSummary>,
    /// Intervals where Assumption 1 fails.
    pub unreachable: Vec<UnreachableInterval>,
    /// The links' traffic, when the spec's links are not ideal.
    pub links: Option<LinkSummary>,
    /// The edges' excitation, when their observers monitor it.
    pub excitation: Option<ExcitationSummary>,
    /// Each switch of the graph: when, to which graph, the edges it added and removed.
    pub switches: Vec<GraphSwitch>,
    /// The closest approach of two agents (when the network has two agents or more).
    pub separation: Option<SeparationSummary>,
    /// What the run did that it should not have, in sentences (the printed summary's
    /// `warning:` lines of the same facts): a flag raised with a peak beside it (an attitude
    /// resolution that clipped its arcsin argument), two agents closer than the report's
    /// `safety_radius`. A run whose status is `ok` may have warnings: the status says whether it
    /// reached its final time, the warnings whether it did so as its spec meant.
    pub warnings: Vec<String>,
    /// Wall-clock time of the run, s (filled in by the caller).
    pub wall_time_s: f64,
    /// What the integrator did (filled in by the caller, with [`Summary::set_integrator`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub integrator: Option<IntegratorSummary>,
    /// The metrics the agents' parts declare, each once, in the order first met (what the
    /// agents' [`MetricValues`] hold; the terminal table's columns and a sweep's come from it).
    #[serde(skip)]
    pub metrics: Vec<Metric>,
}

/// What the integrator did over the run.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct IntegratorSummary {
    /// `Rk4` or `DormandPrince`.
    pub name: String,
    /// Steps taken (accepted).
    pub steps: u64,
    /// Steps the error control rejected (always 0 for RK4).
    pub rejected_steps: u64,
    /// Evaluations of F(t, x).
    pub evaluations: u64,
}

impl Summary {
    /// Records what the integrator did (from the run's [`RunStats`](crate::simulate::RunStats)).
    pub fn set_integrator(&mut self, stats: &crate::simulate::RunStats) {
        self.integrator = Some(IntegratorSummary {
            name: stats.integrator.to_string(),
            steps: stats.steps,
            rejected_steps: stats.rejected_steps,
            evaluations: stats.evaluations,
        });
    }
}

/// One agent's values of the metrics its parts declare, in the order declared. In
/// `summary.json` each is a key of the agent's entry: a number for a metric of one component, a
/// list otherwise.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct MetricValues(pub Vec<(String, Vec<f64>, bool)>);

impl MetricValues {
    /// The value of metric `key`.
    pub fn get(&self, key: &str) -> Option<&[f64]> {
        self.0.iter().find(|(k, _, _)| k == key).map(|(_, v, _)| v.as_slice())
    }

    /// Whether some value is not zero.
    pub fn any_nonzero(&self) -> bool {
        self.0.iter().any(|(_, v, _)| v.iter().any(|x| *x != 0.0))
    }
}

impl Serialize for MetricValues {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let mut map = serializer.serialize_map(Some(self.0.len()))?;
        for (key, value, scalar) in &self.0 {
            if *scalar {
                map.serialize_entry(key, &value[0])?;
            } else {
                map.serialize_entry(key, value)?;
            }
        }
        map.end()
    }
}
