//! Consensus protocols: the distributed laws that compute an agent's virtual input from what it
//! receives from its neighbours.

use std::fmt::Debug;

use crate::build::BuildContext;
use crate::bus::{AgentBus, EdgeBus, MessageBus};
use crate::error::BuildError;
use crate::lane::{Dual4, F64x4, Real};
use crate::model::topology::ActiveEdge;
use crate::run::mailbox::Mailbox;
use crate::signal::MessageView;

/// The spec of a consensus protocol.
#[typetag::serde]
pub trait ProtocolSpec: Debug + Send + Sync {
    /// Checks the spec and builds the protocol, declaring the signals it reads and writes.
    fn build(&self, ctx: &mut BuildContext<'_>) -> Result<Box<dyn Protocol>, BuildError>;
}

/// A distributed consensus law on board agent i:
///
/// ```text
/// ż_i = g_i(t, z_i, y_i, {(a_ij, e_ij, m_j) : j ∈ N_i(t)}),   v_i = h_i(t, z_i, y_i, {...})
/// ```
///
/// where z_i are the protocol's integrated states (reference velocities, for instance), y_i the
/// agent's measurements and estimates (agent bus), and, for every neighbour j of the *current*
/// graph, a_ij the edge weight, e_ij the edge bus (observer estimates, formation offset) and m_j
/// the message of j. The virtual input v_i is written on the agent bus for the inner loop (or
/// for the plant directly). A leader's reference is one more neighbour.
///
/// Over the run's scalar `R` as a [`Plant`](crate::plant::Plant) is: a protocol written once
/// over any [`Real`] returns itself from [`in_lanes`](Protocol::in_lanes).
pub trait Protocol<R: Real = f64>: Send + Sync {
    /// The dimension of z.
    fn state_dim(&self) -> usize;

    /// Writes z(0) from the agent's measurements at t = 0.
    fn init(&self, t: f64, agent_bus: &AgentBus<R>, z: &mut [R]);

    /// Computes ż and writes the virtual input (and any published signal).
    fn evaluate(&self, io: &mut ProtocolIo<'_, R>, z: &[R], dz: &mut [R]);

    /// The Euler angle this law brings to consensus with its neighbours' (an attitude law's
    /// independently controlled angle), if any, for the preflight
    /// ([`crate::preflight::angle_warnings`]). The default: none.
    fn angle_consensus(&self) -> Option<AngleConsensus> {
        None
    }

    /// The protocol over four runs side by side, when it is written over any [`Real`]
    /// (`Some(self)`); by default `None`, and a run in lanes calls it lane by lane.
    fn in_lanes(&self) -> Option<&dyn Protocol<F64x4>> {
        None
    }

    /// The part over dual numbers ([`Dual4`]: a value with its derivatives with respect to four
    /// parameters), when it is written over any [`Real`] (`Some(self)`). By default `None`: a
    /// sensitivity run ([`crate::sensitivity`]) refuses a model with such a part, whose outputs
    /// would carry no derivative.
    fn in_duals(&self) -> Option<&dyn Protocol<Dual4>> {
        None
    }
}

/// The consensus a law runs on one Euler angle: χ_i = η_i[`angle`] toward its neighbours'
/// η_j[`angle`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct AngleConsensus {
    /// 0 roll, 1 pitch, 2 yaw.
    pub angle: usize,
    /// Whether only the neighbours whose own consensus angle is the same enter it.
    pub same_angle_only: bool,
}

/// What a protocol sees at one evaluation, over the run's scalar `R`.
pub struct ProtocolIo<'a, R = f64> {
    /// Simulated time, s.
    pub t: f64,
    /// The agent bus (measurements, estimates; the protocol writes its outputs here).
    pub agent_bus: &'a mut AgentBus<R>,
    /// The in-neighbours of the agent in the current graph, with its reference if it has one.
    pub neighbors: Neighbors<'a, R>,
    /// The agent's own message, to publish in.
    pub message: &'a mut MessageBus<R>,
}

/// One in-neighbour j of agent i in the current graph.
pub struct Neighbor<'a, R = f64> {
    /// The weight a_ij > 0.
    pub weight: f64,
    /// The bus of the edge i←j.
    pub edge_bus: &'a EdgeBus<R>,
    /// The message of j.
    pub message: MessageView<'a, R>,
    /// Whether j is a reference (a virtual leader) rather than an agent.
    pub is_reference: bool,
}

