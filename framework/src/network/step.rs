//! One RK4 step of the network, on one thread or several.
//!
//! The classic RK4 step
//!
//! ```text
//! k1 = F(t, x)            k2 = F(t + h/2, x + h/2 k1)
//! k3 = F(t + h/2, x + h/2 k2)    k4 = F(t + h, x + h k3)
//! x(t + h) = x + h/6 (k1 + 2 k2 + 2 k3 + k4)
//! ```
//!
//! is fused into the evaluations: each agent forms its own stage state y = x + c h k (and the
//! weighted sum of the k so far) at the start of its phase 1, and updates its block of x at the
//! end of its phase 2 of the last stage. So a step passes over each agent's numbers while they
//! are in cache, with four vectors (x, y, k and the sum) instead of six.
//!
//! On several threads (the network's [`Team`]), phase 1 is split into contiguous chunks of
//! agents and phase 2 follows the graph's [`ThreadPlan`](super::thread_plan::ThreadPlan).

use super::Network;
use super::evaluate::{Finish, StageInput, wait_for};
use super::team::{SpinBarrier, Team};

/// How many threads to run a network on.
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

impl Network {
    /// Runs the network's evaluations on `threads` threads (see [`Threads`]); the outputs of a
    /// run do not depend on it.
    pub fn set_threads(&mut self, threads: Threads) -> Result<(), String> {
        let n = threads.for_agents(self.agent_count());
        if n == self.threads.size() {
            return Ok(());
        }
        // the old team stops before the new one starts; if the new one cannot start, the
        // network goes on with the caller alone, planned for one thread
        self.threads = Team::single();
        let started = if n > 1 { Team::new(n).map(|team| self.threads = team) } else { Ok(()) };
        let size = self.threads.size();
        self.buffers.publish_scratch.resize(size * self.layouts.message.stride(), 0.0);
        let costs = self.agent_costs();
        for topo in &mut self.topologies {
            topo.plan_threads(&costs, size);
        }
        started.map_err(|e| format!("cannot start {n} threads: {e}"))
    }

    /// The number of threads the network evaluates itself on.
    pub fn threads(&self) -> usize {
        self.threads.size()
    }

    /// The first stage of a step at (t, x): k1 = F(t, x), after which everything the network
    /// shows (bodies, buses) belongs to (t, x); then [`finish_step`](Network::finish_step).
    pub fn first_stage(&mut self, t: f64, x: &mut [f64]) {
        self.begin_step(t);
        self.evaluate_parallel(t, x, None, StageInput::State, Finish::None);
        self.end_first_stage(t);
    }

    /// The rest of the RK4 step from t to t + h, after [`first_stage`](Network::first_stage) at
    /// (t, x): x becomes x(t + h).
    pub fn finish_step(&mut self, t: f64, h: f64, x: &mut [f64]) {
        let half = 0.5 * h;
        self.evaluate_parallel(
            t + half,
            x,
            None,
            StageInput::Combined { ch: half, weight: 1.0, restart: true },
            Finish::None,
        );
        self.evaluate_parallel(
            t + half,
            x,
            None,
            StageInput::Combined { ch: half, weight: 2.0, restart: false },
            Finish::None,
        );
        self.evaluate_parallel(
            t + h,
            x,
            None,
            StageInput::Combined { ch: h, weight: 2.0, restart: false },
            Finish::Rk4 { h6: h / 6.0 },
        );
    }

    /// One evaluation, on the network's threads.
    pub(super) fn evaluate_parallel(
        &mut self,
        t: f64,
        x: &mut [f64],
        out: Option<&mut [f64]>,
        input: StageInput,
        finish: Finish,
    ) {
        if self.threads.size() == 1 {
            self.evaluate_here(t, x, out, input, finish);
            return;
        }
        let mut team = std::mem::replace(&mut self.threads, Team::single());
        let references = std::mem::take(&mut self.references);
        {
            let eval = self.evaluation(t, x, out, input, finish);
            let n = eval.agents.len();
            let threads = team.size();
            let plan = eval.topology.thread_plan();
            debug_assert_eq!(plan.thread_count(), threads);
            let barrier = SpinBarrier::new(threads);
            team.run(&|id| {
                if id == 0 {
                    eval.references_in_place(&references);
                }
                let work = &plan.threads[id];
                // SAFETY: each agent's phase 1 runs on exactly one thread (contiguous chunks of
                // agents, which stream through memory and share no cache line but at their ends:
                // that beat running phase 1 on the plan's thread of each agent); the barrier
                // ends every phase 1 before any phase 2; each agent's phase 2 runs on the one
                // thread of the plan, after its fresh senders on other threads are done (their
                // flags hold this epoch); senders on the same thread come earlier in its list.
                unsafe {
                    for i in id * n / threads..(id + 1) * n / threads {
                        eval.phase_one(i);
                    }
                    barrier.wait();
                    for (k, (&i, &(from, to))) in work.agents.iter().zip(&work.wait_ranges).enumerate() {
                        if let Some(&next) = work.agents.get(k + 1) {
                            eval.prefetch(next as usize);
                        }
                        for &j in &work.waits[from as usize..to as usize] {
                            wait_for(&eval.done[j as usize], eval.epoch);
                        }
                        eval.phase_two(i as usize, id);
                    }
                }
            });
        }
        self.references = references;
        self.threads = team;
    }
}
