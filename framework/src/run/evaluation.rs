//! One evaluation of F(t, x): what it reads of the model, the buffers of the run it fills, and
//! the order in which the agents' phases may run.
//!
//! An [`Evaluation`] holds every buffer of one evaluation as [`Shared`] parts, so that one
//! agent's phase can run on any thread ([`phases`](super::phases) computes them; `step.rs` says
//! which thread runs which agent and when). Every agent's parts are handed out to exactly one
//! thread per phase; debug builds check it ([`Evaluation::claim`]).

use std::sync::atomic::{AtomicU32, Ordering};

use super::executor::Workspace;
use super::links::LinkView;
use super::scalar::RunScalar;
use super::shared::Shared;
use super::state::RunState;
use super::thread_plan::{ThreadPlan, ThreadWork};
use crate::body::BodyState;
use crate::formation::{Formation, offset_component};
use crate::model::{AgentKind, AgentSlot, Edge, Model, Topology, UpdateMarks};
use crate::observer::InactiveEdgePolicy;
use crate::parameter::Parameter;
use crate::signal::{EdgeBus, SliceSignal};

/// Where the state of an evaluation comes from.
#[derive(Clone, Copy, PartialEq, Eq)]
pub(crate) enum Source {
    /// The run's own x.
    Run,
    /// The executor's trial state (a stage of another integrator, or a step retaken).
    Trial,
}

/// The size from which a network evaluated on one thread prefetches the next agent's numbers:
/// below it (a few hundred kilobytes at about 4 KB per agent) everything stays in cache, and
/// the hints would only cost instructions (about 5 % of the paper run's).
const PREFETCH_FROM_AGENTS: usize = 64;

/// Where the state of a stage comes from.
#[derive(Clone, Copy)]
pub(crate) enum StageInput {
    /// The state x itself (the first stage of a step, or F(t, x) for another integrator).
    State,
    /// A trial state of an adaptive step, in x: read as `State`, but not an accepted state
    /// (sampled sensors hold their last sample).
    Trial,
    /// y = x + c h k of the previous stage, which is added to the derivative sum with weight
    /// `weight` (the sum starts over when `restart`).
    Combined { ch: f64, weight: f64, restart: bool },
    /// y = x + c h k of the previous stage, already computed by that stage
    /// ([`Finish::Prepare`]).
    Prepared,
}

/// What phase 2 of an agent does besides writing its derivative.
#[derive(Clone, Copy, PartialEq)]
pub(crate) enum Finish {
    /// Nothing.
    None,
    /// A middle stage of an RK4 step: once the agent's derivative k is written, the next stage's
    /// y = x + c h k and the derivative sum (+ weight k) of the agent's block, while k and y are
    /// still in cache (the next stage's phase 1 read them back from memory: over lanes the
    /// buffers do not stay in the first-level cache through an evaluation).
    Prepare { ch: f64, weight: f64 },
    /// The last stage of an RK4 step: x += h/6 (sum + k) for the agent's block.
    Rk4 { h6: f64 },
    /// The initialisation pass at t = 0: every part writes its initial state first.
    Initialise,
}

impl Finish {
    /// Whether the agent's derivative is used by its own phase 2 only (a middle or last RK4
    /// stage, which forms y or updates x from it at once), so that it goes to one block per
    /// thread, not to the stage's derivative of the whole state: the stage touches a quarter
    /// fewer numbers (over lanes, the buffers do not stay in the first-level cache).
    #[inline]
    pub fn uses_at_once(self) -> bool {
        matches!(self, Finish::Prepare { .. } | Finish::Rk4 { .. })
    }
}

/// The time and kind of one evaluation.
#[derive(Clone, Copy)]
pub(crate) struct Stage {
    pub t: f64,
    pub input: StageInput,
    pub finish: Finish,
    /// Whether the stage's state is an accepted one (the first stage of a step, x(0)): sampled
    /// sensors sample only then, and held observers show their estimates.
    pub accepted: bool,
}

impl Stage {
    pub fn new(t: f64, input: StageInput, finish: Finish) -> Self {
        Stage { t, input, finish, accepted: matches!(input, StageInput::State) }
    }
}

/// The lengths of one node's buffer on each bus.
#[derive(Clone, Copy)]
pub(crate) struct Strides {
    pub message: usize,
    /// The packed input-derived part of a message.
    pub input: usize,
    pub agent: usize,
    pub edge: usize,
    /// The largest agent's block of the state.
    pub block: usize,
}

