//! A sweep's derivatives: each run's exact ∂metric/∂p for the paths of the sweep file's
//! `sensitivity` ([`crate::sensitivity`]), one column per path after the metrics.

use super::execute::{PreparedSweep, edited};
use super::table::Column;
use super::value::{Cell, ColumnKind};
use super::vary::PlannedRun;

impl PreparedSweep {
    /// The columns of the derivatives: the metric's own (unless a metric column is already it),
    /// then `d(metric)/d(path)` per path.
    pub(crate) fn sensitivity_columns(&self) -> Vec<Column> {
        let Some((metric, paths)) = &self.sensitivity else { return Vec::new() };
        let mut out = Vec::new();
        if self.metric_has_own_column() {
            out.push(Column { name: metric.name().into(), kind: ColumnKind::Float });
        }
        out.extend(paths.iter().map(|p| Column { name: format!("d({metric})/d({p})"), kind: ColumnKind::Float }));
        out
    }

    fn metric_has_own_column(&self) -> bool {
        self.sensitivity.as_ref().is_some_and(|(m, _)| !self.metrics.columns().iter().any(|(n, _)| n == m.name()))
    }

    /// The sensitivity's cells of a run that ended well: the metric (unless a metric column is
    /// already it) and its derivatives; null for a run that did not end well, or where the
    /// derivatives could not be computed (the reason is then the row's `message`).
    pub(crate) fn sensitivity_cells(&self, run: &PlannedRun, ok: bool, message: &mut String) -> Vec<Cell> {
        let Some((metric, paths)) = &self.sensitivity else { return Vec::new() };
        let own = self.metric_has_own_column();
        let nulls = || vec![Cell::Null; paths.len() + usize::from(own)];
        if !ok {
            return nulls();
        }
        let texts = match edited(&self.base, run) {
            Ok(t) => t,
            Err(e) => {
                *message = format!("sensitivity: {e}");
                return nulls();
            }
        };
        match crate::sensitivity::sensitivity(&texts, paths, *metric) {
            Ok(s) => own
                .then_some(Cell::Float(s.value))
                .into_iter()
                .chain(s.derivatives.iter().map(|d| Cell::Float(d.derivative)))
                .collect(),
            Err(e) => {
                *message = format!("sensitivity: {e}");
                nulls()
            }
        }
    }
}
