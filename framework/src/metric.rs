//! Summary metrics: what a part declares the run's summary should say of a signal it writes.
//!
//! The summary knows no vehicle. A plant (or an inner loop) that has numbers worth a line of the
//! summary declares, when it is built, a [`Metric`] on a signal it writes
//! ([`BuildContext::summarize`](crate::build::BuildContext::summarize)): which numbers of the
//! signal, and how they are reduced over the samples t_1 … t_K of a run, per agent:
//!
//! | [`Reduction`] | value | in a sweep |
//! |---|---|---|
//! | `MaxAbs` | m_c = max_k \|s_c(t_k)\| (0 before the first sample) | a column, max over the agents |
//! | `Final` | m_c = s_c(t_K) | none |
//!
//! for each declared component c of the signal s. The summary shows a metric under its `key` in
//! each agent's entry of `summary.json`, as a number when it reduces one component and as a list
//! otherwise, and in the terminal table as one column per component. The paper's vehicle, for
//! instance, declares the largest |roll| and |pitch| and the final Euler angles of its published
//! `euler` signal.

use std::ops::Range;

/// How a metric reduces a signal's samples.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Reduction {
    /// The largest magnitude over the samples.
    MaxAbs,
    /// The value at the last sample.
    Final,
}

/// One metric of a signal.
#[derive(Clone, Debug, PartialEq)]
pub struct Metric {
    /// Its name in `summary.json` and, for a one-component `MaxAbs` metric, the sweep's column.
    pub key: String,
    /// The reduction.
    pub reduction: Reduction,
    /// The indices of the signal's numbers it reduces, in order.
    pub components: Vec<usize>,
    /// The terminal table's column header of each component.
    pub columns: Vec<String>,
    /// How the table's legend names the columns' unit (`angles in rad`); empty for none.
    pub unit: String,
}

impl Metric {
    /// max_k |s_c(t_k)| of one component c, under `key`, with its table column `column`.
    pub fn max_abs(key: impl Into<String>, component: usize, column: impl Into<String>) -> Self {
        Metric {
            key: key.into(),
            reduction: Reduction::MaxAbs,
            components: vec![component],
            columns: vec![column.into()],
            unit: String::new(),
        }
    }

    /// s_c(t_K) of the components in `components`, under `key`, with one table column each.
    pub fn final_value(key: impl Into<String>, components: Range<usize>, columns: &[&str]) -> Self {
        Metric {
            key: key.into(),
            reduction: Reduction::Final,
            components: components.collect(),
            columns: columns.iter().map(|c| c.to_string()).collect(),
            unit: String::new(),
        }
    }

    /// The same metric, with the unit the table's legend names (`angles in rad`).
    pub fn with_unit(mut self, unit: impl Into<String>) -> Self {
        self.unit = unit.into();
        self
    }

    /// Whether the metric is one number (one component).
    pub fn is_scalar(&self) -> bool {
        self.components.len() == 1
    }

    /// The metric's value before any sample.
    pub fn initial(&self) -> Vec<f64> {
        vec![0.0; self.components.len()]
    }

    /// Folds one sample `signal` (the whole signal's numbers) into `value`.
    #[inline]
    pub fn fold(&self, value: &mut [f64], signal: &[f64]) {
        for (v, &c) in value.iter_mut().zip(&self.components) {
            *v = match self.reduction {
                Reduction::MaxAbs => v.max(signal[c].abs()),
                Reduction::Final => signal[c],
            };
        }
    }

    /// Why the metric cannot reduce a signal of `dim` numbers, if it cannot.
    pub fn check(&self, dim: usize) -> Result<(), String> {
        if self.key.is_empty() {
            return Err("a summary metric needs a key".into());
        }
        if self.components.is_empty() {
            return Err(format!("summary metric `{}` reduces no component", self.key));
        }
        if self.columns.len() != self.components.len() {
            return Err(format!(
                "summary metric `{}` has {} table columns for {} components",
                self.key,
                self.columns.len(),
                self.components.len()
            ));
        }
        if let Some(c) = self.components.iter().find(|&&c| c >= dim) {
            return Err(format!("summary metric `{}` reduces component {c} of a signal of {dim} numbers", self.key));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn max_abs_keeps_the_largest_magnitude_and_final_the_last_value() {
        let peak = Metric::max_abs("max_abs_pitch", 1, "max|theta|");
        let last = Metric::final_value("final_euler", 0..3, &["phi(T)", "theta(T)", "psi(T)"]);
        let (mut p, mut l) = (peak.initial(), last.initial());
        for s in [[0.1, -0.3, 2.0], [-0.2, 0.25, -1.0], [0.05, -0.125, 0.5]] {
            peak.fold(&mut p, &s);
            last.fold(&mut l, &s);
        }
        assert_eq!(p, [0.3]);
        assert_eq!(l, [0.05, -0.125, 0.5]);
        assert!(peak.is_scalar() && !last.is_scalar());
    }

    #[test]
    fn a_metric_must_fit_its_signal() {
        assert_eq!(Metric::max_abs("roll", 0, "phi").check(3), Ok(()));
        assert_eq!(
            Metric::max_abs("yaw", 3, "psi").check(3),
            Err("summary metric `yaw` reduces component 3 of a signal of 3 numbers".into())
        );
        assert_eq!(
            Metric::final_value("euler", 0..3, &["phi"]).check(3),
            Err("summary metric `euler` has 1 table columns for 3 components".into())
        );
    }
}
