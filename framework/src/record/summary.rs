//! The summary of a run: the numbers a control researcher checks first.

use std::collections::BTreeMap;
use std::fmt::Write as _;

use serde::Serialize;

use super::Recorder;
use crate::error::RecordError;
use crate::run::RunView;
use crate::signal::Role;
use crate::spec::ReportSpec;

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
    /// max |φ| over the samples, rad.
    pub max_abs_roll: f64,
    /// max |θ| over the samples, rad.
    pub max_abs_pitch: f64,
    /// Roll, pitch, yaw at the final time, rad.
    pub final_euler: [f64; 3],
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
    pub links: Option<super::LinkSummary>,
    /// The edges' excitation, when their observers monitor it.
    pub excitation: Option<super::ExcitationSummary>,
    /// Wall-clock time of the run, s (filled in by the caller).
    pub wall_time_s: f64,
    /// What the integrator did (filled in by the caller, with [`Summary::set_integrator`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub integrator: Option<IntegratorSummary>,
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

#[derive(Clone, Debug, Default)]
struct Settle {
    since: Option<f64>,
    never_violated: bool,
}

impl Settle {
    fn new() -> Self {
        Settle { since: None, never_violated: true }
    }
    fn push(&mut self, t: f64, ok: bool) {
        if ok {
            if self.since.is_none() {
                self.since = Some(if self.never_violated { 0.0 } else { t });
            }
        } else {
            self.never_violated = false;
            self.since = None;
        }
    }
    fn result(&self, tolerance: f64) -> SettleTime {
        SettleTime { tolerance, after: self.since }
    }
}

/// Computes a [`Summary`] while the run goes.
pub struct SummaryRecorder {
    report: ReportSpec,
    name: String,
    summary: Option<Summary>,
    formation: Vec<Settle>,
    range: Settle,
    has_range: bool,
    inputs: Vec<(usize, usize, String)>,
    peaks: Vec<(usize, usize, String)>,
    flags: Vec<(usize, usize, String)>,
    flag_state: Vec<FlagState>,
    last_sample: Option<f64>,
    last_graph: Option<usize>,
    links: super::link_summary::LinkTally,
    excitation: super::excitation_summary::ExcitationTally,
}

/// One flag of one agent over the samples so far.
#[derive(Clone, Copy, Debug, Default)]
struct FlagState {
    /// (first, last) sample time raised.
    raised: Option<(f64, f64)>,
    samples: u64,
    time: f64,
    /// Raised at the previous sample.
    was_raised: bool,
}

impl SummaryRecorder {
    /// A summary of the run `name` with the spec's report settings.
    pub fn new(name: impl Into<String>, report: ReportSpec) -> Self {
        SummaryRecorder {
            formation: report.formation_tolerances.iter().map(|_| Settle::new()).collect(),
            report,
            name: name.into(),
            summary: None,
            range: Settle::new(),
            has_range: false,
            inputs: Vec::new(),
            peaks: Vec::new(),
            flags: Vec::new(),
            flag_state: Vec::new(),
            last_sample: None,
            last_graph: None,
            links: Default::default(),
            excitation: Default::default(),
        }
    }

    /// The summary (after the run).
    pub fn summary(&self) -> Option<&Summary> {
        self.summary.as_ref()
    }

    /// The summary, taken out.
    pub fn into_summary(self) -> Option<Summary> {
        self.summary
    }

    fn max_range_error(net: &RunView<'_>) -> Option<f64> {
        Self::max_range_error_over(net, true)
    }

    /// max |r̂ − r| over the observed edges (the active ones only, or all).
    fn max_range_error_over(net: &RunView<'_>, active_only: bool) -> Option<f64> {
        let entry = range_entry(net)?;
        let mut max: Option<f64> = None;
        for e in 0..net.edge_count() {
            let info = net.edge_info(e);
            if !info.has_observer || info.from_reference || !info.assigned || (active_only && !net.edge_active(e)) {
                continue;
            }
            let err = (net.edge_bus(e)[entry.offset] - net.edge_range(e)).abs();
            max = Some(max.map_or(err, |m: f64| m.max(err)));
        }
        max
    }