impl<R> Clone for Neighbor<'_, R> {
    fn clone(&self) -> Self {
        *self
    }
}
impl<R> Copy for Neighbor<'_, R> {}

/// The in-neighbours of one agent in the current graph.
pub struct Neighbors<'a, R = f64> {
    source: Source<'a, R>,
}

/// Where the neighbours' numbers are.
enum Source<'a, R> {
    /// In the network's buffers.
    Network {
        edges: &'a [ActiveEdge],
        edge_buses: &'a [R],
        first_edge: usize,
        edge_stride: usize,
        mailbox: Mailbox<'a, R>,
    },
    /// Copied out for one call ([`crate::by_lane`]: one lane of a run in lanes).
    Listed { neighbors: &'a [ListedNeighbor], numbers: &'a [R], none: &'a [bool] },
}

impl<R> Clone for Source<'_, R> {
    fn clone(&self) -> Self {
        *self
    }
}
impl<R> Copy for Source<'_, R> {}
impl<R> Clone for Neighbors<'_, R> {
    fn clone(&self) -> Self {
        *self
    }
}
impl<R> Copy for Neighbors<'_, R> {}

/// A neighbour whose numbers were copied into one buffer: where its edge bus and its message
/// (whole, as the receiver sees it) lie in it.
#[derive(Clone, Copy, Debug)]
pub(crate) struct ListedNeighbor {
    pub weight: f64,
    pub is_reference: bool,
    pub fresh: bool,
    pub sent: Option<f64>,
    pub edge_bus: (usize, usize),
    pub message: (usize, usize),
}

impl<'a, R: Real> Neighbors<'a, R> {
    /// `edge_buses` holds the buses of the receiver's edges, from edge `first_edge` on.
    pub(crate) fn new(
        edges: &'a [ActiveEdge],
        edge_buses: &'a [R],
        first_edge: usize,
        edge_stride: usize,
        mailbox: Mailbox<'a, R>,
    ) -> Self {
        Neighbors { source: Source::Network { edges, edge_buses, first_edge, edge_stride, mailbox } }
    }

    /// Neighbours copied into `numbers` (`none`: all false, as long as the longest message).
    pub(crate) fn listed(neighbors: &'a [ListedNeighbor], numbers: &'a [R], none: &'a [bool]) -> Self {
        Neighbors { source: Source::Listed { neighbors, numbers, none } }
    }

    /// The number of neighbours.
    pub fn len(&self) -> usize {
        match self.source {
            Source::Network { edges, .. } => edges.len(),
            Source::Listed { neighbors, .. } => neighbors.len(),
        }
    }

    /// Whether the agent has no neighbour now.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Ξ_i = Σ_j a_ij.
    pub fn total_weight(&self) -> f64 {
        match self.source {
            Source::Network { edges, .. } => edges.iter().map(|e| e.weight).sum(),
            Source::Listed { neighbors, .. } => neighbors.iter().map(|n| n.weight).sum(),
        }
    }

    /// Neighbour `k` of [`iter`](Self::iter)'s order.
    #[inline(always)]
    fn neighbor(self, k: usize) -> Neighbor<'a, R> {
        match self.source {
            Source::Network { edges, edge_buses, first_edge, edge_stride, mailbox } => {
                let e = &edges[k];
                let o = (e.edge as usize - first_edge) * edge_stride;
                Neighbor {
                    weight: e.weight,
                    edge_bus: EdgeBus::of(&edge_buses[o..o + edge_stride]),
                    message: mailbox.view_edge(e.edge as usize, e.sender as usize, e.fresh),
                    is_reference: e.reference,
                }
            }
            Source::Listed { neighbors, numbers, none } => {
                let n = &neighbors[k];
                let range = |(start, len): (usize, usize)| &numbers[start..start + len];
                Neighbor {
                    weight: n.weight,
                    edge_bus: EdgeBus::of(range(n.edge_bus)),
                    message: MessageView::resolved(range(n.message), none, n.fresh, n.sent),
                    is_reference: n.is_reference,
                }
            }
        }
    }

    /// The neighbours, in a fixed order.
    pub fn iter(&self) -> impl Iterator<Item = Neighbor<'a, R>> + 'a {
        let neighbors = *self;
        (0..self.len()).map(move |k| neighbors.neighbor(k))
    }
}
