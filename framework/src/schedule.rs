//! Graph schedules: the communication graph as a function of time.

use std::fmt::Debug;

use crate::body::BodyState;
use crate::error::BuildError;
use crate::graph::CommGraph;

/// What a schedule or a formation is built for: the network's agents, its leaders, its length.
#[derive(Clone, Copy, Debug)]
pub struct Outline<'a> {
    /// The agents' names, in order (graph nodes are these indices).
    pub agents: &'a [String],
    /// The agents that follow a reference.
    pub leaders: &'a [usize],
    /// The simulated duration, s.
    pub duration: f64,
    /// The run's seed, from which a random schedule without a seed of its own draws.
    pub seed: crate::random::RunSeed,
}

impl Outline<'_> {
    /// The index of an agent by name, or an error that lists the agents.
    pub fn agent(&self, name: &str, field: &str) -> Result<usize, BuildError> {
        self.agents.iter().position(|a| a == name).ok_or_else(|| {
            BuildError::field(
                field,
                format!("names `{name}`, which is not an agent; the agents are {}", crate::graph::list(self.agents)),
            )
        })
    }
}

/// The spec of a graph schedule.
#[typetag::serde]
pub trait ScheduleSpec: Debug + Send + Sync {
    /// Builds the schedule over the network's agents (graph nodes are agent indices).
    fn build(&self, outline: &Outline<'_>) -> Result<Box<dyn GraphSchedule>, BuildError>;
}

/// A piecewise-constant communication graph G(t): a finite list of graphs, and which one is
/// active on each interval [t_k, t_{k+1}) between switching times.
///
/// A schedule whose graph depends on the state (range-limited communication) says so with
/// [`possible_edges`](GraphSchedule::possible_edges) or
/// [`edge_slots`](GraphSchedule::edge_slots) and gives each run a [`ScheduleRun`]
/// ([`start_run`](GraphSchedule::start_run)), which changes the graph in
/// [`update`](ScheduleRun::update): the run calls it after every step, so such a switch happens
/// at the end of the step in which its condition became true. The schedule itself holds no
/// state of a run, as no part does.
pub trait GraphSchedule: Send + Sync {
    /// The distinct graphs the schedule uses.
    fn graphs(&self) -> &[CommGraph];

    /// The index (in [`graphs`](GraphSchedule::graphs)) of the graph active at t; at a
    /// switching time, the graph that starts there.
    fn graph_at(&self, t: f64) -> usize;

    /// The first switching time strictly after t, if any.
    fn next_switch(&self, t: f64) -> Option<f64>;

    /// For a state-dependent schedule, every directed edge (sender j, receiver i) that may ever
    /// appear, so that the observers of all of them can be laid out in advance; `None` for a
    /// schedule of fixed graphs (the union of [`graphs`](GraphSchedule::graphs) is used).
    fn possible_edges(&self) -> Option<Vec<(usize, usize)>> {
        None
    }

    /// For a state-dependent schedule whose possible edges are too many to lay out (every pair
    /// of a large swarm): the most in-edges agent `agent` has at any time (0 for every agent: a
    /// schedule that does not use slots). The network then lays out that many *edge slots* per
    /// agent instead, each with an observer, and gives each edge of a new graph a slot of its
    /// receiver: an edge keeps its slot while it lasts, and an edge that takes a slot starts its
    /// observer afresh ([`crate::observer::EdgeObserver::init`]).
    fn edge_slots(&self, _agent: usize) -> usize {
        0
    }

    /// For a state-dependent schedule, what one run of it keeps (the graph it is in, the
    /// hysteresis of its edges); `None` for a time-driven schedule.
    fn start_run(&self) -> Option<Box<dyn ScheduleRun>> {
        None
    }

    /// The switching times in (0, t_end], in order.
    fn switches_until(&self, t_end: f64) -> Vec<f64> {
        let mut out = Vec::new();
        let mut t = 0.0;
        while let Some(s) = self.next_switch(t) {
            if s > t_end {
                break;
            }
            out.push(s);
            t = s;
        }
        out
    }
}

/// What a state-dependent schedule keeps during one run: the graph it is in and whatever
/// decides the next (a run's state, cloned with it).
pub trait ScheduleRun: Send + Sync {
    /// Given the bodies after a step ending at t, the new graph if it changed (its index among
    /// the run's graphs is chosen by the engine).
    fn update(&mut self, t: f64, bodies: &[BodyState]) -> Option<CommGraph>;

    /// A copy, for a copy of the run.
    fn clone_run(&self) -> Box<dyn ScheduleRun>;
}

impl Clone for Box<dyn ScheduleRun> {
    fn clone(&self) -> Self {
        self.clone_run()
    }
}