    fn note_unreachable(&mut self, t: f64, net: &RunView<'_>) {
        let topo = &net.active_topology();
        if let (Some(s), false) = (self.summary.as_mut(), topo.unreachable().is_empty()) {
            s.unreachable.push(UnreachableInterval {
                from: t,
                graph: topo.name().to_string(),
                agents: topo.unreachable().iter().map(|&k| net.agent_names()[k].clone()).collect(),
            });
        }
    }
}

impl Recorder for SummaryRecorder {
    fn start(&mut self, net: &RunView<'_>) -> Result<(), RecordError> {
        let agent = &net.layouts().agent;
        for entry in agent.entries() {
            let Some((labels, role)) = &entry.record else {
                continue;
            };
            for i in 0..net.agent_count() {
                if !net.agent_writes(i, &entry.name) {
                    continue;
                }
                match role {
                    Role::Input => {
                        for (k, l) in labels.iter().enumerate() {
                            self.inputs.push((i, entry.offset + k, l.clone()));
                        }
                    }
                    Role::Flag => {
                        for (k, l) in labels.iter().enumerate() {
                            self.flags.push((i, entry.offset + k, l.clone()));
                        }
                    }
                    Role::Peak => {
                        for (k, l) in labels.iter().enumerate() {
                            self.peaks.push((i, entry.offset + k, l.clone()));
                        }
                    }
                    _ => {}
                }
            }
        }
        self.flag_state = vec![FlagState::default(); self.flags.len()];
        self.links = super::link_summary::LinkTally::start(net);
        self.excitation = super::excitation_summary::ExcitationTally::start(net);
        self.last_sample = None;
        self.has_range = range_entry(net).is_some();
        self.summary = Some(Summary {
            name: self.name.clone(),
            duration: 0.0,
            samples: 0,
            formation: Vec::new(),
            range: self.has_range.then(|| RangeSummary {
                settle: None,
                after_switches: Vec::new(),
                final_max_error: 0.0,
                final_max_error_all_edges: 0.0,
                tolerance: self.report.range_tolerance.unwrap_or(DEFAULT_RANGE_TOLERANCE),
                final_edges_above_tolerance: Vec::new(),
            }),
            inputs: {
                let mut labels: Vec<String> = Vec::new();
                for (_, _, l) in &self.inputs {
                    if !labels.contains(l) {
                        labels.push(l.clone());
                    }
                }
                labels
            },
            agents: net
                .agent_names()
                .iter()
                .map(|n| AgentSummary {
                    name: n.clone(),
                    max_abs_roll: 0.0,
                    max_abs_pitch: 0.0,
                    final_euler: [0.0; 3],
                    final_formation_error: None,
                    peak_inputs: BTreeMap::new(),
                    peak_formation_error: None,
                    peaks: BTreeMap::new(),
                })
                .collect(),
            flags: Vec::new(),
            unreachable: Vec::new(),
            links: None,
            excitation: None,
            wall_time_s: 0.0,
            integrator: None,
        });
        if let Some(s) = self.summary.as_mut() {
            for (i, _, label) in &self.inputs {
                s.agents[*i].peak_inputs.insert(label.clone(), 0.0);
            }
            for (i, _, label) in &self.peaks {
                s.agents[*i].peaks.insert(label.clone(), 0.0);
            }
        }
        Ok(())
    }

    fn switched(&mut self, t: f64, net: &RunView<'_>) -> Result<(), RecordError> {
        let max = Self::max_range_error(net);
        let graph = net.active_topology().name().to_string();
        if let (Some(r), Some(max)) = (self.summary.as_mut().and_then(|s| s.range.as_mut()), max) {
            r.after_switches.push(SwitchError { t, graph, max_range_error: max });
        }
        self.note_unreachable(t, net);
        Ok(())
    }

