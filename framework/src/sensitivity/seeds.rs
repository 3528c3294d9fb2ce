//! How the parameters of a sensitivity run get their tangents.
//!
//! A path of the spec names one number p. Parameter k of the run's four enters as a variable,
//! ∂p/∂pₖ = 1, by one of two routes:
//!
//! - **an initial condition** (`agents[…].initial…`, `groups[…].initial…`): it sets x(0), so the
//!   run starts with ∂x(0)/∂pₖ. The plants' maps from the spec's initial conditions to x(0) are
//!   taken from the models at p ± h, h a power of two near 2⁻²⁰ |p|, so that p ± h and their
//!   difference are exact: for a plant whose x(0) is p itself (positions, velocities, angles,
//!   a group's grid) the tangent is exactly 1;
//! - **a gain** (any other number): the spec's text is written with `Tangent(p, k)` in its place
//!   ([`crate::parameter`]), and the part that reads it as a [`Parameter`] computes with the
//!   variable. A field that is a plain `f64` refuses that form, and the run says the number is
//!   not one cohort can differentiate.
//!
//! [`Parameter`]: crate::parameter::Parameter

use std::sync::Arc;

use super::SensitivityError;
use crate::error::SpecError;
use crate::model::Model;
use crate::run::RunState;
use crate::sweep::packing::starts_only;
use crate::sweep::path::SpecPath;
use crate::sweep::texts::SpecTexts;
use crate::sweep::value::Value;

/// The parameters of one dual run: the spec written with its gains seeded, and x(0)'s tangents.
pub(crate) struct Seeded {
    /// The model, with its seeded gains.
    pub model: Arc<Model>,
    /// ∂x_i(0)/∂pₖ, for the numbers of x(0) an initial condition moves.
    pub x_tangents: Vec<(usize, [f64; 4])>,
    /// The value of each parameter.
    pub values: Vec<f64>,
}

/// The one number written at `path`.
pub fn number_at(texts: &SpecTexts, path: &SpecPath) -> Result<f64, SensitivityError> {
    // a misspelt field is named with the fields its type has
    texts.check_known(path).map_err(SensitivityError::Path)?;
    let numbers = texts.numbers(path).map_err(SensitivityError::Path)?;
    match numbers.as_deref() {
        Some([p]) => Ok(*p),
        Some(many) => {
            Err(SensitivityError::NotOneNumber { path: path.to_string(), found: format!("{} numbers", many.len()) })
        }
        None => Err(SensitivityError::NotOneNumber {
            path: path.to_string(),
            found: "nothing written (write the number in the spec to differentiate with respect to it)".into(),
        }),
    }
}

/// The spec's texts with `value` written at `path`, loaded and assembled.
pub(crate) fn model_with(texts: &SpecTexts, path: Option<(&SpecPath, Value)>) -> Result<Model, SensitivityError> {
    let mut texts = texts.clone();
    if let Some((path, value)) = path {
        texts.set(path, &value).map_err(SensitivityError::Path)?;
    }
    let loaded = texts.load().map_err(SensitivityError::Spec)?;
    Model::assemble(&loaded).map_err(SensitivityError::Spec)
}

/// A step h of p that p ± h and (p + h) − (p − h) hold exactly: a power of two, 2⁻²⁰ of p's
/// binade (2⁻²⁰ for p = 0).
pub(crate) fn exact_step(p: f64) -> f64 {
    let binade = if p == 0.0 { 0 } else { p.abs().log2().floor() as i32 };
    2f64.powi(binade - 20)
}

/// Seeds the parameters `paths` (at most four) of the spec: parameter k is `paths[k]`.
pub(crate) fn seed(texts: &SpecTexts, paths: &[SpecPath]) -> Result<Seeded, SensitivityError> {
    let mut seeded = texts.clone();
    let mut initial = Vec::new();
    let mut values = Vec::new();
    for (k, path) in paths.iter().enumerate() {
        let p = number_at(texts, path)?;
        values.push(p);
        if starts_only(&path.segments) {
            initial.push((k, path, p));
        } else {
            seeded
                .set(path, &Value::Raw(format!("{}({p:?}, {k})", crate::parameter::TANGENT)))
                .map_err(SensitivityError::Path)?;
        }
    }
    let gains: Vec<SpecPath> = paths.iter().filter(|p| !starts_only(&p.segments)).cloned().collect();
    let loaded = seeded.load().map_err(|e| {
        // where a field is a plain number the loader refuses `Tangent(..)`: say which path it is
        let gain = match &e {
            SpecError::Parse { file, location, .. } => first_gain_at(&seeded, &gains, file, location.clone()),
            _ => None,
        };
        match gain {
            Some(path) => SensitivityError::NotAParameter { path: path.to_string(), loader: e.to_string() },
            None => SensitivityError::Spec(e),
        }
    })?;
    let model = Model::assemble(&loaded).map_err(SensitivityError::Spec)?;
    let mut x_tangents: Vec<(usize, [f64; 4])> = Vec::new();
    for (k, path, p) in initial {
        let h = exact_step(p);
        let x_at = |v: f64| -> Result<Vec<f64>, SensitivityError> {
            let m = model_with(texts, Some((path, Value::Float(v))))?;
            Ok(RunState::new(&m, m.seed()).x().to_vec())
        };
        let (plus, minus) = (x_at(p + h)?, x_at(p - h)?);
        if plus.len() != model.state_dim() || minus.len() != model.state_dim() {
            return Err(SensitivityError::NotAParameter {
                path: path.to_string(),
                loader: "moving it changes the size of the state".into(),
            });
        }
        for (i, (a, b)) in plus.iter().zip(&minus).enumerate() {
            let d = (a - b) / (2.0 * h);
            if d != 0.0 {
                match x_tangents.iter_mut().find(|(j, _)| *j == i) {
                    Some((_, t)) => t[k] = d,
                    None => {
                        let mut t = [0.0; 4];
                        t[k] = d;
                        x_tangents.push((i, t));
                    }
                }
            }
        }
    }
    Ok(Seeded { model: Arc::new(model), x_tangents, values })
}

/// The gain among `paths` whose value holds `location`, if any.
fn first_gain_at<'p>(
    texts: &SpecTexts,
    paths: &'p [SpecPath],
    file: &std::path::Path,
    location: crate::error::Location,
) -> Option<&'p SpecPath> {
    let writes: Vec<(SpecPath, Value)> = paths.iter().map(|p| (p.clone(), Value::Float(0.0))).collect();
    let found = texts.written_at(&writes, file, location)?;
    paths.iter().find(|p| *p == found)
}
