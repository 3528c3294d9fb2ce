//! Formations: the desired offsets p_i of the agents, from which every edge gets
//! d_ij = p_i − p_j (the desired value of x_i − x_j).

use std::fmt::Debug;

use crate::error::BuildError;
use crate::lane::Real;
use crate::parameter::Parameter;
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

    /// The offsets p_i as parameters of a sensitivity run ([`crate::parameter`]), agent-major
    /// (entry `agent * dim + c` is component c of p_i), when a run differentiates with respect to
    /// some of them; `None` (the default) when every offset is a plain number. The values must be
    /// those [`offset`](Self::offset) writes.
    fn offset_parameters(&self) -> Option<&[Parameter]> {
        None
    }
}

/// Component `index` (agent-major) of the offsets, of value `value`, over the run's scalar: the
/// variable pₖ where it is a seeded parameter of `parameters`, the value otherwise.
#[inline]
pub(crate) fn offset_component<R: Real>(parameters: Option<&[Parameter]>, index: usize, value: f64) -> R {
    match parameters.and_then(|p| p.get(index)) {
        Some(p) => p.get(),
        None => R::splat(value),
    }
}

/// Constant offsets, given per agent in the agents' order.
pub struct ConstantFormation {
    dim: usize,
    offsets: Vec<f64>,
    /// The offsets as parameters, when a sensitivity run seeded some of them.
    parameters: Option<Vec<Parameter>>,
}

impl ConstantFormation {
    /// Offsets p_i, one row of length `dim` per agent.
    pub fn new(dim: usize, offsets: Vec<f64>) -> Self {
        assert!(dim == 0 || offsets.len().is_multiple_of(dim), "offsets of dimension {dim}");
        ConstantFormation { dim, offsets, parameters: None }
    }

    /// Offsets p_i, one row of length `dim` per agent, read from the spec as [`Parameter`]s: a
    /// sensitivity run can differentiate with respect to each of them.
    pub fn with_parameters(dim: usize, offsets: Vec<Parameter>) -> Self {
        let seeded = offsets.iter().any(|p| p.tangent().is_some());
        let mut formation = ConstantFormation::new(dim, offsets.iter().map(|p| p.value()).collect());
        formation.parameters = seeded.then_some(offsets);
        formation
    }
}

impl Formation for ConstantFormation {
    fn dim(&self) -> usize {
        self.dim
    }
    fn offset(&self, agent: usize, _t: f64, out: &mut [f64]) {
        out.copy_from_slice(&self.offsets[agent * self.dim..(agent + 1) * self.dim]);
    }
    fn offset_parameters(&self) -> Option<&[Parameter]> {
        self.parameters.as_deref()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lane::Dual4;

    #[test]
    fn offsets_are_parameters_only_when_a_run_seeded_some() {
        let plain = ConstantFormation::with_parameters(3, [1.0, 2.0, 3.0].map(Parameter::new).to_vec());
        assert!(plain.offset_parameters().is_none(), "plain numbers keep the constant path");
        let seeded = ConstantFormation::with_parameters(
            3,
            vec![Parameter::new(1.0), Parameter::seeded(2.0, 3), Parameter::new(3.0)],
        );
        let mut p = [0.0; 3];
        seeded.offset(0, 0.0, &mut p);
        assert_eq!(p, [1.0, 2.0, 3.0]);
        let y: Dual4 = offset_component(seeded.offset_parameters(), 1, p[1]);
        assert_eq!((y.value, y.tangent), (2.0, [0.0, 0.0, 0.0, 1.0]));
        let x: Dual4 = offset_component(seeded.offset_parameters(), 0, p[0]);
        assert_eq!(x.tangent, [0.0; 4]);
    }
}