impl Strides {
    pub fn of(model: &Model) -> Self {
        Strides {
            message: model.layouts.message.stride(),
            input: model.input_pairs.len(),
            agent: model.layouts.agent.stride(),
            edge: model.layouts.edge.stride(),
            block: model.largest_block(),
        }
    }
}

/// What an evaluation reads of the model (and of the run's graph).
pub(crate) struct Parts<'a, R: RunScalar> {
    pub kinds: &'a [AgentKind],
    pub agents: &'a [AgentSlot],
    pub edges: &'a [Edge],
    pub topology: &'a Topology,
    pub policy: InactiveEdgePolicy,
    /// The formation and where d_ij and its derivatives go on the edge bus.
    pub formation: Option<(&'a dyn Formation, SliceSignal<EdgeBus>, SliceSignal<EdgeBus>)>,
    pub moving_formation: bool,
    pub input_index: &'a [u32],
    /// The (whole, packed) offset of every input-derived number of a message.
    pub input_pairs: &'a [(u32, u32)],
    /// The key of every node's random draws (one per lane).
    pub node_keys: &'a [R::Keys],
    pub strides: Strides,
    /// Where the engine writes a linked edge's message age and loss flag on the edge bus.
    pub link_signals: Option<(usize, usize)>,
    /// Where the engine keeps what observers with discrete updates have seen.
    pub update_marks: UpdateMarks,
}

impl<R: RunScalar> Clone for Parts<'_, R> {
    fn clone(&self) -> Self {
        *self
    }
}
impl<R: RunScalar> Copy for Parts<'_, R> {}

/// The run's buffers an evaluation fills, shared by its threads.
pub(crate) struct Buffers<'a, R> {
    /// x, and the stage's state, derivative and derivative sum (the last three are x, the
    /// output and unused for a plain evaluation).
    pub x: Shared<'a, R>,
    pub y: Shared<'a, R>,
    pub k: Shared<'a, R>,
    pub sum: Shared<'a, R>,
    pub bodies: Shared<'a, BodyState<R>>,
    pub state_message: Shared<'a, R>,
    pub input_message: Shared<'a, R>,
    pub delayed: &'a [R],
    /// One whole message per thread, for the parts of the agent it evaluates to publish in.
    pub publish_scratch: Shared<'a, R>,
    /// One agent's derivative per thread ([`Finish::uses_at_once`]).
    pub agent_derivative: Shared<'a, R>,
    pub agent_bus: Shared<'a, R>,
    pub edge_bus: Shared<'a, R>,
    pub offsets: Shared<'a, f64>,
}

/// How the threads of an evaluation hand agents to each other.
pub(crate) struct Handoff<'a> {
    pub done: &'a [AtomicU32],
    pub epoch: u32,
    pub plan: &'a ThreadPlan,
    #[cfg(debug_assertions)]
    pub claims: &'a [AtomicU32],
}

/// Every buffer of one evaluation, shared by the threads that run it, over the run's scalar.
pub(crate) struct Evaluation<'a, R: RunScalar = f64> {
    pub stage: Stage,
    pub parts: Parts<'a, R>,
    pub buffers: Buffers<'a, R>,
    pub handoff: Handoff<'a>,
    /// The links, when they are not ideal (none during the initialisation pass: the agents
    /// start knowing each other's messages).
    pub links: Option<LinkView<'a, R>>,
}

