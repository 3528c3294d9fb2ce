//! The time series: one entity per plot, one series per agent (or edge), sent as columns.

use rerun::{Color, RecordingStream, RecordingStreamResult, Scalars, SeriesLines, TimeColumn};

use crate::build::{Access, Part};
use crate::run::RunView;
use crate::signal::{Bus, Role};
use crate::spec::{Panel, RecordingSpec};
use crate::visual::agent_color;

/// How one number of a plot row is computed from the network.
#[derive(Clone, Copy, Debug)]
enum Source {
    FormationError(usize),
    FormationMax,
    FormationMean,
    Euler {
        agent: usize,
        k: usize,
    },
    AgentBus {
        agent: usize,
        offset: usize,
    },
    Range(usize),
    EdgeBus {
        edge: usize,
        offset: usize,
    },
    RangeError {
        edge: usize,
        offset: usize,
    },
    /// r̂ + k σ_r, a side of an estimate's band.
    RangeBand {
        edge: usize,
        estimate: usize,
        std: usize,
        k: f64,
    },
    RangeErrorMax(usize),
    Graph,
    /// The number of edges between agents of the active graph.
    GraphEdges,
    Nothing,
}

/// One plot: an entity with one series per source.
pub(super) struct Plot {
    pub path: String,
    pub title: String,
    names: Vec<String>,
    colors: Vec<Color>,
    sources: Vec<Source>,
    values: Vec<f64>,
}

impl Plot {
    fn new(path: impl Into<String>, title: impl Into<String>) -> Self {
        Plot {
            path: path.into(),
            title: title.into(),
            names: Vec::new(),
            colors: Vec::new(),
            sources: Vec::new(),
            values: Vec::new(),
        }
    }

    fn series(&mut self, name: impl Into<String>, color: Color, source: Source) {
        self.names.push(name.into());
        self.colors.push(color);
        self.sources.push(source);
    }
}

/// A panel of the layout: its plots, shown as one view or as tabs.
pub(super) struct Group {
    pub title: String,
    pub plots: Vec<usize>,
    /// A text log shown as a tab after the plots (its entity path).
    pub log: Option<String>,
}

/// Every plot of the recording.
#[derive(Default)]
pub(super) struct Plots {
    pub plots: Vec<Plot>,
    pub groups: Vec<Group>,
}

fn agent_rgb(i: usize, lighten: bool) -> Color {
    let [r, g, b] = agent_color(i);
    if lighten {
        let l = |c: u8| ((c as u16 + 255) / 2) as u8;
        Color::from_rgb(l(r), l(g), l(b))
    } else {
        Color::from_rgb(r, g, b)
    }
}

/// A series that is not one agent's (an aggregate, the graph index): light on the dark plots.
fn white() -> Color {
    Color::from_rgb(235, 235, 235)
}

fn grey() -> Color {
    Color::from_rgb(150, 150, 150)
}

/// The first recorded agent signal of this role, as (name, offset, labels).
fn agent_signals(net: &RunView<'_>, role: Role) -> Vec<(String, usize, Vec<String>)> {
    net.layouts()
        .agent
        .entries()
        .iter()
        .filter_map(|e| match &e.record {
            Some((labels, r)) if *r == role => Some((e.name.clone(), e.offset, labels.clone())),
            _ => None,
        })
        .collect()
}

