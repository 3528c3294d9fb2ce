//! Which agents each thread evaluates, and for which agents of other threads it must wait.
//!
//! The second phase of an evaluation (observers, protocol, inner loop, plant derivative) takes
//! the agents in a topological order of the current graph, because a receiver reads the
//! input-derived messages (the actual acceleration, say) of the senders evaluated before it. On
//! several threads, every thread takes its own agents in that same global order and, before an
//! agent, waits until each of its fresh senders that another thread evaluates is done. Waiting
//! only on agents earlier in one global order cannot deadlock, and every agent reads exactly the
//! values it would read on one thread: the outputs do not depend on the number of threads.
//!
//! Which thread evaluates which agent depends on the network's size (measured, see
//! [`SUBTREES_UP_TO`]):
//! - A network that fits the cache gives each thread **whole subtrees**, because reading
//!   numbers another core just wrote costs far more than computing them (a cache line from
//!   another core takes hundreds of cycles, more in a virtual machine). Every agent hangs under
//!   its fresh sender latest in the order, which makes the graph a forest; the forest's agents,
//!   depth first, are cut into runs of equal work. A run of a depth-first order is a union of
//!   whole subtrees apart from the ancestors of its first agent, so only the edges into those
//!   subtrees, and the extra senders of agents with several, cross threads: 7 of 999 on a
//!   random tree of 10³ agents, where the earliest start sends half.
//! - A larger network is split by **earliest start** (list scheduling): in the graph's order,
//!   each agent goes to the thread on which it could start first. The threads then sweep the
//!   agents side by side, in about the order they lie in memory.

use crate::model::Topology;

/// The work of one thread in the second phase of one evaluation, for one graph.
#[derive(Clone, Debug, Default)]
pub(crate) struct ThreadWork {
    /// The agents this thread evaluates, in the graph's evaluation order.
    pub agents: Vec<u32>,
    /// For agent `agents[k]`, the senders on other threads to wait for are
    /// `waits[wait_ranges[k].0 .. wait_ranges[k].1]`.
    pub wait_ranges: Vec<(u32, u32)>,
    /// Agents of other threads, by the agents that wait for them.
    pub waits: Vec<u32>,
}

/// The split of one graph's evaluation over threads.
#[derive(Clone, Debug, Default)]
pub(crate) struct ThreadPlan {
    /// One entry per thread.
    pub threads: Vec<ThreadWork>,
    /// For each agent, whether an agent of another thread waits for it (empty on one thread).
    pub awaited: Vec<bool>,
}

/// The largest network whose plan gives each thread whole subtrees; larger ones are split by
/// earliest start. A network this size (about 4 KB per agent) fits the shared cache, where
/// what crosses between cores is what costs; beyond it every thread streams from memory, and
/// both threads sweeping the agents in order, side by side, shares what the cache holds.
/// Measured on two cores (`cargo bench --bench engine -- threads`): at 10³ agents subtrees ran
/// 1.05–1.8x faster than earliest start, at 10⁴ earliest start 1.1x faster than subtrees.
pub(crate) const SUBTREES_UP_TO: usize = 2048;

/// The cost of seeing a sender's flag from another thread, in units of one agent's evaluation
/// (for the earliest-start split).
const HANDOFF: f64 = 0.05;

