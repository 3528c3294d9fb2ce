//! A run's metrics: the columns of a results row taken from its summary.

use crate::metric::Reduction;
pub use crate::record::Status;
use crate::record::Summary;

use super::value::{Cell, ColumnKind};

/// The metric columns of a sweep, fixed from its base network (so that every shard has the
/// same): settle times per tolerance, range errors, formation errors, peak inputs, the
/// one-number `MaxAbs` metrics the agents' parts declare ([`crate::metric`]: a vehicle's
/// `max_abs_roll`, `max_abs_pitch`), the peaks of [`Role::Peak`](crate::signal::Role::Peak)
/// signals; each the largest over the agents; and `min_separation`, the smallest distance
/// between two agents over the run (networks of two agents or more).
#[derive(Clone, Debug, PartialEq)]
pub struct MetricColumns {
    tolerances: Vec<f64>,
    range_settle: bool,
    range: bool,
    inputs: Vec<String>,
    declared: Vec<String>,
    peaks: Vec<String>,
    separation: bool,
}

impl MetricColumns {
    /// The columns for runs shaped like this (empty or finished) summary.
    pub fn from_summary(s: &Summary, tolerances: &[f64], range_tolerance: Option<f64>) -> Self {
        let mut peaks: Vec<String> = Vec::new();
        for a in &s.agents {
            for k in a.peaks.keys() {
                if !peaks.contains(k) {
                    peaks.push(k.clone());
                }
            }
        }
        MetricColumns {
            tolerances: tolerances.to_vec(),
            range_settle: s.range.is_some() && range_tolerance.is_some(),
            range: s.range.is_some(),
            inputs: s.inputs.clone(),
            declared: s
                .metrics
                .iter()
                .filter(|m| m.reduction == Reduction::MaxAbs && m.is_scalar())
                .map(|m| m.key.clone())
                .collect(),
            peaks,
            separation: s.agents.len() >= 2,
        }
    }

    /// The names and types of the metric columns, then `status`, `message`, `t_end`.
    pub fn columns(&self) -> Vec<(String, ColumnKind)> {
        let mut out = Vec::new();
        let f = |n: String| (n, ColumnKind::Float);
        for t in &self.tolerances {
            out.push(f(format!("formation_settle_{t}")));
        }
        if self.range_settle {
            out.push(f("range_settle".into()));
        }
        if self.range {
            out.push(f("range_final_error".into()));
        }
        out.push(f("formation_final_error".into()));
        out.push(f("formation_peak_error".into()));
        if self.separation {
            out.push(f("min_separation".into()));
        }
        for i in &self.inputs {
            out.push(f(format!("peak_{i}")));
        }
        for key in &self.declared {
            out.push(f(key.clone()));
        }
        for p in &self.peaks {
            out.push(f(format!("peak_{p}")));
        }
        out.push(("status".into(), ColumnKind::Text));
        out.push(("message".into(), ColumnKind::Text));
        out.push(f("t_end".into()));
        out
    }

    /// The cells of a run, in the order of [`columns`](MetricColumns::columns). The summary
    /// of a run that stopped holds what it saw until then; settle times are then null.
    pub fn cells(&self, summary: Option<&Summary>, status: Status, message: &str, t_end: f64) -> Vec<Cell> {
        let mut out = Vec::new();
        let ok = status == Status::Ok;
        let max = |f: &dyn Fn(&crate::record::AgentSummary) -> Option<f64>| -> Cell {
            summary.and_then(|s| s.agents.iter().filter_map(f).reduce(f64::max)).into()
        };
        for t in &self.tolerances {
            let settle = summary.and_then(|s| s.formation.iter().find(|x| x.tolerance == *t)).and_then(|x| x.after);
            out.push(if ok { settle.into() } else { Cell::Null });
        }
        let range = summary.and_then(|s| s.range.as_ref());
        if self.range_settle {
            out.push(if ok { range.and_then(|r| r.settle.as_ref()).and_then(|s| s.after).into() } else { Cell::Null });
        }
        if self.range {
            out.push(range.map(|r| r.final_max_error).into());
        }
        out.push(max(&|a| a.final_formation_error));
        out.push(max(&|a| a.peak_formation_error));
        if self.separation {
            out.push(summary.and_then(|s| s.separation.as_ref()).map(|s| s.min_distance).into());
        }
        for i in &self.inputs {
            out.push(max(&|a| a.peak_inputs.get(i).copied()));
        }
        for key in &self.declared {
            out.push(max(&|a| a.metrics.get(key).map(|v| v[0])));
        }
        for p in &self.peaks {
            out.push(max(&|a| a.peaks.get(p).copied()));
        }
        out.push(Cell::Text(status.as_str().into()));
        out.push(if message.is_empty() { Cell::Null } else { Cell::Text(message.into()) });
        out.push(Cell::Float(t_end));
        out
    }
}
