//! Sensitivities: the exact derivatives of a run's metric with respect to numbers of its spec.
//!
//! A sensitivity run is the run of a spec over dual numbers ([`Dual4`]): every number the engine
//! and the parts compute carries, beside its value, its derivatives with respect to up to four
//! parameters pₖ, by the chain rule applied operation by operation (forward-mode automatic
//! differentiation). At the end the metric m ([`SensitivityMetric`]) comes with ∂m/∂pₖ, exact to
//! rounding, in one run: no step size to choose, as finite differences need. More than four
//! parameters take one run per four.
//!
//! The parameters are spec paths, as a sweep writes them ([`SpecPath`]): gains
//! (`templates.quadrotor.protocol.SlotineLiFormation.k_1`, numbers a part declares as
//! [`Parameter`](crate::parameter::Parameter)) and initial conditions
//! (`agents[c0].initial.position[0]`); how each enters is [`seeds`]. What it needs of the model
//! is what [`DualSimulation`] needs: fixed-step RK4, ideal links, a time-driven schedule, and a
//! dual form of every part.
//!
//! [`finite_differences`] gives the central differences (m(p + h) − m(p − h)) / 2h of the same
//! metric, to check a derivative (`cohort sensitivity --check`).

mod metric;
pub mod seeds;

#[cfg(test)]
mod tests;

use std::sync::Arc;

pub use metric::{METRICS, MetricError, SensitivityMetric};

use crate::error::RunError;
use crate::lane::Dual4;
use crate::model::Model;
use crate::simulate::{DualMismatch, DualSimulation, RunStats};
use crate::spec::TimeSpec;
use crate::sweep::path::{PathError, SpecPath};
use crate::sweep::texts::SpecTexts;
use crate::sweep::value::Value;
use metric::MetricAccumulator;

/// Why a sensitivity cannot be computed.
#[derive(Debug, thiserror::Error)]
pub enum SensitivityError {
    /// A path does not name a value of the spec.
    #[error("{0}")]
    Path(PathError),
    /// A path names something else than one number.
    #[error("`{path}` must name one number to differentiate with respect to; it names {found}")]
    NotOneNumber {
        /// The path.
        path: String,
        /// What it names.
        found: String,
    },
    /// A path names a number its part reads as a plain number (not a `Parameter`).
    #[error(
        "`{path}` is not a number cohort can differentiate with respect to: its part reads it as a plain number, \
         not as a `cohort::parameter::Parameter` (as the Slotine–Li laws' gains and the `Offsets` formation's \
         offsets are; initial conditions always can be). The loader said: {loader}"
    )]
    NotAParameter {
        /// The path.
        path: String,
        /// What the loader said of the seeded spec.
        loader: String,
    },
    /// The spec does not load or assemble.
    #[error(transparent)]
    Spec(#[from] crate::error::SpecError),
    /// The model cannot run over dual numbers.
    #[error(transparent)]
    Mismatch(#[from] DualMismatch),
    /// The run stopped (a blow-up, a bound).
    #[error("the run stopped: {0}")]
    Run(#[from] RunError),
}

/// ∂m/∂p of one parameter.
#[derive(Clone, Debug, PartialEq)]
pub struct Derivative {
    /// The parameter's path.
    pub path: String,
    /// Its value in the spec.
    pub value: f64,
    /// ∂m/∂p.
    pub derivative: f64,
}

/// A metric of a run with its derivatives.
#[derive(Clone, Debug)]
pub struct Sensitivity {
    /// The metric.
    pub metric: SensitivityMetric,
    /// Its value.
    pub value: f64,
    /// ∂m/∂p, one per parameter, in the order asked.
    pub derivatives: Vec<Derivative>,
    /// The dual runs' statistics (one per four parameters).
    pub runs: Vec<RunStats>,
}

/// The metric of the spec `texts` with its derivatives with respect to the numbers at `wrt`
/// (`[*]` expanded; any count: one dual run per four).
pub fn sensitivity(
    texts: &SpecTexts,
    wrt: &[SpecPath],
    metric: SensitivityMetric,
) -> Result<Sensitivity, SensitivityError> {
    let mut paths = Vec::new();
    for p in wrt {
        paths.extend(texts.expand(p).map_err(SensitivityError::Path)?);
    }
    let time = time_of(texts)?;
    let mut out = Sensitivity { metric, value: f64::NAN, derivatives: Vec::new(), runs: Vec::new() };
    // with no parameter, one run for the value
    let chunks: Vec<&[SpecPath]> = if paths.is_empty() { vec![&[]] } else { paths.chunks(4).collect() };
    for chunk in chunks {
        let seeded = seeds::seed(texts, chunk)?;
        let (m, stats) = run_metric(seeded.model, time.clone(), &seeded.x_tangents, metric)?;
        out.value = m.value;
        for (k, path) in chunk.iter().enumerate() {
            out.derivatives.push(Derivative {
                path: path.to_string(),
                value: seeded.values[k],
                derivative: m.tangent[k],
            });
        }
        out.runs.push(stats);
    }
    Ok(out)
}

/// (m(p + h) − m(p − h)) / 2h for each path p, with h = `relative_step` · max(|p|, 1): what
/// the exact derivatives are checked against.
pub fn finite_differences(
    texts: &SpecTexts,
    wrt: &[SpecPath],
    metric: SensitivityMetric,
    relative_step: f64,
) -> Result<Vec<Derivative>, SensitivityError> {
    let time = time_of(texts)?;
    let mut out = Vec::new();
    for p in wrt {
        for path in texts.expand(p).map_err(SensitivityError::Path)? {
            let value = seeds::number_at(texts, &path)?;
            let h = relative_step * value.abs().max(1.0);
            let at = |v: f64| -> Result<f64, SensitivityError> {
                let model = seeds::model_with(texts, Some((&path, Value::Float(v))))?;
                Ok(run_metric(Arc::new(model), time.clone(), &[], metric)?.0.value)
            };
            let derivative = (at(value + h)? - at(value - h)?) / (2.0 * h);
            out.push(Derivative { path: path.to_string(), value, derivative });
        }
    }
    Ok(out)
}

/// The spec's time settings.
fn time_of(texts: &SpecTexts) -> Result<TimeSpec, SensitivityError> {
    Ok(texts.load().map_err(SensitivityError::Spec)?.spec.time)
}

/// The metric of one dual run of `model`.
fn run_metric(
    model: Arc<Model>,
    time: TimeSpec,
    x_tangents: &[(usize, [f64; 4])],
    metric: SensitivityMetric,
) -> Result<(Dual4, RunStats), SensitivityError> {
    let mut sim = DualSimulation::new(model, time, x_tangents)?;
    let mut acc = MetricAccumulator::new(metric);
    let stats = sim.run(|view, bodies| acc.sample(view, bodies))?;
    Ok((acc.value(), stats))
}
