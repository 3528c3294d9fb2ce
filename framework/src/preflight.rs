//! Preflight: what a run will ask of its plants, evaluated before any run.
//!
//! Every agent is asked, sooner or later, to move as its reference and its formation slot say:
//! ξ_d(t) = ξ_r(t) + p_i(t), where r is the reference its leader (or it) follows. The laws feed
//! this motion forward, so a plant that cannot realise ξ̈_d (an AUV asked to hover, which needs
//! its thrust axis vertical) fails on it whatever the gains. [`demand_warnings`] samples the
//! motion over the run and asks each agent's inner loop ([`InnerLoop::demand_issue`]), so that
//! `cohort check` can warn, with the agent, the time and the remedy, before a run dies there.
//!
//! [`angle_warnings`] looks at the graphs instead: a law that brings its yaw to consensus with a
//! neighbour that does not control its own yaw (an AUV, whose yaw follows its course and winds
//! as it turns) makes the receiver follow that winding yaw.
//!
//! The reference's acceleration is its velocity's central difference (the engine does not know
//! which signal of a reference carries its derivatives); the formation's come from the
//! formation itself.
//!
//! [`InnerLoop::demand_issue`]: crate::inner_loop::InnerLoop::demand_issue

use nalgebra::Vector3;

use crate::inner_loop::{Demand, DemandIssue};
use crate::model::Model;
use crate::protocol::AngleConsensus;

/// Agent `agent`'s first issue with its demanded motion, and for how long the run asks it.
#[derive(Clone, Debug, PartialEq)]
pub struct DemandWarning {
    /// The agent's index.
    pub agent: usize,
    /// The first sampled time with an issue, s.
    pub first: f64,
    /// The time with an issue in all (the number of such samples times the sampling step), s.
    pub duration: f64,
    /// The issue at `first`.
    pub issue: DemandIssue,
}

/// The step of the central difference of a reference's velocity, s.
const DIFFERENCE_STEP: f64 = 1e-4;

/// The most agent-times [`run_demand_warnings`] evaluates: 200 000 (a 10 000-agent swarm is
/// sampled 20 times, the paper's six agents every 0.01 s of a 20 s run).
pub const DEMAND_BUDGET: usize = 200_000;

/// The warnings `cohort check` gives for a run of `duration` s sampled every `sample_period` s:
/// [`demand_warnings`] at the samples (at most [`DEMAND_BUDGET`] agent-times, at least 20).
pub fn run_demand_warnings(model: &Model, duration: f64, sample_period: f64) -> Vec<DemandWarning> {
    let wanted = (duration / sample_period).ceil() as usize;
    let samples = wanted.min(DEMAND_BUDGET / model.agent_count().max(1)).max(20);
    demand_warnings(model, duration, samples)
}

/// Samples ξ_d of every agent of `model` at `samples` + 1 times over [0, `duration`] and returns
/// one warning per agent whose inner loop has an issue with it. A leaderless network has no
/// absolute motion to check: it gives none.
pub fn demand_warnings(model: &Model, duration: f64, samples: usize) -> Vec<DemandWarning> {
    let n = model.agent_count();
    let Some(reference) = model.edges().iter().find(|e| e.from_reference).map(|e| e.sender - n) else {
        return Vec::new();
    };
    let mut followed = vec![reference; n];
    for e in model.edges().iter().filter(|e| e.from_reference) {
        followed[e.receiver] = e.sender - n;
    }
    let samples = samples.max(1);
    let step = duration / samples as f64;
    let mut scratch = Vec::new();
    let mut warnings: Vec<DemandWarning> = Vec::new();
    for (agent, &r) in followed.iter().enumerate() {
        let Some(inner) = model.kind(agent).inner_loop.as_deref() else { continue };
        let mut warning: Option<DemandWarning> = None;
        for k in 0..=samples {
            let t = k as f64 * step;
            let demand = demand_at(model, agent, r, t, &mut scratch);
            if let Some(issue) = inner.demand_issue(&demand) {
                match &mut warning {
                    Some(w) => w.duration += step,
                    None => warning = Some(DemandWarning { agent, first: t, duration: step, issue }),
                }
            }
        }
        warnings.extend(warning);
    }
    warnings
}

/// ξ_d, ξ̇_d, ξ̈_d of `agent` along reference `r` at time t.
fn demand_at(model: &Model, agent: usize, r: usize, t: f64, scratch: &mut Vec<f64>) -> Demand {
    let body = model.reference_body(r, t, scratch);
    let h = DIFFERENCE_STEP;
    let ahead = model.reference_body(r, t + h, scratch).velocity;
    let behind = model.reference_body(r, (t - h).max(0.0), scratch).velocity;
    let reference_acceleration = (ahead - behind) / (t + h - (t - h).max(0.0));
    let mut offset = [Vector3::zeros(); 3];
    if let Some(f) = model.formation.as_ref().filter(|f| f.dim() == 3) {
        for (k, d) in offset.iter_mut().enumerate() {
            let mut out = [0.0; 3];
            if k == 0 {
                f.offset(agent, t, &mut out)
            } else {
                f.offset_derivative(agent, t, k, &mut out)
            }
            *d = Vector3::from(out);
        }
    }
    Demand {
        t,
        position: body.position + offset[0],
        velocity: body.velocity + offset[1],
        acceleration: reference_acceleration + offset[2],
        euler: body.euler,
    }
}

/// Agent `receiver`'s yaw consensus takes the yaw of `senders`, which do not control theirs.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct AngleWarning {
    /// The receiving agent's index.
    pub receiver: usize,
    /// The agents it may hear (on any edge that may carry information) whose yaw is not what
    /// their own law brings to consensus.
    pub senders: Vec<usize>,
}

/// The yaw index in η = (φ, θ, ψ).
const YAW: usize = 2;

/// Every agent whose law brings its yaw to consensus over all neighbours
/// ([`AngleConsensus::same_angle_only`] false) and that may hear an agent whose law does not
/// control its yaw (it controls another angle, or none).
pub fn angle_warnings(model: &Model) -> Vec<AngleWarning> {
    let n = model.agent_count();
    let consensus: Vec<Option<AngleConsensus>> =
        (0..n).map(|i| model.kind(i).protocol.as_deref().and_then(|p| p.angle_consensus())).collect();
    let mut senders: Vec<Vec<usize>> = vec![Vec::new(); n];
    for e in model.edges().iter().filter(|e| !e.from_reference) {
        let Some(own) = consensus[e.receiver] else { continue };
        let theirs = consensus[e.sender].map(|c| c.angle);
        if own.angle == YAW && !own.same_angle_only && theirs != Some(YAW) && !senders[e.receiver].contains(&e.sender) {
            senders[e.receiver].push(e.sender);
        }
    }
    senders
        .into_iter()
        .enumerate()
        .filter(|(_, s)| !s.is_empty())
        .map(|(receiver, senders)| AngleWarning { receiver, senders })
        .collect()
}
