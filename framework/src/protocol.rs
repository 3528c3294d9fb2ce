//! Consensus protocols: the distributed laws that compute an agent's virtual input from what it
//! receives from its neighbours.

use std::fmt::Debug;

use crate::build::BuildContext;
use crate::bus::{AgentBus, EdgeBus, MessageBus};
use crate::error::BuildError;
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
pub trait Protocol: Send + Sync {
    /// The dimension of z.
    fn state_dim(&self) -> usize;

    /// Writes z(0) from the agent's measurements at t = 0.
    fn init(&self, t: f64, agent_bus: &AgentBus, z: &mut [f64]);

    /// Computes ż and writes the virtual input (and any published signal).
    fn evaluate(&self, io: &mut ProtocolIo<'_>, z: &[f64], dz: &mut [f64]);

    /// The Euler angle this law brings to consensus with its neighbours' (an attitude law's
    /// independently controlled angle), if any, for the preflight
    /// ([`crate::preflight::angle_warnings`]). The default: none.
    fn angle_consensus(&self) -> Option<AngleConsensus> {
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

/// What a protocol sees at one evaluation.
pub struct ProtocolIo<'a> {
    /// Simulated time, s.
    pub t: f64,
    /// The agent bus (measurements, estimates; the protocol writes its outputs here).
    pub agent_bus: &'a mut AgentBus,
    /// The in-neighbours of the agent in the current graph, with its reference if it has one.
    pub neighbors: Neighbors<'a>,
    /// The agent's own message, to publish in.
    pub message: &'a mut MessageBus,
}

/// One in-neighbour j of agent i in the current graph.
#[derive(Clone, Copy)]
pub struct Neighbor<'a> {
    /// The weight a_ij > 0.
    pub weight: f64,
    /// The bus of the edge i←j.
    pub edge_bus: &'a EdgeBus,
    /// The message of j.
    pub message: MessageView<'a>,
    /// Whether j is a reference (a virtual leader) rather than an agent.
    pub is_reference: bool,
}

/// The in-neighbours of one agent in the current graph.
#[derive(Clone, Copy)]
pub struct Neighbors<'a> {
    edges: &'a [ActiveEdge],
    edge_buses: &'a [f64],
    first_edge: usize,
    edge_stride: usize,
    mailbox: Mailbox<'a>,
}

impl<'a> Neighbors<'a> {
    /// `edge_buses` holds the buses of the receiver's edges, from edge `first_edge` on.
    pub(crate) fn new(
        edges: &'a [ActiveEdge],
        edge_buses: &'a [f64],
        first_edge: usize,
        edge_stride: usize,
        mailbox: Mailbox<'a>,
    ) -> Self {
        Neighbors { edges, edge_buses, first_edge, edge_stride, mailbox }
    }

    /// The number of neighbours.
    pub fn len(&self) -> usize {
        self.edges.len()
    }

    /// Whether the agent has no neighbour now.
    pub fn is_empty(&self) -> bool {
        self.edges.is_empty()
    }

    /// Ξ_i = Σ_j a_ij.
    pub fn total_weight(&self) -> f64 {
        self.edges.iter().map(|e| e.weight).sum()
    }

    /// The neighbours, in a fixed order.
    pub fn iter(&self) -> impl Iterator<Item = Neighbor<'a>> + 'a {
        let Neighbors { edges, edge_buses, first_edge, edge_stride, mailbox } = *self;
        edges.iter().map(move |e| {
            let o = (e.edge as usize - first_edge) * edge_stride;
            Neighbor {
                weight: e.weight,
                edge_bus: EdgeBus::of(&edge_buses[o..o + edge_stride]),
                message: mailbox.view_edge(e.edge as usize, e.sender as usize, e.fresh),
                is_reference: e.reference,
            }
        })
    }
}
