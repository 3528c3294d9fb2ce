//! The generalized Slotine–Li consensus law (40)–(41) for m-th order integrator chains,
//! Theorem 1.
//!
//! With the consensus variable q = x^(m−1) + α_{m−1} x^(m−2) + ⋯ + α_1 x, the law makes q
//! follow the first-order consensus (43) under any switching directed graph with a spanning
//! tree, and the Hurwitz polynomial of the α's brings x along:
//!
//! ```text
//! z_i^(m−1) = (1/Ξ_i) Σ_j a_ij [ (x_j^(m) + d_ij^(m)) − Σ_{k=0}^{m−1} c_k (x_i^(k) − x_j^(k) − d_ij^(k)) ]
//! s_i = ẋ_i − z_i,        u_i = z_i^(m−1) − k_1 s_i − ⋯ − k_{m−1} s_i^(m−2)
//! c_0 = α_1,   c_k = α_k + α_{k+1} (1 ≤ k ≤ m − 2),   c_{m−1} = 1 + α_{m−1}
//! ```
//!
//! (40) with the formation offsets d_ij = p_i − p_j and their derivatives; a reference is a
//! neighbour whose x^(k) are the derivatives of its position. The reference velocity z_i is
//! integrated (its m − 1 derivatives below z^(m−1) are the protocol's state), so it stays
//! continuous when the graph switches, unlike (35). For m = 1 the law is Lemma 1's (9):
//! u_i = (1/Ξ_i) Σ_j a_ij [ẋ_j − α_1 (x_i − x_j − d_ij)], with no state.
//!
//! z(0) = ẋ(0) and its derivatives x^(k+1)(0), so that s and its derivatives start at zero.
//!
//! Remark 4's variants: `consensus` replaces the linear first-order law inside z^(m−1) (see
//! [`ConsensusLaw`]; with the local disagreement ε_i of q, (40) is z^(m−1) = (1/Ξ_i) Σ_j a_ij
//! [x_j^(m) + d_ij^(m) − Σ_{k=1}^{m−1} α_k Δ_ij^(k)] − ψ(ε_i), Δ_ij^(k) = x_i^(k) − x_j^(k) − d_ij^(k),
//! ε_i = (1/Ξ_i) Σ_j a_ij [Δ_ij^(m−1) + Σ_{k=1}^{m−1} α_k Δ_ij^(k−1)], and ψ(ε) = ε gives back the c_k
//! form above), and `sliding` replaces the linear law of s (see [`SlidingLaw`]).

use serde::{Deserialize, Serialize};

use cohort::build::FORMATION_OFFSET_DERIVATIVES;
use cohort::formation::MAX_OFFSET_ORDER;
use cohort::lane::{Dual4, F64x4, Real};
use cohort::parameter::Parameter;
use cohort::prelude::*;

use super::consensus_law::ConsensusLaw;
use super::hurwitz::is_hurwitz;
use super::sliding_law::SlidingLaw;
use crate::capabilities::ChainShape;
use crate::chains::MAX_CHAIN_ORDER;
use crate::references::MAX_ORDER as REFERENCE_ORDER;
use crate::signals;

/// The generalized Slotine–Li law (40) for m-th order integrator chains (Theorem 1): consensus
/// tracking under switching directed graphs with a spanning tree, for any order m.
#[derive(Clone, Debug, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct GeneralizedSlotineLiSpec {
    /// α_1, …, α_{m−1}: A(α) of (41) must be Hurwitz (for m = 1, one number: Lemma 1's α > 0;
    /// none with a nonlinear `consensus`, which carries its own gain).
    pub alpha: Vec<Parameter>,
    /// k_1, …, k_{m−1}: A(k) of (41) must be Hurwitz (empty for m = 1). With `sliding: Sign`,
    /// k_1, …, k_{m−2} make the surface's polynomial (Hurwitz) and k_{m−1} > 0 is the switching gain.
    #[serde(default)]
    pub k: Vec<Parameter>,
    /// The first-order consensus law inside z^(m−1): the paper's `Linear` (9), or Remark 4's
    /// `FiniteTime` and `Bounded`.
    #[serde(default)]
    pub consensus: ConsensusLaw,
    /// The law of the sliding variable s: the paper's `Linear`, or Remark 4's `Sign`.
    #[serde(default)]
    pub sliding: SlidingLaw,
    /// Accept gains whose companion matrices are not Hurwitz (for experiments outside Theorem 1).
    #[serde(default)]
    pub unchecked_gains: bool,
}