    fn sample(&mut self, t: f64, net: &RunView<'_>) -> Result<(), RecordError> {
        if self.last_graph.is_none() {
            self.note_unreachable(t, net);
        }
        self.last_graph = Some(net.active_graph());
        let max_range = Self::max_range_error(net);
        let Some(s) = self.summary.as_mut() else {
            return Err(RecordError::Other("the summary recorder was not started".into()));
        };
        s.duration = t;
        s.samples += 1;
        let mut max_formation: f64 = 0.0;
        for (i, a) in s.agents.iter_mut().enumerate() {
            let b = net.body(i);
            a.max_abs_roll = a.max_abs_roll.max(b.euler.x.abs());
            a.max_abs_pitch = a.max_abs_pitch.max(b.euler.y.abs());
            a.final_euler = [b.euler.x, b.euler.y, b.euler.z];
            a.final_formation_error = net.formation_error(i, t).map(|e| e.norm());
            if let Some(e) = a.final_formation_error {
                max_formation = max_formation.max(e);
                a.peak_formation_error = Some(a.peak_formation_error.map_or(e, |p: f64| p.max(e)));
            }
        }
        for (settle, tol) in self.formation.iter_mut().zip(&self.report.formation_tolerances) {
            settle.push(t, max_formation < *tol);
        }
        for (i, offset, label) in &self.inputs {
            let v = net.agent_bus(*i)[*offset].abs();
            if let Some(peak) = s.agents[*i].peak_inputs.get_mut(label.as_str()) {
                *peak = peak.max(v);
            }
        }
        for (i, offset, label) in &self.peaks {
            let v = net.agent_bus(*i)[*offset].abs();
            if let Some(peak) = s.agents[*i].peaks.get_mut(label.as_str()) {
                *peak = peak.max(v);
            }
        }
        let interval = self.last_sample.map_or(0.0, |last| t - last);
        self.last_sample = Some(t);
        for ((i, offset, _), state) in self.flags.iter().zip(self.flag_state.iter_mut()) {
            let raised = net.agent_bus(*i)[*offset] != 0.0;
            state.time += 0.5 * interval * (f64::from(u8::from(state.was_raised)) + f64::from(u8::from(raised)));
            state.was_raised = raised;
            if raised {
                state.raised = Some((state.raised.map_or(t, |(first, _)| first), t));
                state.samples += 1;
            }
        }
        self.links.sample(net);
        self.excitation.sample(t, net);
        if let (Some(r), Some(max)) = (s.range.as_mut(), max_range) {
            r.final_max_error = max;
            if let Some(tol) = self.report.range_tolerance {
                self.range.push(t, max < tol);
            }
        }
        Ok(())
    }

    fn finish(&mut self, net: &RunView<'_>) -> Result<(), RecordError> {
        let Some(s) = self.summary.as_mut() else {
            return Ok(());
        };
        s.formation =
            self.formation.iter().zip(&self.report.formation_tolerances).map(|(st, tol)| st.result(*tol)).collect();
        if let (Some(r), Some(tol)) = (s.range.as_mut(), self.report.range_tolerance) {
            r.settle = Some(self.range.result(tol));
        }
        // the edges at the final time (the last sample was taken from this state)
        if let (Some(r), Some(entry)) = (s.range.as_mut(), range_entry(net)) {
            r.final_max_error_all_edges = Self::max_range_error_over(net, false).unwrap_or(0.0);
            let mut above = Vec::new();
            for e in 0..net.edge_count() {
                let info = net.edge_info(e);
                if !info.has_observer || info.from_reference || !info.assigned {
                    continue;
                }
                let error = (net.edge_bus(e)[entry.offset] - net.edge_range(e)).abs();
                if error > r.tolerance || !error.is_finite() {
                    above.push(EdgeRangeError {
                        agent: net.node_name(info.receiver).to_string(),
                        neighbor: net.node_name(info.sender).to_string(),
                        error,
                        active: net.edge_active(e),
                    });
                }
            }
            above.sort_by(|a, b| b.error.total_cmp(&a.error));
            r.final_edges_above_tolerance = above;
        }
        s.links = self.links.finish(net);
        s.excitation = self.excitation.finish(net);
        s.flags = self
            .flags
            .iter()
            .zip(&self.flag_state)
            .filter_map(|((i, _, label), state)| {
                state.raised.map(|(first, last)| FlagSummary {
                    agent: net.agent_names()[*i].clone(),
                    flag: label.clone(),
                    first,
                    samples: state.samples,
                    last,
                    time_raised: state.time,
                })
            })
            .collect();
        Ok(())
    }
}