impl Plots {
    pub(super) fn new(net: &RunView<'_>, spec: &RecordingSpec) -> Plots {
        let mut p = Plots::default();
        let n = net.agent_count();
        let shown: Vec<usize> = (0..n.min(spec.max_series.max(1))).collect();
        let name = |i: usize| net.agent_names()[i].clone();
        let source_of = |agent: usize, signal: &str, offset: usize| {
            if net.agent_writes(agent, signal) { Source::AgentBus { agent, offset } } else { Source::Nothing }
        };
        for panel in &spec.panels {
            let mut group = Group { title: String::new(), plots: Vec::new(), log: None };
            match panel {
                Panel::Formation => {
                    group.title = "Formation errors".into();
                    let mut plot = Plot::new("plots/formation_error", "Formation errors |ξ_i − ξ_id| (m)");
                    for &i in &shown {
                        plot.series(name(i), agent_rgb(i, false), Source::FormationError(i));
                    }
                    if n > shown.len() {
                        plot.series(format!("max over {n} agents"), white(), Source::FormationMax);
                        plot.series(format!("mean over {n} agents"), grey(), Source::FormationMean);
                    }
                    group.plots.push(p.push(plot));
                }
                Panel::Attitude => {
                    group.title = "Attitude".into();
                    let desired = agent_signals(net, Role::Attitude).into_iter().next();
                    for (k, (angle, symbol)) in [("phi", "φ"), ("theta", "θ"), ("psi", "ψ")].iter().enumerate() {
                        let title = match &desired {
                            Some(_) => format!("{symbol} and {symbol}_d (rad)"),
                            None => format!("{symbol} (rad)"),
                        };
                        let mut plot = Plot::new(format!("plots/attitude/{angle}"), title);
                        for &i in &shown {
                            plot.series(
                                format!("{} {symbol}", name(i)),
                                agent_rgb(i, false),
                                Source::Euler { agent: i, k },
                            );
                            if let Some((signal, offset, _)) = &desired {
                                plot.series(
                                    format!("{} {symbol}_d", name(i)),
                                    agent_rgb(i, true),
                                    source_of(i, signal, offset + k),
                                );
                            }
                        }
                        group.plots.push(p.push(plot));
                    }
                }
                Panel::Ranges => {
                    group.title = "Range observers".into();
                    let Some(estimate) =
                        net.layouts().edge.entries().iter().find(|e| matches!(e.record, Some((_, Role::Range))))
                    else {
                        continue;
                    };
                    let observed: Vec<usize> = (0..net.edge_count())
                        .filter(|&e| {
                            let info = net.edge_info(e);
                            info.has_observer
                                && !info.from_reference
                                && net.ports(info.receiver).iter().any(|q| {
                                    q.bus == Bus::Edge
                                        && q.access == Access::Write
                                        && q.name == estimate.name
                                        && matches!(q.part, Part::EdgeObserver)
                                })
                        })
                        .collect();
                    // a filter's σ_r: the band r̂ ± 2σ_r beside its estimate
                    let std = net
                        .layouts()
                        .edge
                        .entries()
                        .iter()
                        .find(|e| matches!(e.record, Some((_, Role::RangeStd))))
                        .map(|e| e.offset);
                    let mut receivers: Vec<usize> = observed.iter().map(|&e| net.edge_info(e).receiver).collect();
                    receivers.dedup();
                    for &r in receivers.iter().take(spec.max_series.max(1)) {
                        let mut plot =
                            Plot::new(format!("plots/ranges/{}", name(r)), format!("{}: r̂ and r (m)", name(r)));
                        for &e in observed.iter().filter(|&&e| net.edge_info(e).receiver == r) {
                            let s = net.edge_info(e).sender;
                            let from = net.node_name(s).to_string();
                            plot.series(
                                format!("r̂ from {from}"),
                                agent_rgb(s, false),
                                Source::EdgeBus { edge: e, offset: estimate.offset },
                            );
                            plot.series(format!("r from {from}"), agent_rgb(s, true), Source::Range(e));
                            if let Some(std) = std {
                                for k in [2.0, -2.0] {
                                    let side = if k > 0.0 { "+" } else { "−" };
                                    plot.series(
                                        format!("r̂ {side} 2σ from {from}"),
                                        agent_rgb(s, true),
                                        Source::RangeBand { edge: e, estimate: estimate.offset, std, k },
                                    );
                                }
                            }
                        }
                        group.plots.push(p.push(plot));
                    }
                    let mut plot = Plot::new("plots/range_errors", "Range errors r̂ − r (m)");
                    for &e in observed.iter().take(spec.max_series.max(1)) {
                        let info = net.edge_info(e);
                        let label = format!("{}←{}", name(info.receiver), net.node_name(info.sender));
                        plot.series(
                            label,
                            agent_rgb(info.receiver, false),
                            Source::RangeError { edge: e, offset: estimate.offset },
                        );
                    }
                    if observed.len() > spec.max_series.max(1) {
                        plot.series(
                            format!("max |r̂ − r| over {} edges", observed.len()),
                            white(),
                            Source::RangeErrorMax(estimate.offset),
                        );
                    }
                    group.plots.push(p.push(plot));
                    // an excitation monitor: the range error each edge's excitation could remove
                    let capacity =
                        net.layouts().edge.entries().iter().find(|e| matches!(e.record, Some((_, Role::Excitation))));
                    if let Some(capacity) = capacity {
                        let mut plot =
                            Plot::new("plots/excitation", "Excitation: the range error it is sure to have removed (m)");
                        for &e in observed.iter().take(spec.max_series.max(1)) {
                            let info = net.edge_info(e);
                            let label = format!("{}←{}", name(info.receiver), net.node_name(info.sender));
                            plot.series(
                                label,
                                agent_rgb(info.receiver, false),
                                Source::EdgeBus { edge: e, offset: capacity.offset },
                            );
                        }
                        group.plots.push(p.push(plot));
                    }
                }
                Panel::Inputs => {
                    group.title = "Inputs".into();
                    for (signal, offset, labels) in agent_signals(net, Role::Input) {
                        for (k, label) in labels.iter().enumerate() {
                            let mut plot = Plot::new(format!("plots/inputs/{label}"), label.clone());
                            for &i in &shown {
                                plot.series(name(i), agent_rgb(i, false), source_of(i, &signal, offset + k));
                            }
                            group.plots.push(p.push(plot));
                        }
                    }
                }
                Panel::Graph => {
                    group.title = "Active graph".into();
                    if net.state().schedule.is_some() {
                        // a state-dependent schedule forms its graphs during the run: their count
                        // of edges, and a log of each switch's edges
                        let mut plot =
                            Plot::new("plots/graph", "Active graph: edges between agents (the log lists each switch)");
                        plot.series("edges", white(), Source::GraphEdges);
                        group.plots.push(p.push(plot));
                    } else {
                        let names: Vec<&str> = net.topologies().map(|t| t.name()).collect();
                        let legend: Vec<String> = names.iter().enumerate().map(|(k, g)| format!("{k} = {g}")).collect();
                        let mut plot = Plot::new("plots/graph", format!("Active graph ({})", legend.join(", ")));
                        plot.series("active graph", white(), Source::Graph);
                        group.plots.push(p.push(plot));
                    }
                    group.log = Some("log/switches".into());
                    // imperfect links: the age of the message each edge holds, and its losses
                    let find = |name: &str| net.layouts().edge.find(name).map(|e| e.offset);
                    if let (true, Some(age), Some(lost)) =
                        (net.has_links(), find(crate::build::MESSAGE_AGE), find(crate::build::PACKET_LOST))
                    {
                        let linked: Vec<usize> =
                            (0..net.edge_count()).filter(|&e| net.link_stats(e).is_some()).collect();
                        let mut ages = Plot::new("plots/links/message_age", "Message age t − t_m (s)");
                        let mut losses = Plot::new("plots/links/packet_lost", "Newest packet lost (1) or not (0)");
                        for &e in linked.iter().take(spec.max_series.max(1)) {
                            let info = net.edge_info(e);
                            let label = format!("{}←{}", name(info.receiver), net.node_name(info.sender));
                            let rgb = agent_rgb(info.receiver, false);
                            ages.series(label.clone(), rgb, Source::EdgeBus { edge: e, offset: age });
                            losses.series(label, rgb, Source::EdgeBus { edge: e, offset: lost });
                        }
                        group.plots.push(p.push(ages));
                        group.plots.push(p.push(losses));
                    }
                }
                Panel::Signals => {
                    group.title = "Signals".into();
                    for (signal, offset, labels) in agent_signals(net, Role::Trace) {
                        let mut plot = Plot::new(format!("plots/signals/{signal}"), signal.clone());
                        for &i in &shown {
                            for (k, label) in labels.iter().enumerate() {
                                plot.series(
                                    format!("{} {label}", name(i)),
                                    agent_rgb(i, k > 0),
                                    source_of(i, &signal, offset + k),
                                );
                            }
                        }
                        group.plots.push(p.push(plot));
                    }
                }
            }
            if !group.plots.is_empty() {
                p.groups.push(group);
            }
        }
        p
    }

