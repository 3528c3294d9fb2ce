//! The summary recorder: a run's [`Summary`] accumulated sample by sample.

use std::collections::BTreeMap;

use super::types::{
    AgentSummary, DEFAULT_RANGE_TOLERANCE, EdgeRangeError, FlagSummary, MetricValues, PeakWhileRaised, RangeSummary,
    SettleTime, Summary, SwitchError, UnreachableInterval,
};
use crate::build::{Access, Part};
use crate::error::RecordError;
use crate::metric::Metric;
use crate::record::Recorder;
use crate::record::excitation_summary::ExcitationTally;
use crate::record::link_summary::LinkTally;
use crate::record::range_signal::range_entry;
use crate::record::separation::SeparationTally;
use crate::record::switch_summary::SwitchTally;
use crate::run::RunView;
use crate::signal::{Bus, Role, SignalEntry};
use crate::spec::ReportSpec;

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
    /// Per flag, the peaks of its part.
    flag_peaks: Vec<Vec<PeakOfFlag>>,
    last_sample: Option<f64>,
    last_graph: Option<usize>,
    metrics: Vec<MetricSource>,
    links: LinkTally,
    excitation: ExcitationTally,
    switches: SwitchTally,
    separation: SeparationTally,
}

/// Where one agent's metric reads its signal, and which of the agent's metrics it is.
struct MetricSource {
    agent: usize,
    bus: Bus,
    entry: SignalEntry,
    metric: Metric,
    /// Its index in the agent's [`MetricValues`].
    slot: usize,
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

/// A [`Role::Peak`] signal of the part that raises a flag, and its largest |·| (with when) at
/// the samples where the flag was raised.
#[derive(Clone, Copy, Debug)]
struct PeakOfFlag {
    /// Its index in the recorder's `peaks`.
    peak: usize,
    largest: Option<PeakWhileRaised>,
}

/// The part of agent `agent` that writes agent-bus signal `name`.
fn writer(net: &RunView<'_>, agent: usize, name: &str) -> Option<Part> {
    net.ports(agent).iter().find(|p| p.bus == Bus::Agent && p.access == Access::Write && p.name == name).map(|p| p.part)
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
            flag_peaks: Vec::new(),
            last_sample: None,
            last_graph: None,
            metrics: Vec::new(),
            links: Default::default(),
            excitation: Default::default(),
            switches: Default::default(),
            separation: Default::default(),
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
        self.flag_peaks = self
            .flags
            .iter()
            .map(|(i, offset, _)| {
                let name =
                    |offset: usize| agent.entries().iter().find(|e| (e.offset..e.offset + e.dim).contains(&offset));
                let part = name(*offset).and_then(|e| writer(net, *i, &e.name));
                (0..self.peaks.len())
                    .filter(|&k| {
                        let (j, at, _) = &self.peaks[k];
                        j == i && part.is_some() && name(*at).and_then(|e| writer(net, *j, &e.name)) == part
                    })
                    .map(|peak| PeakOfFlag { peak, largest: None })
                    .collect()
            })
            .collect();
        self.switches = SwitchTally::start(net);
        self.separation = SeparationTally::start(net, self.report.safety_radius.map(|r| r.get()));
        let (sources, declared) = metric_sources(net);
        self.metrics = sources;
        self.links = LinkTally::start(net);
        self.excitation = ExcitationTally::start(net);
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
                    metrics: MetricValues::default(),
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
            switches: Vec::new(),
            separation: None,
            warnings: Vec::new(),
            wall_time_s: 0.0,
            integrator: None,
            metrics: declared,
        });
        if let Some(s) = self.summary.as_mut() {
            for m in &self.metrics {
                let values = &mut s.agents[m.agent].metrics.0;
                debug_assert_eq!(values.len(), m.slot);
                values.push((m.metric.key.clone(), m.metric.initial(), m.metric.is_scalar()));
            }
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
        self.switches.switched(t, net);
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
            a.final_formation_error = net.formation_error(i, t).map(|e| e.norm());
            if let Some(e) = a.final_formation_error {
                max_formation = max_formation.max(e);
                a.peak_formation_error = Some(a.peak_formation_error.map_or(e, |p: f64| p.max(e)));
            }
        }
        for (settle, tol) in self.formation.iter_mut().zip(&self.report.formation_tolerances) {
            settle.push(t, max_formation < *tol);
        }
        for m in &self.metrics {
            let signal = match m.bus {
                Bus::Message => net.message_signal(m.agent, &m.entry),
                _ => &net.agent_bus(m.agent)[m.entry.offset..m.entry.offset + m.entry.dim],
            };
            m.metric.fold(&mut s.agents[m.agent].metrics.0[m.slot].1, signal);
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
        for (((i, offset, _), state), peaks) in
            self.flags.iter().zip(self.flag_state.iter_mut()).zip(self.flag_peaks.iter_mut())
        {
            let raised = net.agent_bus(*i)[*offset] != 0.0;
            if raised {
                for p in peaks.iter_mut() {
                    let value = net.agent_bus(self.peaks[p.peak].0)[self.peaks[p.peak].1].abs();
                    if p.largest.is_none_or(|l| value > l.value) {
                        p.largest = Some(PeakWhileRaised { value, t });
                    }
                }
            }
            state.time += 0.5 * interval * (f64::from(u8::from(state.was_raised)) + f64::from(u8::from(raised)));
            state.was_raised = raised;
            if raised {
                state.raised = Some((state.raised.map_or(t, |(first, _)| first), t));
                state.samples += 1;
            }
        }
        self.links.sample(net);
        self.excitation.sample(t, net);
        self.separation.sample(t, net);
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
            .zip(&self.flag_peaks)
            .filter_map(|(((i, _, label), state), peaks)| {
                state.raised.map(|(first, last)| FlagSummary {
                    agent: net.agent_names()[*i].clone(),
                    flag: label.clone(),
                    first,
                    samples: state.samples,
                    last,
                    time_raised: state.time,
                    peaks: peaks.iter().filter_map(|p| p.largest.map(|l| (self.peaks[p.peak].2.clone(), l))).collect(),
                })
            })
            .collect();
        s.switches = std::mem::take(&mut self.switches.switches);
        s.separation = self.separation.finish(net);
        s.warnings = super::warnings::warnings(s);
        Ok(())
    }
}

/// The metrics each agent's parts declare on the signals they write ([`crate::metric`]), in
/// the order of the agent's writes, and every metric once in the order first met.
fn metric_sources(net: &RunView<'_>) -> (Vec<MetricSource>, Vec<Metric>) {
    let mut sources = Vec::new();
    let mut declared: Vec<Metric> = Vec::new();
    for agent in 0..net.agent_count() {
        let mut slot = 0;
        let mut seen: Vec<(Bus, &str)> = Vec::new();
        for port in net.ports(agent).iter().filter(|p| p.access == crate::build::Access::Write) {
            if port.bus == Bus::Edge || seen.contains(&(port.bus, port.name.as_str())) {
                continue;
            }
            seen.push((port.bus, port.name.as_str()));
            let Some(entry) = net.layouts().bus(port.bus).find(&port.name) else {
                continue;
            };
            for metric in &entry.metrics {
                if !declared.iter().any(|d| d.key == metric.key) {
                    declared.push(metric.clone());
                }
                sources.push(MetricSource { agent, bus: port.bus, entry: entry.clone(), metric: metric.clone(), slot });
                slot += 1;
            }
        }
    }
    (sources, declared)
}