impl<'a, R: RunScalar> Evaluation<'a, R> {
    /// The evaluation at `stage` of the run `state` of `model`, at the run's x or the
    /// workspace's trial state (`source`), its derivative written to `out` (or to the
    /// workspace's), on the threads of `plan`.
    pub fn new(
        stage: Stage,
        model: &'a Model,
        state: &'a mut RunState<R>,
        work: &'a mut Workspace<R>,
        plan: &'a ThreadPlan,
        source: Source,
        out: Option<&'a mut [R]>,
    ) -> Self {
        let formation = match (model.formation.as_deref(), model.formation_signal) {
            (Some(f), Some((o, d))) => Some((f, o, d)),
            _ => None,
        };
        let RunState {
            x: run_x,
            node_keys,
            bodies,
            state_message,
            input_message,
            delayed,
            agent_bus,
            edge_bus,
            offsets,
            active,
            graphs,
            edges,
            links,
            ..
        } = state;
        let topology = {
            let own = model.topologies.len();
            if *active < own { &model.topologies[*active] } else { &graphs[*active - own] }
        };
        work.epoch = work.epoch.wrapping_add(1);
        let x = match source {
            Source::Run => run_x.as_mut_slice(),
            Source::Trial => work.trial_state.as_mut_slice(),
        };
        let k = match out {
            Some(out) => Shared::new(out),
            None => Shared::new(work.stage_derivative.as_mut_slice()),
        };
        Evaluation {
            stage,
            parts: Parts {
                kinds: &model.kinds,
                agents: &model.agents,
                edges: edges.as_deref().unwrap_or(&model.edges),
                topology,
                policy: model.policy,
                formation,
                moving_formation: formation.is_some_and(|(f, _, _)| !f.is_constant()),
                input_index: &model.input_index,
                input_pairs: &model.input_pairs,
                node_keys,
                strides: Strides::of(model),
                link_signals: model.link_signals,
                update_marks: model.update_marks,
            },
            buffers: Buffers {
                x: Shared::new(x),
                y: Shared::new(work.stage_state.as_mut_slice()),
                k,
                sum: Shared::new(work.derivative_sum.as_mut_slice()),
                bodies: Shared::new(bodies.as_mut_slice()),
                state_message: Shared::new(state_message.as_mut_slice()),
                input_message: Shared::new(input_message.as_mut_slice()),
                delayed,
                publish_scratch: Shared::new(work.publish_scratch.as_mut_slice()),
                agent_derivative: Shared::new(work.agent_derivative.as_mut_slice()),
                agent_bus: Shared::new(agent_bus.as_mut_slice()),
                edge_bus: Shared::new(edge_bus.as_mut_slice()),
                offsets: Shared::new(offsets.as_mut_slice()),
            },
            handoff: Handoff {
                done: &work.done,
                epoch: work.epoch,
                plan,
                #[cfg(debug_assertions)]
                claims: &work.claims,
            },
            links: match (stage.finish, links.as_ref(), model.links.as_ref()) {
                (Finish::Initialise, _, _) => None,
                (_, Some(l), Some(m)) => Some(l.view(m)),
                _ => None,
            },
        }
    }

    /// Phase 2 of the agents of one thread's `work`, in the graph's order: before each agent,
    /// its fresh senders on other threads are awaited; the next agent's numbers are prefetched
    /// on a network large enough to leave the cache (or on several threads).
    ///
    /// # Safety
    /// Phase 1 of every agent has ended; `work` is thread `thread`'s part of the evaluation's plan
    /// and no other thread runs it.
    pub unsafe fn phase_two_of(&self, work: &ThreadWork, thread: usize) {
        let prefetch = self.handoff.plan.threads.len() > 1 || work.agents.len() >= PREFETCH_FROM_AGENTS;
        for (k, (&i, &(from, to))) in work.agents.iter().zip(&work.wait_ranges).enumerate() {
            if prefetch && let Some(&next) = work.agents.get(k + 1) {
                self.prefetch(next as usize);
            }
            for &j in &work.waits[from as usize..to as usize] {
                wait_for(&self.handoff.done[j as usize], self.handoff.epoch);
            }
            // SAFETY: the caller's promise; the plan gives agent i to this thread only, and its
            // fresh senders are done (awaited above, or earlier in this thread's list).
            unsafe { self.phase_two(i as usize, thread) };
        }
    }

    /// Raises agent i's done flag if another thread waits for it.
    #[inline]
    pub fn done(&self, i: usize) {
        // only the agents another thread waits for raise their flag (none on one thread): a
        // flag written by one core and read by another is a cache line that changes hands
        if self.handoff.plan.is_awaited(i) {
            self.handoff.done[i].store(self.handoff.epoch, Ordering::Release);
        }
    }

    /// Debug builds: asserts that agent i's parts are handed out once for `phase` (1 or 2) of
    /// this evaluation, whatever thread asks.
    #[inline]
    pub fn claim(&self, i: usize, phase: u32) {
        #[cfg(debug_assertions)]
        {
            let tag = self.handoff.epoch.wrapping_mul(4).wrapping_add(phase);
            let before = self.handoff.claims[i].swap(tag, Ordering::AcqRel);
            assert_ne!(before, tag, "agent {i}'s parts were handed out twice in phase {phase} of one evaluation");
        }
        let _ = (i, phase);
    }

