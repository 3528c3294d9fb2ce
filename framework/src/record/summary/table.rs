//! The summary as a table for a terminal.

use std::fmt::Write as _;

use super::types::{DEFAULT_RANGE_TOLERANCE, Summary};

/// How many rows of each list the terminal table shows; `summary.json` holds them all.
const TABLE_ROWS: usize = 12;

/// The narrowest column of a metric; a wider header widens its column.
const METRIC_WIDTH: usize = 9;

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
        self.switch_lines(&mut out);
        let labels = &self.inputs;
        // the metrics' columns only if some value is not zero (a vehicle that never turned)
        let metrics: &[crate::metric::Metric] =
            if self.agents.iter().any(|a| a.metrics.any_nonzero()) { &self.metrics } else { &[] };
        let width = |column: &str| column.chars().count().max(METRIC_WIDTH);
        let _ = write!(out, "\n  {:<8}", "agent");
        for column in metrics.iter().flat_map(|m| &m.columns) {
            let _ = write!(out, " {column:>w$}", w = width(column));
        }
        let _ = write!(out, " {:>11}", "form.err(T)");
        for l in labels {
            let _ = write!(out, " {:>11}", format!("peak {l}"));
        }
        let _ = writeln!(out);
        let mut units: Vec<&str> = Vec::new();
        for m in metrics.iter().filter(|m| !m.unit.is_empty()) {
            if !units.contains(&m.unit.as_str()) {
                units.push(&m.unit);
            }
        }
        units.push("errors in m");
        let _ = writeln!(out, "  ({}, inputs in their plants' units)", units.join(", "));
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
            for m in metrics {
                let values = a.metrics.get(&m.key);
                for (k, column) in m.columns.iter().enumerate() {
                    let w = width(column);
                    let _ = match values.and_then(|v| v.get(k)) {
                        Some(v) => write!(out, " {v:>w$.4}"),
                        None => write!(out, " {:>w$}", "-"),
                    };
                }
            }
            let error = a.final_formation_error.map(|e| format!("{e:.2e}")).unwrap_or_else(|| "-".into());
            let _ = write!(out, " {error:>11}");
            for l in labels {
                let v = a.peak_inputs.get(l).map(|v| format!("{v:.3}")).unwrap_or_else(|| "-".into());
                let _ = write!(out, " {v:>11}");
            }
            let _ = writeln!(out);
        }
        for f in self.flags.iter().filter(|f| f.peaks.is_empty()).take(TABLE_ROWS) {
            let _ = writeln!(
                out,
                "  note: {} raised `{}` first at {:.3} s, last at {:.3} s, in {} samples ({:.3} s in all)",
                f.agent, f.flag, f.first, f.last, f.samples, f.time_raised
            );
        }
        let notes = self.flags.iter().filter(|f| f.peaks.is_empty()).count();
        if notes > TABLE_ROWS {
            let _ = writeln!(out, "  ... and {} more notes (summary.json lists them)", notes - TABLE_ROWS);
        }
        if let Some(sep) = &self.separation {
            let _ = writeln!(
                out,
                "  closest approach: {} and {}, {:.3} m apart at {:.2} s{}",
                sep.agents[0],
                sep.agents[1],
                sep.min_distance,
                sep.t,
                sep.safety_radius.map(|r| format!(" (safety radius {r} m)")).unwrap_or_default()
            );
        }
        for w in self.warnings.iter().take(TABLE_ROWS) {
            let _ = writeln!(out, "  warning: {w}");
        }
        if self.warnings.len() > TABLE_ROWS {
            let _ =
                writeln!(out, "  ... and {} more warnings (summary.json lists them)", self.warnings.len() - TABLE_ROWS);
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

impl Summary {
    /// One line per switch (at most [`TABLE_ROWS`]): when, to which graph, the edges it added
    /// and removed, and the largest active range error right after it when there are range
    /// observers.
    fn switch_lines(&self, out: &mut String) {
        let after = self.range.as_ref().map_or(&[][..], |r| r.after_switches.as_slice());
        for s in self.switches.iter().take(TABLE_ROWS) {
            let error = after
                .iter()
                .find(|a| a.t == s.t)
                .map(|a| format!("; largest active range error {:.3e} m", a.max_range_error))
                .unwrap_or_default();
            let _ = writeln!(out, "  switch to {} at {:.2} s: {}{error}", s.graph, s.t, s.changes());
        }
        if self.switches.len() > TABLE_ROWS {
            let _ =
                writeln!(out, "  ... and {} more switches (summary.json lists them)", self.switches.len() - TABLE_ROWS);
        }
    }
}
