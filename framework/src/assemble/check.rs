//! Checking what a spec's types cannot say: times that fit together, names that are unique and
//! spellable, initial conditions, references that exist. (Single numbers are valid by their
//! types already: [`crate::spec::Positive`] and its kin reject a bad one while the spec is
//! parsed.)

use std::collections::BTreeSet;

use nalgebra::Vector3;

use super::report::Reporter;
use crate::build::World;
use crate::error::SpecError;
use crate::graph::list;
use crate::medium::Media;
use crate::random::RunSeed;
use crate::spec::{IntegratorSpec, LoadedSpec, NetworkSpec, Origin, TimeSpec, finite_vector};

/// What the checks establish: the world, the nodes' names and who leads.
pub(super) struct Checked {
    pub(super) world: World,
    pub(super) agent_names: Vec<String>,
    pub(super) reference_names: Vec<String>,
    /// The node (n + reference index) each agent receives from as its leader, if any.
    pub(super) leader_of: Vec<Option<usize>>,
}

impl Checked {
    /// The agents that have a reference.
    pub(super) fn leaders(&self) -> Vec<usize> {
        (0..self.agent_names.len()).filter(|&i| self.leader_of[i].is_some()).collect()
    }
}

/// Checks the spec's times, recording, tolerances, names, initial conditions and reference links.
pub(super) fn check(loaded: &LoadedSpec, report: &Reporter<'_>) -> Result<Checked, SpecError> {
    let spec = &loaded.spec;
    check_time(&spec.time, report)?;
    check_recording(spec, report)?;
    check_tolerances(spec, report)?;
    let seed = RunSeed(spec.seed.unwrap_or(0));
    let world = World {
        gravity: Vector3::from(finite_vector(spec.world.gravity)),
        seed,
        media: Media::new(&spec.world.media, seed),
    };
    if spec.agents.is_empty() {
        return Err(report.invalid("agents", "the network has no agent; list at least one", &[], "agents"));
    }
    let agent_names: Vec<String> = spec.agents.iter().map(|a| a.name.clone()).collect();
    let reference_names: Vec<String> = spec.references.keys().cloned().collect();
    check_names(loaded, &agent_names, &reference_names, report)?;
    check_initial_conditions(spec, report)?;
    let leader_of = leaders(spec, &reference_names, report)?;
    Ok(Checked { world, agent_names, reference_names, leader_of })
}

fn check_time(t: &TimeSpec, report: &Reporter<'_>) -> Result<(), SpecError> {
    for (field, v) in [("step", t.step), ("duration", t.duration), ("sample_period", t.sample_period)] {
        if !(v.is_finite() && v > 0.0) {
            return Err(report.invalid(
                format!("time.{field}"),
                format!("must be a positive number of seconds, got {v}"),
                &["time".into()],
                field,
            ));
        }
    }
    if t.step > t.duration {
        return Err(report.invalid(
            "time.step",
            format!(
                "is {} s, longer than the whole run (`duration: {}`); a step is at most the duration",
                t.step, t.duration
            ),
            &["time".into()],
            "step",
        ));
    }
    const MAX_SAMPLES: f64 = 1e8;
    if t.duration / t.sample_period > MAX_SAMPLES || t.duration / t.step > 1e11 {
        return Err(report.invalid(
            "time",
            format!(
                "{} s at a step of {} s sampled every {} s is more than this program will run (at most 1e11 steps and 1e8 samples)",
                t.duration, t.step, t.sample_period
            ),
            &["time".into()],
            "duration",
        ));
    }
    check_integrator(t, report)
}

/// The Dormand–Prince step limits, in order and within the run.
fn check_integrator(t: &TimeSpec, report: &Reporter<'_>) -> Result<(), SpecError> {
    let IntegratorSpec::DormandPrince { min_step, max_step, initial_step, .. } = t.integrator else {
        return Ok(());
    };
    let at = ["time".to_string()];
    let bad = |field: &str, message: String| {
        report.invalid(format!("time.integrator.{field}"), message, &at, &format!("integrator.{field}"))
    };
    let min = min_step.map_or(1e-10 * t.duration, |h| h.get());
    let max = max_step.map_or(t.duration, |h| h.get());
    if min > max {
        return Err(bad("min_step", format!("is {min} s, longer than max_step ({max} s); min_step ≤ max_step")));
    }
    if min > t.duration {
        return Err(bad("min_step", format!("is {min} s, longer than the whole run (`duration: {}`)", t.duration)));
    }
    if let Some(h) = initial_step.map(|h| h.get())
        && !(min..=max).contains(&h)
    {
        return Err(bad("initial_step", format!("is {h} s, outside [min_step, max_step] = [{min}, {max}] s")));
    }
    Ok(())
}