/// The built law.
pub struct GeneralizedSlotineLi {
    m: usize,
    n: usize,
    alpha: Vec<Parameter>,
    k: Vec<Parameter>,
    consensus: ConsensusLaw,
    sliding: SlidingLaw,
    own: SliceSignal<AgentBus>,
    input: SliceSignal<AgentBus>,
    neighbor_state: SliceSignal<MessageBus>,
    neighbor_top: SliceSignal<MessageBus>,
    reference: SliceSignal<MessageBus>,
    offsets: SliceSignal<EdgeBus>,
}

#[cohort::plugin("GeneralizedSlotineLi", contract = GENERALIZED_SLOTINE_LI_SIGNALS)]
impl ProtocolSpec for GeneralizedSlotineLiSpec {
    fn build(&self, ctx: &mut BuildContext<'_>) -> Result<Box<dyn Protocol>, BuildError> {
        let ChainShape { order: m, dim: n } = ctx.capability::<ChainShape>()?;
        let values = |p: &[Parameter]| p.iter().map(|g| g.value()).collect::<Vec<f64>>();
        let (alpha, k) = (values(&self.alpha), values(&self.k));
        self.consensus.validate("consensus")?;
        let linear = self.consensus.is_linear();
        let wanted = if m > 1 {
            m - 1
        } else if linear {
            1
        } else {
            0
        };
        if self.alpha.len() != wanted {
            let what = if m == 1 && !linear {
                "none for a chain of order 1 with a nonlinear consensus law, whose gain takes α's place".to_string()
            } else {
                format!("{wanted} number(s) for a chain of order {m} (α_1, …, α_{{m−1}})")
            };
            return Err(BuildError::field("alpha", format!("needs {what}, got {}", self.alpha.len())));
        }
        if self.k.len() != m - 1 {
            return Err(BuildError::field("k", format!("needs m − 1 = {} numbers, got {}", m - 1, self.k.len())));
        }
        if let SlidingLaw::Sign(sign) = self.sliding {
            if m == 1 {
                return Err(BuildError::field(
                    "sliding",
                    "a chain of order 1 has no sliding variable; only `Linear` applies",
                ));
            }
            sign.validate("sliding")?;
            ensure_positive("k", k[m - 2]).map_err(|_| {
                BuildError::field(
                    "k",
                    format!("k_{} = {} is the switching gain of `sliding: Sign` and must be positive", m - 1, k[m - 2]),
                )
            })?;
            if !self.unchecked_gains && !is_hurwitz(&k[..m - 2]) {
                return Err(BuildError::field(
                    "k",
                    format!(
                        "{:?}: with `sliding: Sign`, A(k_1, …, k_{}) of the sliding surface must be Hurwitz",
                        &k[..m - 2],
                        m - 2
                    ),
                ));
            }
        }
        if !self.unchecked_gains {
            let alpha_ok = if m == 1 { !linear || alpha[0] > 0.0 } else { is_hurwitz(&alpha) };
            if !alpha_ok {
                return Err(BuildError::field(
                    "alpha",
                    format!(
                        "{:?}: the companion matrix A(α) of (41) is not Hurwitz (λ^{} + α_{} λ^{} + … + α_1 has a root with Re λ ≥ 0); \
                         Theorem 1 needs it (set `unchecked_gains: true` to run anyway)",
                        alpha,
                        m - 1,
                        m - 1,
                        m.saturating_sub(2)
                    ),
                ));
            }
            if self.sliding.is_linear() && !is_hurwitz(&k) {
                return Err(BuildError::field(
                    "k",
                    format!("{:?}: the companion matrix A(k) of (41) is not Hurwitz; Theorem 1 needs it", k),
                ));
            }
        }
        Ok(Box::new(GeneralizedSlotineLi {
            m,
            n,
            alpha: self.alpha.clone(),
            k: self.k.clone(),
            consensus: self.consensus,
            sliding: self.sliding,
            own: ctx.slice::<AgentBus>(signals::CHAIN_STATE, m * n, Access::Read)?,
            input: ctx.slice::<AgentBus>(signals::CHAIN_INPUT, n, Access::Write)?,
            neighbor_state: ctx.subscribe_slice_from(signals::CHAIN_STATE, m * n, Senders::Agents)?,
            neighbor_top: ctx.subscribe_slice_from(signals::CHAIN_TOP, n, Senders::Agents)?,
            reference: ctx.subscribe_slice_from(
                signals::POSITION_DERIVATIVES,
                3 * (REFERENCE_ORDER + 1),
                Senders::References,
            )?,
            offsets: ctx.slice::<EdgeBus>(FORMATION_OFFSET_DERIVATIVES, n * (MAX_OFFSET_ORDER + 1), Access::Read)?,
        }))
    }
}

