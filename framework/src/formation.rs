//! Formations: the desired offsets p_i of the agents, from which every edge gets
//! d_ij = p_i − p_j (the desired value of x_i − x_j).

use std::fmt::Debug;

use crate::error::BuildError;
use crate::schedule::Outline;

/// The highest derivative of the offsets the engine provides (on `formation_offset_derivatives`).
pub const MAX_OFFSET_ORDER: usize = 6;

/// The spec of a formation shape.
#[typetag::serde]
pub trait FormationSpec: Debug + Send + Sync {
    /// Builds the formation for the agents of the network, in their order.
    fn build(&self, outline: &Outline<'_>) -> Result<Box<dyn Formation>, BuildError>;
}

/// The desired offsets p_i(t) ∈ R^n of the agents, relative to the formation's origin (where
/// the references are). The edge i←j carries d_ij = p_i − p_j; the edge from a reference
/// carries d = p_i.
pub trait Formation: Send + Sync {
    /// n, the dimension of the offsets.
    fn dim(&self) -> usize;

    /// Writes p_i(t) for agent `agent` (its index in the spec).
    fn offset(&self, agent: usize, t: f64, out: &mut [f64]);

    /// Writes the k-th time derivative of p_i at t (k ≤ [`MAX_OFFSET_ORDER`]); by default p_i
    /// for k = 0 and zero otherwise, as for constant offsets.
    fn offset_derivative(&self, agent: usize, t: f64, k: usize, out: &mut [f64]) {
        if k == 0 {
            self.offset(agent, t, out);
        } else {
            out.fill(0.0);
        }
    }

    /// Whether the offsets do not depend on time (the engine then writes them once).
    fn is_constant(&self) -> bool {
        true
    }
}

/// Constant offsets, given per agent in the agents' order.
pub struct ConstantFormation {
    dim: usize,
    offsets: Vec<f64>,
}

impl ConstantFormation {
    /// Offsets p_i, one row of length `dim` per agent.
    pub fn new(dim: usize, offsets: Vec<f64>) -> Self {
        assert!(dim == 0 || offsets.len().is_multiple_of(dim), "offsets of dimension {dim}");
        ConstantFormation { dim, offsets }
    }
}

impl Formation for ConstantFormation {
    fn dim(&self) -> usize {
        self.dim
    }
    fn offset(&self, agent: usize, _t: f64, out: &mut [f64]) {
        out.copy_from_slice(&self.offsets[agent * self.dim..(agent + 1) * self.dim]);
    }
}
