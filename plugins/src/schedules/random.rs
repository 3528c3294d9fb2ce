//! Random switching among random graphs that each contain a directed spanning tree.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use cohort::graph::CommGraph;
use cohort::prelude::*;
use cohort::schedule::Outline;

use super::SwitchingSequence;

/// Draws `graphs` random directed graphs, each a random spanning tree rooted at the leaders
/// (agent 0 without leaders) plus every other edge with probability `extra_edges`, and switches
/// among them at random times (dwell times uniform in [min_dwell, max_dwell]), each time to
/// another graph drawn uniformly; the same `seed` gives the same schedule. No edge enters a
/// leader.
#[derive(Clone, Debug, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RandomSwitchingSpec {
    /// The seed of the random draws (default: derived from the run's seed, so that each run of
    /// a sweep draws its own schedule).
    #[serde(default)]
    pub seed: Option<u64>,
    /// How many distinct graphs to draw.
    pub graphs: usize,
    /// The shortest time a graph stays active, s.
    pub min_dwell: f64,
    /// The longest time a graph stays active, s.
    pub max_dwell: f64,
    /// The probability of each edge beyond the spanning tree, 0 to 1.
    #[serde(default)]
    pub extra_edges: f64,
}

/// The most graphs a random schedule draws (each is kept for the whole run).
pub const MAX_GRAPHS: usize = 10_000;
/// The most agents over all of a random schedule's graphs (graphs times agents): about 300
/// bytes each, so at most a few gigabytes.
pub const MAX_GRAPH_NODES: usize = 10_000_000;

#[cohort::plugin("RandomSwitching", contract = &[])]
impl ScheduleSpec for RandomSwitchingSpec {
    fn build(&self, outline: &Outline<'_>) -> Result<Box<dyn GraphSchedule>, BuildError> {
        let n = outline.agents.len();
        if self.graphs == 0 || self.graphs > MAX_GRAPHS || self.graphs.saturating_mul(n) > MAX_GRAPH_NODES {
            return Err(BuildError::field(
                "graphs",
                format!(
                    "must be 1 to {} for {n} agents (at most {MAX_GRAPHS} graphs and {MAX_GRAPH_NODES:.0e} agents over all graphs), got {}",
                    MAX_GRAPHS.min(MAX_GRAPH_NODES / n.max(1)),
                    self.graphs
                ),
            ));
        }
        ensure_positive("min_dwell", self.min_dwell)?;
        if !(self.max_dwell.is_finite() && self.max_dwell >= self.min_dwell) {
            return Err(BuildError::field(
                "max_dwell",
                format!("must be at least min_dwell = {}, got {}", self.min_dwell, self.max_dwell),
            ));
        }
        if !(0.0..=1.0).contains(&self.extra_edges) {
            return Err(BuildError::field(
                "extra_edges",
                format!("is a probability, 0 to 1, got {}", self.extra_edges),
            ));
        }
        let roots: Vec<usize> = if outline.leaders.is_empty() { vec![0] } else { outline.leaders.to_vec() };
        if (outline.duration / self.min_dwell) > 1e7 {
            return Err(BuildError::field("min_dwell", "gives more than 1e7 switches over the run"));
        }
        let mut is_root = vec![false; n];
        for &r in &roots {
            is_root[r] = true;
        }
        let mut rng = match self.seed {
            Some(seed) => ChaCha8Rng::seed_from_u64(seed),
            None => outline.seed.stream("schedule", 0),
        };
        let mut graphs = Vec::with_capacity(self.graphs);
        let mut parent = vec![usize::MAX; n];
        for k in 0..self.graphs {
            let mut g = CommGraph::empty(format!("R{}", k + 1), n);
            // a random tree: every other agent, in a random order, receives from one agent
            // already reached (a random recursive tree, about e ln N deep)
            let mut reached = roots.clone();
            let mut others: Vec<usize> = (0..n).filter(|&i| !is_root[i]).collect();
            for i in (1..others.len()).rev() {
                others.swap(i, rng.random_range(0..=i));
            }
            for &i in &others {
                let p = reached[rng.random_range(0..reached.len())];
                g.add_edge(p, i, 1.0);
                parent[i] = p;
                reached.push(i);
            }
            // every other edge into a follower with probability p: the gaps between chosen
            // senders are geometric, so this costs the edges it draws, not N²
            if self.extra_edges > 0.0 {
                for &i in &others {
                    let mut j = geometric_gap(&mut rng, self.extra_edges);
                    while j < n {
                        if j != i && j != parent[i] {
                            g.add_edge(j, i, 1.0);
                        }
                        j = j.saturating_add(1 + geometric_gap(&mut rng, self.extra_edges));
                    }
                }
            }
            graphs.push(g);
        }
        let (mut times, mut index) = (vec![0.0], vec![rng.random_range(0..self.graphs)]);
        while *times.last().expect("one entry") < outline.duration {
            let dwell = self.min_dwell + (self.max_dwell - self.min_dwell) * rng.random::<f64>();
            times.push(times.last().expect("one entry") + dwell);
            // another graph than the current one: a switch always changes the graph
            let last = *index.last().expect("one entry");
            let next = if self.graphs > 1 { rng.random_range(0..self.graphs - 1) } else { 0 };
            index.push(if self.graphs > 1 && next >= last { next + 1 } else { next });
        }
        Ok(Box::new(SwitchingSequence::new(graphs, times, index)))
    }
}