/// What `GeneralizedSlotineLi` reads and writes (m, n: the order and dimension of the agent's
/// `IntegratorChain`).
const GENERALIZED_SLOTINE_LI_SIGNALS: &[SignalUse] = &[
    SignalUse::read_slice(Bus::Agent, signals::CHAIN_STATE, "order × dim", "x, ẋ, …, x^(m−1)"),
    SignalUse::write_slice(Bus::Agent, signals::CHAIN_INPUT, "dim", "u = x^(m)"),
    SignalUse::read_slice(
        Bus::Edge,
        FORMATION_OFFSET_DERIVATIVES,
        "dim × 7",
        "d_ij and its derivatives (the engine writes it)",
    ),
    SignalUse::read_slice(Bus::Message, signals::CHAIN_STATE, "order × dim", "x_j, ẋ_j, …").from(Senders::Agents),
    SignalUse::read_slice(Bus::Message, signals::CHAIN_TOP, "dim", "x_j^(m)").from(Senders::Agents),
    SignalUse::read_slice(Bus::Message, signals::POSITION_DERIVATIVES, "3 × 7", "m, m/s, …, m/s⁶")
        .from(Senders::References),
];

impl GeneralizedSlotineLi {
    /// x_j^(k)[c] of a neighbour: a chain's state or input, or a reference's position derivative
    /// (a reference has three coordinates; further ones are zero).
    #[inline]
    fn neighbor<R: Real>(&self, n: &Neighbor<'_, R>, k: usize, coord: usize) -> R {
        if n.is_reference {
            if coord < 3 { n.message.slice(self.reference)[3 * k + coord] } else { R::zero() }
        } else if k < self.m {
            n.message.slice(self.neighbor_state)[k * self.n + coord]
        } else {
            n.message.slice(self.neighbor_top)[coord]
        }
    }

    /// The gains over the run's scalar: α, k and c of (40), c_0 = α_1, c_j = α_j + α_{j+1},
    /// c_{m−1} = 1 + α_{m−1} (for m = 1, c = α), each held in the first entries of a
    /// `MAX_CHAIN_ORDER` array (the counts are the model's: `alpha.len()`, `k.len()`, m).
    #[inline]
    fn gains<R: Real>(&self) -> Gains<R> {
        let m = self.m;
        let alpha: [R; MAX_CHAIN_ORDER] = std::array::from_fn(|j| self.alpha.get(j).map_or(R::zero(), |a| a.get()));
        let k: [R; MAX_CHAIN_ORDER] = std::array::from_fn(|j| self.k.get(j).map_or(R::zero(), |g| g.get()));
        let c: [R; MAX_CHAIN_ORDER] = if m == 1 {
            alpha
        } else {
            std::array::from_fn(|j| match j {
                0 => alpha[0],
                j if j == m - 1 => alpha[m - 2] + 1.0,
                j if j < m => alpha[j - 1] + alpha[j],
                _ => R::zero(),
            })
        };
        Gains { alpha, k, c }
    }
}

/// The law's gains over the run's scalar ([`GeneralizedSlotineLi::gains`]).
struct Gains<R> {
    alpha: [R; MAX_CHAIN_ORDER],
    k: [R; MAX_CHAIN_ORDER],
    c: [R; MAX_CHAIN_ORDER],
}

impl<R: Real> Protocol<R> for GeneralizedSlotineLi {
    fn state_dim(&self) -> usize {
        (self.m - 1) * self.n
    }

