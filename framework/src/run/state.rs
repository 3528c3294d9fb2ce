//! The run state: every number a run of a model changes, in one `Clone` value.
//!
//! A [`RunState`] is to a [`Model`] what Drake's `Context` is to its `System`: the time, the
//! state vector x, the buffers the last evaluation filled (bodies, messages, buses, which hold
//! the samples of sampled sensors between their times), the messages an edge that closes a cycle
//! delivers one step late, the links' packets, which graph is active, and, for a state-dependent
//! schedule, the graphs met so far and the senders of the edge slots. Cloning it is a snapshot;
//! assigning a clone back restores the run exactly, and two states of one model run side by side.
//!
//! Every number lies in a flat `Vec<R>` laid out by the model (per agent, per node, per edge),
//! `R` the run's scalar ([`RunScalar`]): `f64` for one run, [`F64x4`](crate::lane::F64x4) for
//! four runs of one model side by side, lane k of every number being run k's
//! ([`RunState::from_lanes`]). The layout is the model's, and only the numbers are the run's.
//! What every lane shares (the time, the active graph, the formation's offsets, which the model
//! gives) is kept once. What is scratch within one step (the RK4 stages, the threads'
//! flags) is not here but in the [`Executor`](super::Executor).

use super::cursor::Cursor;
use super::links::LinkState;
use super::scalar::RunScalar;
use crate::body::BodyState;
use crate::model::{Edge, Model, Topology};
use crate::random::RunSeed;
use crate::schedule::ScheduleRun;

/// Everything a run of a model changes (four runs' numbers, lane by lane, over
/// [`F64x4`](crate::lane::F64x4)).
#[derive(Clone)]
pub struct RunState<R: RunScalar = f64> {
    /// The time of `x`, s.
    pub(crate) t: f64,
    /// The state vector.
    pub(crate) x: Vec<R>,
    /// The run's seed (lane 0's, in lanes) and the key of every node's random draws (agents,
    /// then references), from the seed and the node's name (one per lane).
    pub(crate) seed: RunSeed,
    pub(crate) node_keys: Vec<R::Keys>,
    /// The ground truth of every node at the last evaluation.
    pub(crate) bodies: Vec<BodyState<R>>,
    /// The state-derived signals of every node's message (written in phase 1).
    pub(crate) state_message: Vec<R>,
    /// The input-derived signals of every node's message (written in phase 2), packed
    /// ([`Model::input_pairs`]).
    pub(crate) input_message: Vec<R>,
    /// The input-derived signals published at the first stage of the previous step, which
    /// edges that deliver late read.
    pub(crate) delayed: Vec<R>,
    /// The input-derived signals of this step's first stage, to become `delayed`.
    pub(crate) snapshot: Vec<R>,
    pub(crate) agent_bus: Vec<R>,
    pub(crate) edge_bus: Vec<R>,
    /// p_i^(k)(t) of every agent: orders 0..=MAX_OFFSET_ORDER, `dim` numbers each.
    pub(crate) offsets: Vec<f64>,
    /// The active graph: an index into the model's topologies, then into `graphs`.
    pub(crate) active: usize,
    /// The graphs a state-dependent schedule gave during the run, compiled.
    pub(crate) graphs: Vec<Topology>,
    /// How many graphs the state-dependent schedule formed so far (a new one is named
    /// `<its name> #<this count>`).
    pub(crate) formed: usize,
    /// The edges with their current senders, when a state-dependent schedule assigns edge
    /// slots (otherwise the model's edges).
    pub(crate) edges: Option<Vec<Edge>>,
    /// What a state-dependent schedule keeps.
    pub(crate) schedule: Option<Box<dyn ScheduleRun>>,
    /// The links' packets and what each edge holds, when the links are not ideal.
    pub(crate) links: Option<LinkState<R>>,
    /// Where the run is on its time grid.
    pub(crate) cursor: Cursor,
}

impl RunState {
    /// The buffers of a run of `model` with the given seed, before x(0) is computed: zeros
    /// everywhere, the plants at their initial states.
    pub(crate) fn new(model: &Model, seed: RunSeed) -> Self {
        let nodes = model.node_count();
        let n = model.agent_count();
        let ms = model.layouts.message.stride();
        let is = model.input_pairs.len();
        let node_keys: Vec<u64> =
            model.agent_names.iter().chain(&model.reference_names).map(|name| seed.node_key(name)).collect();
        let mut x = vec![0.0; model.state_dim];
        let mut from = 0;
        for slot in &model.agents {
            let plant = slot.at(&model.kinds[slot.kind as usize].plant_x);
            x[plant.clone()].copy_from_slice(&model.plant_x0[from..from + plant.len()]);
            from += plant.len();
        }
        let links = model.links.as_ref().map(|l| l.start_state(&edge_ends(&model.edges), &node_keys));
        let mut agent_bus = vec![0.0; n * model.layouts.agent.stride()];
        for i in 0..n {
            let bus = &mut agent_bus[i * model.layouts.agent.stride()..];
            for input in model.external_inputs(i) {
                bus[input.offset..input.offset + input.initial.len()].copy_from_slice(input.initial);
            }
        }
        RunState {
            t: 0.0,
            x,
            seed,
            node_keys,
            bodies: vec![BodyState::default(); nodes],
            state_message: vec![0.0; nodes * ms],
            input_message: vec![0.0; nodes * is],
            delayed: vec![0.0; nodes * is],
            snapshot: vec![0.0; nodes * is],
            agent_bus,
            edge_bus: vec![0.0; model.edges.len() * model.layouts.edge.stride()],
            offsets: vec![0.0; n * model.offset_block()],
            active: model.schedule.graph_at(0.0),
            graphs: Vec::new(),
            formed: 0,
            edges: model.slots.then(|| model.edges.clone()),
            schedule: model.schedule.start_run(),
            links,
            cursor: Cursor::default(),
        }
    }
}

impl<R: RunScalar> RunState<R> {
    /// The time of the state, s.
    pub fn t(&self) -> f64 {
        self.t
    }

    /// The state vector x.
    pub fn x(&self) -> &[R] {
        &self.x
    }

    /// The seed the run draws from.
    pub fn seed(&self) -> RunSeed {
        self.seed
    }

    /// The edges as they are now (edge slots have their current senders).
    pub(crate) fn edges<'a>(&'a self, model: &'a Model) -> &'a [Edge] {
        self.edges.as_deref().unwrap_or(&model.edges)
    }

    /// Topology `k`: the model's, then those the run compiled.
    pub(crate) fn topology<'a>(&'a self, model: &'a Model, k: usize) -> &'a Topology {
        let own = model.topologies.len();
        if k < own { &model.topologies[k] } else { &self.graphs[k - own] }
    }
}

/// (receiver, sender, from a reference) of each edge, for the links.
pub(crate) fn edge_ends(edges: &[Edge]) -> Vec<(usize, usize, bool)> {
    edges.iter().map(|e| (e.receiver, e.sender, e.reference)).collect()
}