/// The number of failures before the first success of Bernoulli(p) trials: ⌊ln U / ln(1 − p)⌋.
fn geometric_gap(rng: &mut ChaCha8Rng, p: f64) -> usize {
    if p >= 1.0 {
        return 0;
    }
    let u: f64 = 1.0 - rng.random::<f64>(); // in (0, 1]
    let gap = (u.ln() / (1.0 - p).ln()).floor();
    if gap < usize::MAX as f64 { gap as usize } else { usize::MAX }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_graph_is_spanned_from_the_leader_and_the_seed_fixes_the_schedule() {
        let agents: Vec<String> = (0..12).map(|k| format!("a{k}")).collect();
        let outline = Outline { agents: &agents, leaders: &[0], duration: 30.0, seed: Default::default() };
        let spec = RandomSwitchingSpec { seed: Some(7), graphs: 6, min_dwell: 0.5, max_dwell: 2.0, extra_edges: 0.2 };
        let a = spec.build(&outline).unwrap();
        for g in a.graphs() {
            assert!(g.unreachable_from(&[0]).is_empty(), "{}", g.name());
            assert!(g.in_neighbors(0).is_empty(), "no edge enters the leader");
        }
        let switches = a.switches_until(30.0);
        assert!(switches.windows(2).all(|w| (0.5..=2.0 + 1e-12).contains(&(w[1] - w[0]))));
        for &t in &switches {
            assert_ne!(a.graph_at(t - 1e-9), a.graph_at(t), "a switch at {t} changes the graph");
        }
        let b = spec.build(&outline).unwrap();
        assert_eq!(switches, b.switches_until(30.0));
        assert_eq!(a.graphs()[3].edges(), b.graphs()[3].edges());
        let c = RandomSwitchingSpec { seed: Some(8), ..spec.clone() }.build(&outline).unwrap();
        assert_ne!(switches, c.switches_until(30.0));
    }

    #[test]
    fn extra_edges_appear_with_their_probability_and_large_networks_build_fast() {
        // 2000 agents, p = 0.01: each follower has 1 tree edge and Binomial(1998, 0.01) extra
        // ones, mean 19.98 and standard deviation 4.45; over 1999 followers the mean of the
        // extra in-degree has a standard error of 0.0995, so it lies within 0.4 of 19.98 with
        // probability 1 − 6e-5
        let agents: Vec<String> = (0..2000).map(|k| format!("a{k}")).collect();
        let outline = Outline { agents: &agents, leaders: &[0], duration: 1.0, seed: Default::default() };
        let spec = RandomSwitchingSpec { seed: Some(3), graphs: 1, min_dwell: 0.5, max_dwell: 0.5, extra_edges: 0.01 };
        let s = spec.build(&outline).unwrap();
        let g = &s.graphs()[0];
        assert!(g.unreachable_from(&[0]).is_empty());
        let extra = (g.edges().len() - 1999) as f64 / 1999.0;
        assert!((extra - 19.98).abs() < 0.4, "mean extra in-degree {extra}");
        // 10^5 agents without extra edges: the tree alone, in linear time
        let agents: Vec<String> = (0..100_000).map(|k| format!("a{k}")).collect();
        let outline = Outline { agents: &agents, leaders: &[0], duration: 10.0, seed: Default::default() };
        let spec = RandomSwitchingSpec { seed: Some(3), graphs: 2, min_dwell: 5.0, max_dwell: 5.0, extra_edges: 0.0 };
        let s = spec.build(&outline).unwrap();
        assert!(s.graphs().iter().all(|g| g.edges().len() == 99_999 && g.unreachable_from(&[0]).is_empty()));
    }
}
