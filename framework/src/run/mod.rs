//! Running a model: the state of one run, the engine that evaluates it, and what the world
//! sees of it.
//!
//! A run of a [`Model`](crate::model::Model) is a [`RunState`] (every number the run changes,
//! `Clone`) evaluated by an [`Executor`] (the threads, and what one step needs); recorders and
//! other programs see it through a [`RunView`].
//!
//! # One evaluation of F(t, x)
//! 1. *References and plants.* Every reference writes its message and body at t; every plant
//!    computes its body (ground truth) and publishes its state-derived message signals
//!    ([`Plant::observe`](crate::plant::Plant::observe)); every agent's on-board sensors
//!    measure. None of this depends on the order of agents.
//! 2. *Control, in the order of the current graph.* Agents are taken in a topological order of
//!    the current graph (senders before receivers; ties by agent index), and for each agent:
//!    agent observer; for each edge i←j with a running observer or in the current graph, the
//!    edge sensors and the edge observer; the protocol (with the current graph's neighbours);
//!    the inner loop; the plant's derivative, which publishes the input-derived signals.
//!
//! So a receiver sees the current input-derived signals (an acceleration, say) of every
//! neighbour evaluated before it. **On a graph with a directed cycle** no such order exists:
//! the strongly connected components are taken in topological order and the agents of one
//! component by index, and an edge from an agent evaluated later (an edge that closes a cycle)
//! delivers the input-derived signals its sender published at the first stage of the *previous*
//! step, held through the four stages of the current one: a communication delay of one step.
//! The same holds for edges outside the current graph that feed a running observer. State-derived
//! signals are always current. (State- and input-derived signals live in separate buffers, so
//! that a receiver never reads a buffer its sender is writing.)
//!
//! # Threads
//! An executor keeps a [`team`] of threads that spin between evaluations (the caller is one of
//! them). Phase 1 is split over threads by contiguous chunks of agents; phase 2 follows a
//! [`thread_plan`] per graph, in which each thread owns whole subtrees of the graph, takes its
//! agents in the graph's order and waits, before an agent, for its fresh senders that other
//! threads evaluate. One thread is the plan of one thread: every agent in the graph's order.
//! Every agent computes from exactly the values it would see on one thread, so a run's outputs
//! do not depend on the number of threads.
//!
//! # Switching
//! The graph changes only at the schedule's switching times, which the integrator never steps
//! over, or, for a state-dependent schedule, at the end of a step. For each graph the engine
//! compiles, once, the evaluation order and the in-edges of every agent (a flat array per
//! graph), so a switch swaps one index.

pub(crate) mod blow_up;
mod cursor;
mod duals;
pub(crate) mod engine;
mod evaluation;
mod executor;
mod lanes;
pub(crate) mod links;
pub(crate) mod mailbox;
mod phases;
pub(crate) mod scalar;
pub(crate) mod shared;
mod stage_state;
mod start;
mod state;
mod step;
mod switching;
mod team;
mod thread_plan;
mod updates;
mod view;

pub(crate) use cursor::Cursor;
pub use executor::{Executor, Threads};
pub use lanes::{LANES, LaneMismatch};
pub use links::LinkStats;
pub use scalar::RunScalar;
pub use state::RunState;
pub(crate) use state::edge_ends as state_edge_ends;
pub use view::RunView;