    /// z^(k)(0) = x^(k+1)(0): s and its derivatives start at zero.
    fn init(&self, _t: f64, bus: &AgentBus<R>, z: &mut [R]) {
        let x = self.own.load(bus);
        z.copy_from_slice(&x[self.n..]);
    }

    fn evaluate(&self, io: &mut ProtocolIo<'_, R>, z: &[R], dz: &mut [R]) {
        R::wide(
            #[inline(always)]
            || {
                let (m, n) = (self.m, self.n);
                let gains = self.gains::<R>();
                let k = &gains.k[..self.k.len()];
                let total = io.neighbors.total_weight();
                for coord in 0..n {
                    let x = |j: usize| self.own.load(&*io.agent_bus)[j * n + coord];
                    // z^(m−1); without neighbours, hold the reference (its top derivative is zero)
                    let top = if total > 0.0 {
                        if self.consensus.is_linear() {
                            self.linear_top(io, &gains, coord) / total
                        } else {
                            self.nonlinear_top(io, &gains, coord, total)
                        }
                    } else {
                        R::zero()
                    };
                    let u = if self.sliding.is_linear() {
                        let mut u = top;
                        for (j, &gain) in k.iter().enumerate() {
                            // s^(j) = x^(j+1) − z^(j)
                            u -= gain * (x(j + 1) - z[j * n + coord]);
                        }
                        u
                    } else {
                        top + self.sliding.feedback(k, |j| x(j + 1) - z[j * n + coord])
                    };
                    self.input.load_mut(&mut *io.agent_bus)[coord] = u;
                    if m > 1 {
                        for j in 0..m - 2 {
                            dz[j * n + coord] = z[(j + 1) * n + coord];
                        }
                        dz[(m - 2) * n + coord] = top;
                    }
                }
            },
        )
    }

    fn in_lanes(&self) -> Option<&dyn Protocol<F64x4>> {
        Some(self)
    }

    fn in_duals(&self) -> Option<&dyn Protocol<Dual4>> {
        Some(self)
    }
}

impl GeneralizedSlotineLi {
    /// Ξ_i z^(m−1) of the linear law (40), one coordinate.
    fn linear_top<R: Real>(&self, io: &ProtocolIo<'_, R>, gains: &Gains<R>, coord: usize) -> R {
        let (m, n) = (self.m, self.n);
        let x = |j: usize| self.own.load(&*io.agent_bus)[j * n + coord];
        let mut sum = R::zero();
        for nb in io.neighbors.iter() {
            let d = self.offsets.load(nb.edge_bus);
            let dk = |j: usize| d[j * n + coord];
            let mut term = self.neighbor(&nb, m, coord) + dk(m);
            for (j, &cj) in gains.c[..m].iter().enumerate() {
                term -= cj * (x(j) - self.neighbor(&nb, j, coord) - dk(j));
            }
            sum += term * nb.weight;
        }
        sum
    }

    /// z^(m−1) with a nonlinear consensus law: the neighbours' motion, less ψ(ε_i) (module docs).
    fn nonlinear_top<R: Real>(&self, io: &ProtocolIo<'_, R>, gains: &Gains<R>, coord: usize, total: f64) -> R {
        let (m, n) = (self.m, self.n);
        let x = |j: usize| self.own.load(&*io.agent_bus)[j * n + coord];
        let (mut motion, mut disagreement) = (R::zero(), R::zero());
        for nb in io.neighbors.iter() {
            let d = self.offsets.load(nb.edge_bus);
            // Δ^(j) = x_i^(j) − x_j^(j) − d_ij^(j)
            let delta = |j: usize| x(j) - self.neighbor(&nb, j, coord) - d[j * n + coord];
            let mut feed = self.neighbor(&nb, m, coord) + d[m * n + coord];
            let mut eps = delta(m - 1);
            for (j, &aj) in gains.alpha[..self.alpha.len()].iter().enumerate() {
                // α_{j+1}: Δ^(j+1) in the motion, Δ^(j) in q
                feed -= aj * delta(j + 1);
                eps += aj * delta(j);
            }
            motion += feed * nb.weight;
            disagreement += eps * nb.weight;
        }
        motion / total - self.consensus.apply(1.0, disagreement / total)
    }
}
