//! Four runs of one model in one run state: laying them side by side, reading one out, and
//! refilling a lane whose run has ended.
//!
//! Lane k of every number of a [`RunState<F64x4>`] is run k's; what the runs share (the time,
//! the active graph, the formation's offsets, the cursor) is kept once. Runs go into lanes as
//! they are before x(0) is computed ([`RunState::new`]), each with its own initial state and
//! seed, and the lanes' start computes x(0) for all four.

use super::state::RunState;
use crate::body::BodyState;
use crate::lane::{F64x4, Real};

/// How many runs a lane state holds.
pub const LANES: usize = 4;

/// Why runs cannot share lanes.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("runs cannot share lanes: {0}")]
pub struct LaneMismatch(pub String);

/// Interleaves `numbers` of four runs.
fn interleave(lanes: [&[f64]; LANES]) -> Vec<F64x4> {
    (0..lanes[0].len()).map(|i| F64x4::new(std::array::from_fn(|k| lanes[k][i]))).collect()
}

/// Lane `k` of `lanes` into `out`.
fn take_into(lanes: &[F64x4], k: usize, out: &mut [f64]) {
    for (o, v) in out.iter_mut().zip(lanes) {
        *o = v.0[k];
    }
}

/// Every lane of `lanes` into its own slice of `out`, in one pass over the lanes.
fn take_all_into(lanes: &[F64x4], out: [&mut [f64]; LANES]) {
    let [a, b, c, d] = out;
    for ((((v, a), b), c), d) in lanes.iter().zip(a).zip(b).zip(c).zip(d) {
        [*a, *b, *c, *d] = v.0;
    }
}

/// The lanes of `values` in which some number is not finite.
#[allow(clippy::eq_op)] // v − v is the point: 0 for a finite v, NaN otherwise
fn not_finite_in(values: &[F64x4]) -> [bool; LANES] {
    // v − v is 0 for a finite v and NaN otherwise; a sum of them is 0 exactly when all are.
    // Four sums side by side, each of every fourth value, run in parallel (one sum waited for
    // each addition before the next), in four-wide instructions
    F64x4::wide(
        #[inline(always)]
        || {
            let mut sums = [F64x4::default(); 4];
            for chunk in values.chunks(4) {
                for (sum, &v) in sums.iter_mut().zip(chunk) {
                    *sum += v - v;
                }
            }
            let total = (sums[0] + sums[1]) + (sums[2] + sums[3]);
            std::array::from_fn(|k| total.0[k] != 0.0)
        },
    )
}

/// Lane `from` of `lanes` copied to lane `to`.
fn copy_lane(lanes: &mut [F64x4], from: usize, to: usize) {
    for v in lanes {
        v.0[to] = v.0[from];
    }
}

impl RunState<F64x4> {
    /// Four runs of one model side by side, as they are before x(0) is computed. The runs
    /// must have the same layout (they come from one model, with other initial states and
    /// seeds); what they share is taken from the first.
    pub fn from_lanes(runs: [&RunState; LANES]) -> Result<Self, LaneMismatch> {
        let first = runs[0];
        let sizes = |s: &RunState| {
            (
                s.x.len(),
                s.bodies.len(),
                s.state_message.len(),
                s.input_message.len(),
                s.agent_bus.len(),
                s.edge_bus.len(),
                s.offsets.len(),
            )
        };
        if let Some(k) = (1..LANES).find(|&k| sizes(runs[k]) != sizes(first)) {
            return Err(LaneMismatch(format!("run {k} has another layout than run 0")));
        }
        if runs.iter().any(|s| s.links.is_some()) {
            return Err(LaneMismatch("links that lose or delay packets draw each run's own packets".into()));
        }
        if runs.iter().any(|s| s.schedule.is_some() || s.edges.is_some()) {
            return Err(LaneMismatch("a state-dependent schedule gives each run its own graphs".into()));
        }
        let of = |f: fn(&RunState) -> &[f64]| interleave(runs.map(f));
        let bodies = (0..first.bodies.len()).map(|i| crate::by_lane::join_bodies(&runs.map(|s| s.bodies[i]))).collect();
        Ok(RunState {
            t: first.t,
            x: of(|s| &s.x),
            seed: first.seed,
            node_keys: (0..first.node_keys.len()).map(|i| runs.map(|s| s.node_keys[i])).collect(),
            bodies,
            state_message: of(|s| &s.state_message),
            input_message: of(|s| &s.input_message),
            delayed: of(|s| &s.delayed),
            snapshot: of(|s| &s.snapshot),
            agent_bus: of(|s| &s.agent_bus),
            edge_bus: of(|s| &s.edge_bus),
            offsets: first.offsets.clone(),
            active: first.active,
            graphs: Vec::new(),
            formed: 0,
            edges: None,
            schedule: None,
            links: None,
            cursor: first.cursor.clone(),
        })
    }