    /// Asks the processor to bring agent i's numbers of phase 2 into cache while another agent
    /// is evaluated: in a large network the order of a graph jumps around memory.
    #[inline]
    pub fn prefetch(&self, i: usize) {
        let slot = &self.parts.agents[i];
        let s = self.parts.strides;
        let b = &self.buffers;
        let block = slot.block();
        let state = match self.stage.input {
            StageInput::State | StageInput::Trial => &b.x,
            StageInput::Combined { .. } | StageInput::Prepared => &b.y,
        };
        state.prefetch(block.clone());
        b.k.prefetch(block);
        b.agent_bus.prefetch(i * s.agent..(i + 1) * s.agent);
        b.edge_bus.prefetch(slot.edges.start * s.edge..slot.edges.end * s.edge);
        b.input_message.prefetch(i * s.input..(i + 1) * s.input);
        for edge in &self.parts.edges[slot.edges.clone()] {
            let j = edge.sender;
            b.bodies.prefetch(j..j + 1);
            b.state_message.prefetch(j * s.message..(j + 1) * s.message);
        }
    }

    /// Part of the stage's state (x, or y = x + c h k).
    ///
    /// # Safety
    /// No thread writes `range` of that buffer while the slice lives.
    #[inline]
    pub unsafe fn state(&self, range: std::ops::Range<usize>) -> &[R] {
        // SAFETY: the caller's promise.
        unsafe {
            match self.stage.input {
                StageInput::State | StageInput::Trial => self.buffers.x.reader().part(range),
                StageInput::Combined { .. } | StageInput::Prepared => self.buffers.y.reader().part(range),
            }
        }
    }
}

/// Copies the input-derived numbers of a whole message into its packed form; `pairs` holds the
/// (whole, packed) offset of each.
#[inline]
pub(crate) fn pack<R: Copy>(pairs: &[(u32, u32)], whole: &[R], packed: &mut [R]) {
    for &(full, at) in pairs {
        packed[at as usize] = whole[full as usize];
    }
}

/// The inverse of [`pack`]: the packed numbers back into their places in a whole message.
#[inline]
pub(crate) fn unpack<R: Copy>(pairs: &[(u32, u32)], packed: &[R], whole: &mut [R]) {
    for &(full, at) in pairs {
        whole[full as usize] = packed[at as usize];
    }
}

/// d_ij and its derivatives on one edge's bus, from the agents' `offsets` (the model's, the same
/// in every lane); where the formation's offsets are a sensitivity run's `parameters`, d_ij
/// carries their tangents.
#[allow(clippy::too_many_arguments)]
pub(crate) fn write_offsets<R: RunScalar>(
    edge: &Edge,
    offsets: &[f64],
    parameters: Option<&[Parameter]>,
    block: usize,
    dim: usize,
    offset: SliceSignal<EdgeBus>,
    derivatives: SliceSignal<EdgeBus>,
    bus: &mut [R],
) {
    let out = &mut derivatives.load_mut(EdgeBus::of_mut(bus))[..block];
    let p_i = &offsets[edge.receiver * block..(edge.receiver + 1) * block];
    match (parameters, edge.reference) {
        (None, true) => {
            for (o, &a) in out.iter_mut().zip(p_i) {
                *o = R::splat(a);
            }
        }
        (None, false) => {
            let p_j = &offsets[edge.sender * block..(edge.sender + 1) * block];
            for ((o, a), b) in out.iter_mut().zip(p_i).zip(p_j) {
                *o = R::splat(a - b);
            }
        }
        // p_i itself (k = 0) may be variables; its derivatives in time are constants
        (Some(_), reference) => {
            let p_j = (!reference).then(|| &offsets[edge.sender * block..(edge.sender + 1) * block]);
            for (c, o) in out.iter_mut().enumerate() {
                let of = |agent: usize, p: &[f64]| -> R {
                    if c < dim { offset_component(parameters, agent * dim + c, p[c]) } else { R::splat(p[c]) }
                };
                let a = of(edge.receiver, p_i);
                *o = match p_j {
                    Some(p_j) => a - of(edge.sender, p_j),
                    None => a,
                };
            }
        }
    }
    bus.copy_within(derivatives.offset()..derivatives.offset() + dim, offset.offset());
}

/// Waits until agent `j` is done with the evaluation `epoch`.
#[inline]
fn wait_for(done: &AtomicU32, epoch: u32) {
    super::team::wait_until(|| done.load(Ordering::Acquire) == epoch);
}