/// The trail's period when there is a trail, and its number of points.
fn check_recording(spec: &NetworkSpec, report: &Reporter<'_>) -> Result<(), SpecError> {
    let trail = &spec.recording.trail;
    let at = ["recording".to_string()];
    let length = trail.length.get();
    if length > 0.0 && !(trail.period.is_finite() && trail.period > 0.0) {
        return Err(report.invalid(
            "recording.trail.period",
            format!("must be a positive number of seconds, got {} (for no trail, set `length: 0`)", trail.period),
            &at,
            "period",
        ));
    }
    if length > 0.0 && length / trail.period > 1e6 {
        return Err(report.invalid(
            "recording.trail",
            format!(
                "would keep {:.0} points per agent; at most 1e6 (lengthen `period` or shorten `length`)",
                length / trail.period
            ),
            &at,
            "trail",
        ));
    }
    Ok(())
}

fn check_tolerances(spec: &NetworkSpec, report: &Reporter<'_>) -> Result<(), SpecError> {
    let r = &spec.report;
    for (k, tol) in r.formation_tolerances.iter().chain(r.range_tolerance.iter()).enumerate() {
        if !(tol.is_finite() && *tol > 0.0) {
            return Err(report.invalid(
                format!("report (tolerance {k})"),
                format!("a tolerance must be a positive number, got {tol}"),
                &[],
                "report",
            ));
        }
    }
    Ok(())
}

fn valid_name(name: &str) -> bool {
    !name.is_empty() && name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
}

/// Every agent's and reference's name is spellable and used once.
fn check_names(
    loaded: &LoadedSpec,
    agents: &[String],
    references: &[String],
    report: &Reporter<'_>,
) -> Result<(), SpecError> {
    let mut seen = BTreeSet::new();
    for name in agents.iter().chain(references) {
        if !valid_name(name) {
            let (anchors, path, whose) = match loaded.origin.get(&format!("agents/{name}")) {
                Some(Origin::Group(prefix)) => (
                    vec!["agents".into(), format!("\"{name}\"")],
                    "prefix".to_string(),
                    format!(" (made from the prefix {prefix:?} of a group)"),
                ),
                _ => (Vec::new(), format!("\"{name}\""), String::new()),
            };
            return Err(report.invalid(
                format!("name `{name}`"),
                format!("a name is made of ASCII letters, digits, `_` and `-`{whose}"),
                &anchors,
                &path,
            ));
        }
        if !seen.insert(name.as_str()) {
            // a group's agent is found through its group, which comes after the agents
            let from_group = loaded.origin.contains_key(&format!("agents/{name}"));
            let anchors: Vec<String> = if from_group { vec!["agents".into(), format!("\"{name}\"")] } else { vec![] };
            return Err(report.invalid(
                format!("name `{name}`"),
                format!("`{name}` is used twice: give each agent and reference a name of its own"),
                &anchors,
                if from_group { "" } else { name },
            ));
        }
    }
    Ok(())
}

fn check_initial_conditions(spec: &NetworkSpec, report: &Reporter<'_>) -> Result<(), SpecError> {
    for a in &spec.agents {
        if let Some((field, k, v)) = a.initial.first_non_finite() {
            return Err(report.invalid(
                format!("agents `{}`.initial.{field}[{k}]", a.name),
                format!("is {v}; an initial condition holds finite numbers only"),
                &["agents".into(), format!("\"{}\"", a.name)],
                &format!("initial.{field}"),
            ));
        }
    }
    Ok(())
}

/// The reference each agent's link names, as a node index (n + its index among the references).
fn leaders(spec: &NetworkSpec, references: &[String], report: &Reporter<'_>) -> Result<Vec<Option<usize>>, SpecError> {
    let n = spec.agents.len();
    let mut leader_of = vec![None; n];
    for (i, a) in spec.agents.iter().enumerate() {
        let Some(link) = &a.reference else { continue };
        let Some(r) = references.iter().position(|r| *r == link.name) else {
            return Err(report.invalid(
                format!("agents `{}`.reference.name", a.name),
                format!(
                    "names `{}`, which is not a reference; the references are {}",
                    link.name,
                    if references.is_empty() { "none (add a `references` map)".into() } else { list(references) }
                ),
                &[format!("\"{}\"", a.name)],
                &format!("\"{}\"", link.name),
            ));
        };
        leader_of[i] = Some(n + r);
    }
    Ok(leader_of)
}