/// The edge signal that estimates the range, if some observer records one ([`Role::Range`]).
pub(super) fn range_entry<'a>(net: &RunView<'a>) -> Option<&'a crate::signal::SignalEntry> {
    net.model().layouts().edge.entries().iter().find(|e| matches!(e.record, Some((_, Role::Range))))
}

/// How many rows of each list the terminal table shows; `summary.json` holds them all.
const TABLE_ROWS: usize = 12;

impl Summary {
    /// The summary as a plain-text table for a terminal (at most [`TABLE_ROWS`] rows of each
    /// list, and of a large network's agents the first and the farthest from their slots).
    pub fn table(&self) -> String {
        let mut out = String::new();
        let _ = writeln!(
            out,
            "{}: {:.3} s simulated, {} samples, {:.3} s wall time",
            self.name, self.duration, self.samples, self.wall_time_s
        );
        if let Some(i) = self.integrator.as_ref().filter(|i| i.name != "Rk4") {
            let _ = writeln!(
                out,
                "  {}: {} steps, {} rejected, {} evaluations of F",
                i.name, i.steps, i.rejected_steps, i.evaluations
            );
        }
        let largest_formation = self
            .agents
            .iter()
            .filter_map(|a| a.final_formation_error)
            .fold(None, |m: Option<f64>, e| Some(m.map_or(e, |m| m.max(e))));
        let at_end = |v: Option<f64>| v.map(|v| format!(" (largest at the end: {v:.3e} m)")).unwrap_or_default();
        for f in &self.formation {
            let _ = match f.after {
                Some(t) => writeln!(out, "  every formation error < {} m after {t:.2} s", f.tolerance),
                None => writeln!(
                    out,
                    "  formation errors never below {} m for good{}",
                    f.tolerance,
                    at_end(largest_formation)
                ),
            };
        }
        if let Some(r) = &self.range {
            if let Some(st) = &r.settle {
                let _ = match st.after {
                    Some(t) => writeln!(out, "  every active range error < {} m after {t:.2} s", st.tolerance),
                    None => writeln!(
                        out,
                        "  active range errors never below {} m for good{}",
                        st.tolerance,
                        at_end(Some(r.final_max_error))
                    ),
                };
            }
            for s in r.after_switches.iter().take(TABLE_ROWS) {
                let _ = writeln!(
                    out,
                    "  switch to {} at {:.2} s: largest active range error {:.3e} m",
                    s.graph, s.t, s.max_range_error
                );
            }
            if r.after_switches.len() > TABLE_ROWS {
                let _ = writeln!(
                    out,
                    "  ... and {} more switches (summary.json lists them)",
                    r.after_switches.len() - TABLE_ROWS
                );
            }
            let _ = writeln!(
                out,
                "  largest range error at the end: {:.3e} m over the active edges, {:.3e} m over all observed edges",
                r.final_max_error, r.final_max_error_all_edges
            );
            for e in r.final_edges_above_tolerance.iter().take(TABLE_ROWS) {
                let _ = writeln!(
                    out,
                    "  warning: {}←{} ends with a range error of {:.3e} m, above {} m{}",
                    e.agent,
                    e.neighbor,
                    e.error,
                    r.tolerance,
                    if e.active { "" } else { " (not in the final graph)" }
                );
            }
            if r.final_edges_above_tolerance.len() > TABLE_ROWS {
                let _ = writeln!(
                    out,
                    "  ... and {} more edges above {} m at the end (summary.json lists them)",
                    r.final_edges_above_tolerance.len() - TABLE_ROWS,
                    r.tolerance
                );
            }
        }
        let labels = &self.inputs;
        // the angle columns only if some agent turns (chains and point masses do not)
        let turns = self
            .agents
            .iter()
            .any(|a| a.max_abs_roll != 0.0 || a.max_abs_pitch != 0.0 || a.final_euler.iter().any(|v| *v != 0.0));
        let _ = write!(out, "\n  {:<8}", "agent");
        if turns {
            let _ =
                write!(out, " {:>9} {:>9} {:>9} {:>9} {:>9}", "max|phi|", "max|theta|", "phi(T)", "theta(T)", "psi(T)");
        }
        let _ = write!(out, " {:>11}", "form.err(T)");
        for l in labels {
            let _ = write!(out, " {:>11}", format!("peak {l}"));
        }
        let _ = writeln!(out);
        let units = if turns { "angles in rad, errors in m" } else { "errors in m" };
        let _ = writeln!(out, "  ({units}, inputs in their plants' units)");
        // a large network: its first agents, then those that ended farthest from their slots
        let mut shown: Vec<usize> = (0..self.agents.len()).collect();
        if self.agents.len() > 2 * TABLE_ROWS {
            let mut worst: Vec<usize> = (TABLE_ROWS..self.agents.len()).collect();
            let error = |k: &usize| self.agents[*k].final_formation_error.unwrap_or(0.0);
            worst.sort_by(|a, b| error(b).total_cmp(&error(a)));
            worst.truncate(TABLE_ROWS / 2);
            worst.sort_unstable();
            shown.truncate(TABLE_ROWS);
            shown.extend(worst);
        }
        for (row, &k) in shown.iter().enumerate() {
            let a = &self.agents[k];
            if row == TABLE_ROWS && self.agents.len() > 2 * TABLE_ROWS {
                let _ = writeln!(
                    out,
                    "  ... {} more agents (summary.json lists all); the {} of them farthest from their slots at the end:",
                    self.agents.len() - TABLE_ROWS,
                    shown.len() - TABLE_ROWS
                );
            }
            let _ = write!(out, "  {:<8}", a.name);
            if turns {
                let _ = write!(
                    out,
                    " {:>9.4} {:>10.4} {:>9.4} {:>9.4} {:>9.4}",
                    a.max_abs_roll, a.max_abs_pitch, a.final_euler[0], a.final_euler[1], a.final_euler[2],
                );
            }
            let error = a.final_formation_error.map(|e| format!("{e:.2e}")).unwrap_or_else(|| "-".into());
            let _ = write!(out, " {error:>11}");
            for l in labels {
                let v = a.peak_inputs.get(l).map(|v| format!("{v:.3}")).unwrap_or_else(|| "-".into());
                let _ = write!(out, " {v:>11}");
            }
            let _ = writeln!(out);
        }
        for f in self.flags.iter().take(TABLE_ROWS) {
            let _ = writeln!(
                out,
                "  note: {} raised `{}` first at {:.3} s, last at {:.3} s, in {} samples ({:.3} s in all)",
                f.agent, f.flag, f.first, f.last, f.samples, f.time_raised
            );
        }
        if self.flags.len() > TABLE_ROWS {
            let _ = writeln!(out, "  ... and {} more notes (summary.json lists them)", self.flags.len() - TABLE_ROWS);
        }
        if let Some(l) = &self.links {
            let share = if l.sent > 0 { 100.0 * l.lost as f64 / l.sent as f64 } else { 0.0 };
            let _ = writeln!(
                out,
                "  links: {} packets sent, {} lost ({share:.1} %); message age {:.1} ms on average, {:.1} ms at most",
                l.sent,
                l.lost,
                1e3 * l.mean_age,
                1e3 * l.max_age
            );
        }
        if let Some(x) = &self.excitation {
            let tolerance = self.range.as_ref().map_or(DEFAULT_RANGE_TOLERANCE, |r| r.tolerance);
            for line in x.lines(TABLE_ROWS, tolerance) {
                let _ = writeln!(out, "{line}");
            }
        }
        for u in self.unreachable.iter().take(TABLE_ROWS) {
            let mut names = u.agents.iter().take(TABLE_ROWS).cloned().collect::<Vec<_>>().join(", ");
            if u.agents.len() > TABLE_ROWS {
                let _ = write!(names, " and {} more", u.agents.len() - TABLE_ROWS);
            }
            let _ = writeln!(
                out,
                "  warning: from {:.2} s graph {} has no spanning tree from the leaders ({} unreachable: {names})",
                u.from,
                u.graph,
                u.agents.len(),
            );
        }
        if self.unreachable.len() > TABLE_ROWS {
            let _ = writeln!(
                out,
                "  ... and {} more intervals without a spanning tree (summary.json lists them)",
                self.unreachable.len() - TABLE_ROWS
            );
        }
        out
    }
}
