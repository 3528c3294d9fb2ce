//! The executor: the threads a run is evaluated on, and what they need within one step.
//!
//! An [`Executor`] is owned by whoever drives a run (a [`Simulation`](crate::simulate::Simulation)),
//! apart from the model and the run state: its team of threads, the split of each graph's
//! evaluation over them ([`ThreadPlan`]), the RK4 stages and the threads' done flags. None of it
//! changes what a run computes: the outputs are the same bits on any number of threads.

use std::sync::atomic::AtomicU32;

use super::scalar::RunScalar;
use super::team::Team;
use super::thread_plan::{ThreadPlan, ThreadWork};
use crate::model::{Model, Topology};

/// How many threads to run a model on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Threads {
    /// Exactly this many (at least one).
    Exactly(usize),
    /// Up to this many, one per [`Threads::AGENTS_PER_THREAD`] agents: a small network runs
    /// faster on one thread than it can hand work to another.
    UpTo(usize),
}

impl Threads {
    /// The fewest agents worth a thread of their own.
    pub const AGENTS_PER_THREAD: usize = 256;

    /// The number of threads for a network of `agents` agents.
    pub fn for_agents(self, agents: usize) -> usize {
        match self {
            Threads::Exactly(n) => n.max(1),
            Threads::UpTo(n) => n.clamp(1, (agents / Self::AGENTS_PER_THREAD).max(1)),
        }
    }
}

/// The threads of a run and their scratch, over the run's scalar `R`.
pub struct Executor<R: RunScalar = f64> {
    pub(crate) team: Team,
    pub(crate) plans: Plans,
    pub(crate) work: Workspace<R>,
}

/// The split of each graph's evaluation over an executor's threads, made the first time the
/// graph is evaluated.
#[derive(Default)]
pub(crate) struct Plans {
    /// The plan of the topology evaluated last, by its id.
    current: Option<(u64, ThreadPlan)>,
    /// Plans made before, by topology id (a schedule returns to its graphs).
    made: Vec<(u64, ThreadPlan)>,
}

impl Plans {
    /// The plan of `topology` on `threads` threads.
    pub fn get(&mut self, model: &Model, topology: &Topology, threads: usize) -> &ThreadPlan {
        let id = topology.id();
        if self.current.as_ref().is_none_or(|(k, p)| *k != id || p.threads.len() != threads) {
            let made = match self.made.iter().position(|(k, p)| *k == id && p.threads.len() == threads) {
                Some(p) => self.made.swap_remove(p).1,
                None if threads == 1 => ThreadPlan::one_thread(topology),
                None => ThreadPlan::new(topology, &model.agent_costs(), threads),
            };
            if let Some(old) = self.current.replace((id, made)) {
                self.made.push(old);
            }
        }
        &self.current.as_ref().expect("planned above").1
    }

    fn clear(&mut self) {
        self.current = None;
        self.made.clear();
    }
}

/// What one step needs and no run keeps: the RK4 stages, a message per thread to publish in,
/// and the flags by which threads wait for each other's agents.
pub(crate) struct Workspace<R = f64> {
    /// The state at which a stage is evaluated.
    pub stage_state: Vec<R>,
    /// A state given from outside the run (a trial stage, a step retaken).
    pub trial_state: Vec<R>,
    /// A stage's derivative (k1 after a first stage).
    pub stage_derivative: Vec<R>,
    /// The weighted sum of the stages' derivatives so far.
    pub derivative_sum: Vec<R>,
    /// A whole message per thread, for the parts of the agent it evaluates to publish in.
    pub publish_scratch: Vec<R>,
    /// One agent's derivative per thread, for the RK4 stages that use it at once.
    pub agent_derivative: Vec<R>,
    /// For each agent, the evaluation in which it last finished phase 2.
    pub done: Vec<AtomicU32>,
    /// The number of the current evaluation (wrapping).
    pub epoch: u32,
    /// Debug builds: which (evaluation, phase) each agent's parts were last handed out for.
    #[cfg(debug_assertions)]
    pub claims: Vec<AtomicU32>,
}

impl<R: RunScalar> Executor<R> {
    /// An executor for runs of `model` on the calling thread alone.
    pub fn new(model: &Model) -> Self {
        let n = model.agent_count();
        let dim = model.state_dim();
        Executor {
            team: Team::single(),
            plans: Plans::default(),
            work: Workspace {
                stage_state: vec![R::zero(); dim],
                trial_state: vec![R::zero(); dim],
                stage_derivative: vec![R::zero(); dim],
                derivative_sum: vec![R::zero(); dim],
                publish_scratch: vec![R::zero(); model.layouts().message.stride()],
                agent_derivative: vec![R::zero(); model.largest_block()],
                done: (0..n).map(|_| AtomicU32::new(0)).collect(),
                epoch: 0,
                #[cfg(debug_assertions)]
                claims: (0..n).map(|_| AtomicU32::new(u32::MAX)).collect(),
            },
        }
    }

    /// Evaluates on `threads` threads (see [`Threads`]); the outputs of a run do not depend on
    /// it. When the team cannot start, the executor goes on with the calling thread alone.
    pub fn set_threads(&mut self, model: &Model, threads: Threads) -> Result<(), String> {
        let n = threads.for_agents(model.agent_count());
        if n == self.team.size() {
            return Ok(());
        }
        // the old team stops before the new one starts
        self.team = Team::single();
        let started = if n > 1 { Team::new(n).map(|team| self.team = team) } else { Ok(()) };
        self.work.publish_scratch.resize(self.team.size() * model.layouts().message.stride(), R::zero());
        self.work.agent_derivative.resize(self.team.size() * model.largest_block(), R::zero());
        self.plans.clear();
        started.map_err(|e| format!("cannot start {n} threads: {e}"))
    }

    /// The number of threads evaluations run on.
    pub fn threads(&self) -> usize {
        self.team.size()
    }

    /// How many agents each thread evaluates in `topology`, and how many of its fresh edges join
    /// agents of different threads (the receiver waits for its sender, and reads numbers another
    /// core wrote).
    pub fn split(&mut self, model: &Model, topology: &Topology) -> (Vec<usize>, usize) {
        let plan = self.plans.get(model, topology, self.team.size());
        let agents = plan.threads.iter().map(|w| w.agents.len()).collect();
        let across = plan.threads.iter().map(|w| w.waits.len()).sum();
        (agents, across)
    }
}

impl ThreadPlan {
    /// The plan of one thread: every agent in the graph's order, waiting for none.
    pub(crate) fn one_thread(topology: &Topology) -> ThreadPlan {
        let agents = topology.order().to_vec();
        let wait_ranges = vec![(0, 0); agents.len()];
        ThreadPlan { threads: vec![ThreadWork { agents, wait_ranges, waits: Vec::new() }], awaited: Vec::new() }
    }
}
