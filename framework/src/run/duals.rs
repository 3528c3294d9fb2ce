//! One run with its derivatives: the run state over dual numbers.
//!
//! Every number of a [`RunState<Dual4>`] is a value with its derivatives with respect to four
//! parameters ([`crate::lane::Dual`]). Its values are the run's own: the same operations on the
//! same numbers, so the value of every number is the bits of the `f64` run. A run goes into duals
//! as it is before x(0) is computed ([`RunState::new`]), with the derivatives of x(0) seeded
//! (∂x(0)/∂pₖ for an initial condition pₖ; zero for a gain), and the start computes the rest.

use super::state::RunState;
use crate::body::BodyState;
use crate::lane::Dual4;

/// The numbers of `values` as constants.
fn constants(values: &[f64]) -> Vec<Dual4> {
    values.iter().map(|&v| Dual4::constant(v)).collect()
}

/// The values of `duals` into `out`.
fn values_into(duals: &[Dual4], out: &mut [f64]) {
    for (o, d) in out.iter_mut().zip(duals) {
        *o = d.value;
    }
}

impl RunState<Dual4> {
    /// The run `run` (of a model with no links and a time-driven schedule, as it is before x(0)
    /// is computed) over dual numbers, with ∂x_i(0)/∂pₖ = `x_tangents[j].1[k]` for each
    /// `(i, _)` of `x_tangents`; every other number starts as a constant.
    pub fn seeded(run: &RunState, x_tangents: &[(usize, [f64; 4])]) -> Self {
        let mut x = constants(&run.x);
        for &(i, tangent) in x_tangents {
            if let Some(xi) = x.get_mut(i) {
                xi.tangent = tangent;
            }
        }
        RunState {
            t: run.t,
            x,
            seed: run.seed,
            node_keys: run.node_keys.clone(),
            bodies: run.bodies.iter().map(BodyState::splat).collect(),
            state_message: constants(&run.state_message),
            input_message: constants(&run.input_message),
            delayed: constants(&run.delayed),
            snapshot: constants(&run.snapshot),
            agent_bus: constants(&run.agent_bus),
            edge_bus: constants(&run.edge_bus),
            offsets: run.offsets.clone(),
            active: run.active,
            graphs: Vec::new(),
            formed: 0,
            edges: None,
            schedule: None,
            links: None,
            cursor: run.cursor.clone(),
        }
    }

    /// The values written into `run` (a run state of the same model): what a view of the run
    /// reads.
    pub fn values_into(&self, run: &mut RunState) {
        run.t = self.t;
        values_into(&self.x, &mut run.x);
        for (body, duals) in run.bodies.iter_mut().zip(&self.bodies) {
            *body = duals.lane(0);
        }
        values_into(&self.state_message, &mut run.state_message);
        values_into(&self.input_message, &mut run.input_message);
        values_into(&self.delayed, &mut run.delayed);
        values_into(&self.snapshot, &mut run.snapshot);
        values_into(&self.agent_bus, &mut run.agent_bus);
        values_into(&self.edge_bus, &mut run.edge_bus);
        run.offsets.copy_from_slice(&self.offsets);
        run.active = self.active;
        run.cursor.clone_from(&self.cursor);
    }

    /// The nodes' bodies, with their derivatives.
    pub fn bodies(&self) -> &[BodyState<Dual4>] {
        &self.bodies
    }

    /// The index of the first number of x whose value or a derivative is not finite, if any.
    pub(crate) fn first_non_finite(&self) -> Option<usize> {
        self.x.iter().position(|d| !d.value.is_finite() || d.tangent.iter().any(|t| !t.is_finite()))
    }
}
