//! What a sensitivity run differentiates: a smooth metric of the run, computed over dual numbers.
//!
//! With e_i(t) = ξ_i − ξ_id the formation error of agent i ([`RunView::formation_error_of`]: its
//! position less the mean of its neighbours' plus their offsets, over the active graph), and
//! t_0 = 0 < t_1 < … < t_K = T the sampling times (each `sample_period`, and the end):
//!
//! | metric | value |
//! |---|---|
//! | `formation_final_error` | max_i ‖e_i(T)‖, the sweep's column of that name |
//! | `formation_integrated_error` | Σ_k (t_k − t_{k−1}) (f_k + f_{k−1}) / 2 with f_k = Σ_i ‖e_i(t_k)‖², the trapezoid rule for ∫₀ᵀ Σ_i ‖e_i‖² dt |
//!
//! Both are differentiable in the parameters wherever the run is (the max at T where one agent
//! has the largest error, the norm where it is not zero). Step-like metrics are not: a settle
//! time jumps when an error crosses its tolerance, so its derivative is zero or undefined, and a
//! status is not a number. Asked for one, [`SensitivityMetric::parse`] says so.

use std::fmt;
use std::str::FromStr;

use crate::body::BodyState;
use crate::lane::{Dual4, Real, norm_squared};
use crate::run::RunView;

/// A smooth metric of a run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SensitivityMetric {
    /// max_i ‖e_i(T)‖.
    FormationFinalError,
    /// ∫₀ᵀ Σ_i ‖e_i‖² dt, by the trapezoid rule over the samples.
    FormationIntegratedError,
}

/// The metrics a sensitivity run can differentiate, by name.
pub const METRICS: [(&str, SensitivityMetric); 2] = [
    ("formation_final_error", SensitivityMetric::FormationFinalError),
    ("formation_integrated_error", SensitivityMetric::FormationIntegratedError),
];

/// A metric name that cannot be differentiated, and why.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("`{name}` {why}")]
pub struct MetricError {
    /// The name asked for.
    pub name: String,
    /// Why, and what would be valid.
    pub why: String,
}

impl SensitivityMetric {
    /// The metric of a name, or why it has no derivative.
    pub fn parse(name: &str) -> Result<Self, MetricError> {
        if let Some((_, m)) = METRICS.iter().find(|(n, _)| *n == name) {
            return Ok(*m);
        }
        let valid = METRICS.map(|(n, _)| format!("`{n}`")).join(", ");
        let why = if name.starts_with("formation_settle") || name == "range_settle" {
            format!(
                "is a settle time: it jumps when an error crosses its tolerance, so its derivative is zero \
                 or undefined. Ask for a smooth metric: {valid}"
            )
        } else if name == "status" || name == "message" || name == "t_end" {
            format!("is not a smooth function of the parameters. Ask for {valid}")
        } else {
            format!("is not a metric a sensitivity run computes; it computes {valid}")
        };
        Err(MetricError { name: name.to_string(), why })
    }

    /// Its name.
    pub fn name(self) -> &'static str {
        METRICS.iter().find(|(_, m)| *m == self).map_or("?", |(n, _)| n)
    }
}

impl fmt::Display for SensitivityMetric {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for SensitivityMetric {
    type Err = MetricError;
    fn from_str(s: &str) -> Result<Self, MetricError> {
        Self::parse(s)
    }
}

/// The metric accumulated over the samples of one run, with its derivatives.
pub(crate) struct MetricAccumulator {
    metric: SensitivityMetric,
    value: Dual4,
    previous: Option<(f64, Dual4)>,
}

impl MetricAccumulator {
    pub fn new(metric: SensitivityMetric) -> Self {
        MetricAccumulator { metric, value: Dual4::splat(0.0), previous: None }
    }

    /// One sample: the run's values and its bodies with their derivatives at `view.t()`.
    pub fn sample(&mut self, view: &RunView<'_>, bodies: &[BodyState<Dual4>]) {
        let t = view.t();
        let errors = (0..view.agent_count()).filter_map(|i| view.formation_error_of(bodies, i, t));
        match self.metric {
            SensitivityMetric::FormationFinalError => {
                self.value = errors.map(|e| norm_squared(&e).sqrt()).fold(Dual4::splat(0.0), |m, e| m.max(e));
            }
            SensitivityMetric::FormationIntegratedError => {
                let f = errors.fold(Dual4::splat(0.0), |s, e| s + norm_squared(&e));
                if let Some((t0, f0)) = self.previous {
                    self.value += (f + f0) * (0.5 * (t - t0));
                }
                self.previous = Some((t, f));
            }
        }
    }

    /// The metric with its derivatives.
    pub fn value(&self) -> Dual4 {
        self.value
    }
}