impl ThreadPlan {
    /// Splits the evaluation of `topology` over `threads` threads; `cost[i]` is the relative work
    /// of agent i (one, plus its observed edges).
    pub fn new(topology: &Topology, cost: &[f64], threads: usize) -> Self {
        let threads = threads.max(1);
        let n = cost.len();
        let order = topology.order();
        let senders =
            |i: usize| topology.in_edges(i).iter().filter(|e| e.fresh && !e.reference).map(|e| e.sender as usize);
        let owner = if n <= SUBTREES_UP_TO {
            subtrees(order, &senders, cost, threads)
        } else {
            earliest_start(order, &senders, cost, threads)
        };
        // each thread takes its agents in the graph's order, waiting for senders on others
        let mut plan = ThreadPlan { threads: vec![ThreadWork::default(); threads], awaited: vec![false; n] };
        for &i in order {
            let i = i as usize;
            let t = owner[i] as usize;
            let from = plan.threads[t].waits.len() as u32;
            let mut waits: Vec<u32> = senders(i).filter(|&j| owner[j] as usize != t).map(|j| j as u32).collect();
            waits.sort_unstable();
            waits.dedup();
            for &j in &waits {
                plan.awaited[j as usize] = true;
            }
            let work = &mut plan.threads[t];
            work.waits.extend(waits);
            work.wait_ranges.push((from, work.waits.len() as u32));
            work.agents.push(i as u32);
        }
        plan
    }

    /// Whether an agent of another thread waits for agent i to finish its phase 2.
    #[inline]
    pub fn is_awaited(&self, i: usize) -> bool {
        self.awaited.get(i).copied().unwrap_or(false)
    }
}

/// The thread of each agent when threads take whole subtrees: every agent under its fresh
/// sender latest in the order (a forest), the forest depth first, cut into runs of equal work.
fn subtrees<S, I>(order: &[u32], senders: &S, cost: &[f64], threads: usize) -> Vec<u32>
where
    S: Fn(usize) -> I,
    I: Iterator<Item = usize>,
{
    let n = cost.len();
    let mut position = vec![0u32; n];
    for (p, &i) in order.iter().enumerate() {
        position[i as usize] = p as u32;
    }
    let parent: Vec<Option<usize>> = (0..n).map(|i| senders(i).max_by_key(|&j| position[j])).collect();
    // the children of each agent, in the graph's order
    let mut first_child = vec![0u32; n + 1];
    for p in parent.iter().flatten() {
        first_child[p + 1] += 1;
    }
    for k in 0..n {
        first_child[k + 1] += first_child[k];
    }
    let mut filled = first_child.clone();
    let mut children = vec![0u32; first_child[n] as usize];
    for &i in order {
        if let Some(p) = parent[i as usize] {
            children[filled[p] as usize] = i;
            filled[p] += 1;
        }
    }
    let total: f64 = cost.iter().sum();
    let mut owner = vec![0u32; n];
    let (mut done, mut stack) = (0.0, Vec::new());
    for &root in order.iter().filter(|&&i| parent[i as usize].is_none()) {
        stack.push(root);
        while let Some(v) = stack.pop() {
            let v = v as usize;
            let share = (done + 0.5 * cost[v]) / total * threads as f64;
            owner[v] = (share as usize).min(threads - 1) as u32;
            done += cost[v];
            stack.extend(children[first_child[v] as usize..first_child[v + 1] as usize].iter().rev());
        }
    }
    owner
}

/// The thread of each agent by list scheduling: in the graph's order, each agent goes to the
/// thread on which it could start first, given when that thread is free and when its senders
/// finish (a sender on another thread costs [`HANDOFF`] more). A chain stays on one thread; a
/// leader with many followers spreads them over all threads.
fn earliest_start<S, I>(order: &[u32], senders: &S, cost: &[f64], threads: usize) -> Vec<u32>
where
    S: Fn(usize) -> I,
    I: Iterator<Item = usize>,
{
    let n = cost.len();
    let mut owner = vec![0u32; n];
    let mut finish = vec![0.0f64; n];
    let mut free = vec![0.0f64; threads];
    for &i in order {
        let i = i as usize;
        let mut best = (f64::INFINITY, 0usize);
        for (t, &free_t) in free.iter().enumerate() {
            let ready = senders(i)
                .map(|j| finish[j] + if owner[j] as usize == t { 0.0 } else { HANDOFF })
                .fold(free_t, f64::max);
            if ready < best.0 {
                best = (ready, t);
            }
        }
        let (start, t) = best;
        owner[i] = t as u32;
        finish[i] = start + cost[i];
        free[t] = finish[i];
    }
    owner
}