    fn push(&mut self, plot: Plot) -> usize {
        self.plots.push(plot);
        self.plots.len() - 1
    }

    /// Series names and colours.
    pub(super) fn log_static(&self, rec: &RecordingStream) -> RecordingStreamResult<()> {
        for plot in &self.plots {
            rec.log_static(
                plot.path.as_str(),
                &SeriesLines::new().with_names(plot.names.iter().cloned()).with_colors(plot.colors.iter().copied()),
            )?;
        }
        Ok(())
    }

    /// Buffers one row of every plot.
    pub(super) fn sample(&mut self, t: f64, net: &RunView<'_>) {
        let formation = |i: usize| net.formation_error(i, t).map(|e| e.norm()).unwrap_or(f64::NAN);
        for plot in &mut self.plots {
            for source in &plot.sources {
                let v = match *source {
                    Source::FormationError(i) => formation(i),
                    Source::FormationMax => {
                        (0..net.agent_count()).map(formation).filter(|v| v.is_finite()).fold(0.0, f64::max)
                    }
                    Source::FormationMean => {
                        let v: Vec<f64> = (0..net.agent_count()).map(formation).filter(|v| v.is_finite()).collect();
                        if v.is_empty() { f64::NAN } else { v.iter().sum::<f64>() / v.len() as f64 }
                    }
                    Source::Euler { agent, k } => net.body(agent).euler[k],
                    Source::AgentBus { agent, offset } => net.agent_bus(agent)[offset],
                    Source::Range(e) | Source::EdgeBus { edge: e, .. } | Source::RangeError { edge: e, .. }
                        if !net.edge_info(e).assigned =>
                    {
                        f64::NAN
                    }
                    Source::Range(e) => net.edge_range(e),
                    Source::EdgeBus { edge, offset } => net.edge_bus(edge)[offset],
                    Source::RangeError { edge, offset } => net.edge_bus(edge)[offset] - net.edge_range(edge),
                    Source::RangeBand { edge, estimate, std, k } => {
                        let bus = net.edge_bus(edge);
                        bus[estimate] + k * bus[std]
                    }
                    Source::RangeErrorMax(offset) => (0..net.edge_count())
                        .filter(|&e| {
                            let i = net.edge_info(e);
                            i.has_observer && !i.from_reference && i.assigned
                        })
                        .map(|e| (net.edge_bus(e)[offset] - net.edge_range(e)).abs())
                        .fold(0.0, f64::max),
                    Source::Graph => net.active_graph() as f64,
                    Source::GraphEdges => net.active_topology().signature().len() as f64,
                    Source::Nothing => f64::NAN,
                };
                plot.values.push(v);
            }
        }
    }

    /// Sends the buffered rows.
    pub(super) fn send(&mut self, rec: &RecordingStream, time: &dyn Fn() -> TimeColumn) -> RecordingStreamResult<()> {
        for plot in &mut self.plots {
            let k = plot.sources.len();
            if k == 0 || plot.values.is_empty() {
                continue;
            }
            let rows = plot.values.len() / k;
            rec.send_columns(
                plot.path.as_str(),
                [time()],
                Scalars::new(plot.values.drain(..)).columns(std::iter::repeat_n(k, rows))?,
            )?;
        }
        Ok(())
    }
}