    /// Lane `k` written into `run` (a run state of the same model, which keeps its own seed
    /// and keys): what a recorder of run k reads.
    pub fn lane_into(&self, k: usize, run: &mut RunState) {
        run.t = self.t;
        take_into(&self.x, k, &mut run.x);
        for (body, lanes) in run.bodies.iter_mut().zip(&self.bodies) {
            *body = lanes.lane(k);
        }
        take_into(&self.state_message, k, &mut run.state_message);
        take_into(&self.input_message, k, &mut run.input_message);
        take_into(&self.delayed, k, &mut run.delayed);
        take_into(&self.snapshot, k, &mut run.snapshot);
        take_into(&self.agent_bus, k, &mut run.agent_bus);
        take_into(&self.edge_bus, k, &mut run.edge_bus);
        run.offsets.copy_from_slice(&self.offsets);
        run.active = self.active;
        run.cursor.clone_from(&self.cursor);
    }

    /// Every lane written into its run, as [`lane_into`](Self::lane_into) writes one, in one pass
    /// over the lanes' numbers (each four-wide number is read once, not once per lane).
    pub fn lanes_into(&self, runs: &mut [RunState; LANES]) {
        let [r0, r1, r2, r3] = runs;
        let mut all = [r0, r1, r2, r3];
        macro_rules! spread {
            ($field:ident) => {
                take_all_into(&self.$field, all.each_mut().map(|r| r.$field.as_mut_slice()))
            };
        }
        spread!(x);
        spread!(state_message);
        spread!(input_message);
        spread!(delayed);
        spread!(snapshot);
        spread!(agent_bus);
        spread!(edge_bus);
        for (i, lanes) in self.bodies.iter().enumerate() {
            for (k, run) in all.iter_mut().enumerate() {
                run.bodies[i] = lanes.lane(k);
            }
        }
        for run in all {
            run.t = self.t;
            run.offsets.copy_from_slice(&self.offsets);
            run.active = self.active;
            run.cursor.clone_from(&self.cursor);
        }
    }

    /// Lane `from`'s numbers copied into lane `to`: a lane whose run has ended goes on computing
    /// a live run's numbers, which are finite and take the kernels' common paths, and are not
    /// read.
    pub(crate) fn refill_lane(&mut self, from: usize, to: usize) {
        for v in [
            &mut self.x,
            &mut self.state_message,
            &mut self.input_message,
            &mut self.delayed,
            &mut self.snapshot,
            &mut self.agent_bus,
            &mut self.edge_bus,
        ] {
            copy_lane(v, from, to);
        }
        for body in &mut self.bodies {
            let mut lanes = [BodyState::default(); LANES];
            for (k, lane) in lanes.iter_mut().enumerate() {
                *lane = body.lane(if k == to { from } else { k });
            }
            *body = crate::by_lane::join_bodies(&lanes);
        }
        for keys in &mut self.node_keys {
            keys[to] = keys[from];
        }
    }

    /// The index of the first number of lane `k` of x that is not finite, if one is not.
    pub(crate) fn first_non_finite_in_lane(&self, k: usize) -> Option<usize> {
        self.x.iter().position(|v| !v.0[k].is_finite())
    }

    /// The lanes in which some number of x is not finite.
    pub(crate) fn lanes_not_finite(&self) -> [bool; LANES] {
        not_finite_in(&self.x)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn numbers(n: usize) -> Vec<F64x4> {
        (0..n).map(|i| F64x4::new(std::array::from_fn(|k| (i * LANES + k) as f64 * 0.25 - 3.0))).collect()
    }

    #[test]
    fn every_lane_taken_in_one_pass_is_each_lane_taken_alone() {
        let lanes = numbers(11);
        let mut all = [[0.0; 11]; LANES];
        let [a, b, c, d] = &mut all;
        take_all_into(&lanes, [&mut a[..], &mut b[..], &mut c[..], &mut d[..]]);
        for (k, got) in all.iter().enumerate() {
            let mut one = [0.0; 11];
            take_into(&lanes, k, &mut one);
            assert_eq!(got.map(f64::to_bits), one.map(f64::to_bits), "lane {k}");
        }
    }

    #[test]
    fn a_number_not_finite_flags_its_lane_alone_wherever_it_is() {
        // every position of a length that leaves a partial chunk, every lane, each kind of
        // number that is not finite (an infinity alone sums to NaN through v − v)
        for n in [1, 4, 7, 13] {
            assert_eq!(not_finite_in(&numbers(n)), [false; LANES], "all finite, {n} numbers");
            for i in 0..n {
                for k in 0..LANES {
                    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
                        let mut x = numbers(n);
                        x[i].0[k] = bad;
                        let flags = not_finite_in(&x);
                        assert_eq!(flags, std::array::from_fn(|j| j == k), "{bad} at number {i}, lane {k} of {n}");
                    }
                }
            }
        }
        // large finite numbers do not overflow the sums
        assert_eq!(not_finite_in(&[F64x4::splat(f64::MAX); 9]), [false; LANES]);
    }
}
