//! Range-limited communication: an edge exists while its agents are close enough.
//!
//! The pairs within range are found through a uniform grid of cells as wide as the disconnect
//! range: each agent is compared with the agents of its own and the 26 neighbouring cells only,
//! so an update costs O(N log N) (a sort of the agents by cell) plus the pairs in range.
//!
//! Most steps need no update at all. Each update also finds its *slack* S: how much the
//! distance of some pair must change before the graph can change (a heard pair reaching the
//! disconnect range, an unheard one the connect range; the pairs of non-adjacent cells are at
//! least a cell, the disconnect range, apart). A pair's distance changes by at most
//! |Δp_i − c| + |Δp_j − c| for the displacements Δp since the update and any common shift c, so
//! while 2 max_i |Δp_i − c̄| < S (c̄ the mean displacement, an O(N) test) the graph is the one
//! the update gave, and the grid is not rebuilt: the graphs are exactly those of a full update
//! after every step.

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use cohort::cell_grid::CellGrid;
use cohort::graph::CommGraph;
use cohort::prelude::*;
use cohort::schedule::{Outline, ScheduleRun};

/// Agent i receives from agent j while they are within range: the edge appears when
/// |ξ_i − ξ_j| < `connect_range` and disappears when |ξ_i − ξ_j| > `disconnect_range`
/// (hysteresis, so that it does not flicker). No edge enters a leader. Checked after every
/// step; whether each graph has a spanning tree from the leaders is reported per interval in
/// the summary. With `max_neighbors: k`, each agent listens to at most k agents in range (those
/// it heard already first, then the nearest), and the network lays out k edge slots per agent;
/// without it every ordered pair may become an edge, with an observer each, which limits the
/// network to 300 agents.
#[derive(Clone, Debug, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RangeLimitedSpec {
    /// The range under which an edge appears, m.
    pub connect_range: f64,
    /// The range over which it disappears (at least `connect_range`), m.
    pub disconnect_range: f64,
    /// The most agents one agent receives from at a time (any number of agents then).
    #[serde(default)]
    pub max_neighbors: Option<usize>,
    /// Whom an agent may hear: `Any` agent in range (the default), or only the agents in range
    /// that come `Earlier` in the spec's agent order, which makes every graph acyclic.
    #[serde(default)]
    pub hear: Hear,
}

/// Whom a range-limited agent may hear.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
pub enum Hear {
    /// Any agent in range.
    #[default]
    Any,
    /// Only the agents in range that come before it in the spec's agent order (j < i): a
    /// hierarchy in which information flows down the order, so that no graph has a cycle.
    ///
    /// Cycles matter to the consensus laws that feed a neighbour's acceleration forward (the
    /// Slotine–Li laws (40), (44)): around a cycle the accelerations are taken one step late
    /// (the network's rule for algebraic loops), and each vehicle realises its demand through
    /// its attitude dynamics, with a lag. Around the many cycles of a large grid that loop can
    /// run away (`specs/swarm_10k.ron` without `Earlier` does, docs/performance.md, target 6);
    /// on acyclic graphs it does not exist.
    Earlier,
}

impl Hear {
    /// Whether agent `receiver` may hear agent `sender` (when in range).
    fn allows(self, sender: usize, receiver: usize) -> bool {
        sender != receiver && (self == Hear::Any || sender < receiver)
    }
}

/// The most agents a range-limited network without `max_neighbors` may have (its observers
/// are laid out for every ordered pair).
pub const MAX_AGENTS: usize = 300;

/// The built schedule.
pub struct RangeLimited {
    rule: Rule,
    /// The graph at t = 0, before the first update (no edge).
    start: Vec<CommGraph>,
}

/// Who hears whom, and when.
#[derive(Clone)]
struct Rule {
    connect: f64,
    disconnect: f64,
    max_neighbors: Option<usize>,
    hear: Hear,
    is_leader: Vec<bool>,
}

/// What one run of the schedule keeps: who hears whom now, and what lets it skip the updates
/// that cannot change the graph.
#[derive(Clone)]
pub struct RangeLimitedRun {
    rule: Rule,
    /// The agents each agent receives from now, by increasing index.
    linked: Vec<Vec<u32>>,
    initialised: bool,
    grid: CellGrid,
    candidates: Vec<(bool, f64, u32)>,
    next: Vec<u32>,
    /// The positions at the last full update.
    anchor: Vec<Vector3<f64>>,
    /// That update's slack S, m (see the module's documentation).
    slack: f64,
    /// How many full updates ran.
    full_updates: usize,
}

#[cohort::plugin("RangeLimited", contract = &[])]
impl ScheduleSpec for RangeLimitedSpec {
    fn build(&self, outline: &Outline<'_>) -> Result<Box<dyn GraphSchedule>, BuildError> {
        Ok(Box::new(self.schedule(outline)?))
    }
}

impl RangeLimitedSpec {
    /// The schedule, checked.
    fn schedule(&self, outline: &Outline<'_>) -> Result<RangeLimited, BuildError> {
        ensure_positive("connect_range", self.connect_range)?;
        if !(self.disconnect_range.is_finite() && self.disconnect_range >= self.connect_range) {
            return Err(BuildError::field(
                "disconnect_range",
                format!("must be at least connect_range = {}, got {}", self.connect_range, self.disconnect_range),
            ));
        }
        let n = outline.agents.len();
        match self.max_neighbors {
            Some(0) => return Err(BuildError::field("max_neighbors", "must be at least 1")),
            Some(k) if k > 64 => {
                return Err(BuildError::field("max_neighbors", format!("is {k}; at most 64 edge slots per agent")));
            }
            None if n > MAX_AGENTS => {
                return Err(BuildError::field(
                    "max_neighbors",
                    format!(
                        "must be given for more than {MAX_AGENTS} agents (this network has {n}): without it every ordered pair is a possible edge with an observer of its own; `max_neighbors: 8` keeps the 8 nearest agents in range"
                    ),
                ));
            }
            _ => {}
        }
        let mut is_leader = vec![false; n];
        for &l in outline.leaders {
            is_leader[l] = true;
        }
        let rule = Rule {
            connect: self.connect_range,
            disconnect: self.disconnect_range,
            max_neighbors: self.max_neighbors,
            hear: self.hear,
            is_leader,
        };
        // the run's graphs are named `in range #1`, `#2`, ... in the order it forms them
        Ok(RangeLimited { rule, start: vec![CommGraph::empty("in range #0 (before the first update)", n)] })
    }
}

impl GraphSchedule for RangeLimited {
    fn graphs(&self) -> &[CommGraph] {
        &self.start
    }

    fn graph_at(&self, _t: f64) -> usize {
        0
    }

    fn next_switch(&self, _t: f64) -> Option<f64> {
        None
    }

    fn possible_edges(&self) -> Option<Vec<(usize, usize)>> {
        let rule = &self.rule;
        if rule.max_neighbors.is_some() {
            return None;
        }
        let n = rule.is_leader.len();
        let hear = rule.hear;
        Some(
            (0..n)
                .filter(|&i| !rule.is_leader[i])
                .flat_map(|i| (0..n).filter(move |&j| hear.allows(j, i)).map(move |j| (j, i)))
                .collect(),
        )
    }

    fn edge_slots(&self, agent: usize) -> usize {
        if self.rule.is_leader[agent] { 0 } else { self.rule.max_neighbors.unwrap_or(0) }
    }

    fn start_run(&self) -> Option<Box<dyn ScheduleRun>> {
        Some(Box::new(self.fresh_run()))
    }
}

impl RangeLimited {
    /// What a run starts from: nobody hears anybody yet.
    fn fresh_run(&self) -> RangeLimitedRun {
        let n = self.rule.is_leader.len();
        RangeLimitedRun {
            rule: self.rule.clone(),
            linked: vec![Vec::new(); n],
            initialised: false,
            grid: CellGrid::default(),
            candidates: Vec::new(),
            next: Vec::new(),
            anchor: Vec::new(),
            slack: 0.0,
            full_updates: 0,
        }
    }
}

impl ScheduleRun for RangeLimitedRun {
    fn clone_run(&self) -> Box<dyn ScheduleRun> {
        Box::new(self.clone())
    }

    fn update(&mut self, _t: f64, bodies: &[BodyState]) -> Option<CommGraph> {
        let rule = &self.rule;
        let n = rule.is_leader.len();
        if self.initialised && self.unchanged_since_update(&bodies[..n]) {
            return None;
        }
        let mut changed = !self.initialised;
        self.initialised = true;
        self.full_updates += 1;
        self.grid.fill(bodies[..n].iter().map(|b| b.position), rule.disconnect);
        let (connect, disconnect) = (rule.connect, rule.disconnect);
        let hear = rule.hear;
        // pairs in non-adjacent cells are at least a cell (the disconnect range) apart
        let mut slack = disconnect - connect;
        for i in (0..n).filter(|&i| !rule.is_leader[i]) {
            let p = bodies[i].position;
            self.candidates.clear();
            let linked = &self.linked[i];
            let candidates = &mut self.candidates;
            self.grid.near(&p, |j| {
                if !hear.allows(j as usize, i) {
                    return;
                }
                let d = (bodies[j as usize].position - p).norm();
                let was = linked.binary_search(&j).is_ok();
                if (was && d <= disconnect) || d < connect {
                    candidates.push((!was, d, j));
                } else {
                    slack = slack.min(d - connect); // unheard, d ≥ connect
                }
            });
            if let Some(k) = rule.max_neighbors
                && self.candidates.len() > k
            {
                // the agents heard already first, then the nearest; those left out are in
                // range, and can only be heard once a slot frees, which the slack of the heard
                // ones covers
                self.candidates.sort_unstable_by(|a, b| a.0.cmp(&b.0).then(a.1.total_cmp(&b.1)).then(a.2.cmp(&b.2)));
                self.candidates.truncate(k);
            }
            for c in &self.candidates {
                slack = slack.min(disconnect - c.1); // heard, d ≤ disconnect
            }
            self.next.clear();
            self.next.extend(self.candidates.iter().map(|c| c.2));
            self.next.sort_unstable();
            if self.next != self.linked[i] {
                changed = true;
                self.linked[i].clone_from(&self.next);
            }
        }
        self.slack = slack;
        self.anchor.clear();
        self.anchor.extend(bodies[..n].iter().map(|b| b.position));
        if !changed {
            return None;
        }
        let mut g = CommGraph::empty("in range", n);
        for (i, senders) in self.linked.iter().enumerate() {
            for &j in senders {
                g.add_edge(j as usize, i, 1.0);
            }
        }
        Some(g)
    }
}

impl RangeLimitedRun {
    /// Whether no pair can have crossed a range since the last full update: 2 max_i |Δp_i − c̄|
    /// < S, with a margin for rounding.
    fn unchanged_since_update(&self, bodies: &[BodyState]) -> bool {
        if self.slack <= 0.0 {
            return false;
        }
        let n = bodies.len() as f64;
        let mean = bodies.iter().zip(&self.anchor).fold(Vector3::zeros(), |m, (b, a)| m + (b.position - a)) / n;
        let farthest = bodies
            .iter()
            .zip(&self.anchor)
            .fold(0.0f64, |m, (b, a)| m.max((b.position - a - mean).norm_squared()))
            .sqrt();
        2.0 * farthest < self.slack * (1.0 - 1e-9) - 1e-12
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn at(x: f64) -> BodyState {
        BodyState { position: Vector3::new(x, 0.0, 0.0), ..Default::default() }
    }

    #[test]
    fn edges_follow_the_range_with_hysteresis() {
        let agents = vec!["l".to_string(), "f".to_string()];
        let outline = Outline { agents: &agents, leaders: &[0], duration: 1.0, seed: Default::default() };
        let s = RangeLimitedSpec { connect_range: 2.0, disconnect_range: 3.0, max_neighbors: None, hear: Hear::Any }
            .build(&outline)
            .unwrap();
        assert_eq!(s.possible_edges(), Some(vec![(0, 1)]), "no edge into the leader");
        let mut s = s.start_run().unwrap();
        let edges = |g: Option<CommGraph>| g.map(|g| g.edges().len());
        assert_eq!(edges(s.update(0.0, &[at(0.0), at(2.5)])), Some(0), "the first update gives the graph");
        assert_eq!(edges(s.update(0.1, &[at(0.0), at(1.9)])), Some(1), "connects under 2 m");
        assert_eq!(edges(s.update(0.2, &[at(0.0), at(2.9)])), None, "stays between 2 and 3 m");
        assert_eq!(edges(s.update(0.3, &[at(0.0), at(3.1)])), Some(0), "disconnects over 3 m");
        assert_eq!(edges(s.update(0.4, &[at(0.0), at(2.5)])), None, "and stays so between 2 and 3 m");
    }

    /// With `hear: Earlier` an agent hears only agents before it in the order: on a line of
    /// five agents 1 m apart, each follower hears its predecessor, and no graph has a cycle.
    #[test]
    fn earlier_agents_only_make_acyclic_graphs() {
        let agents: Vec<String> = (0..5).map(|k| format!("a{k}")).collect();
        let outline = Outline { agents: &agents, leaders: &[0], duration: 1.0, seed: Default::default() };
        let line: Vec<BodyState> = (0..5).map(|k| at(k as f64)).collect();
        let graph = |hear: Hear, max_neighbors: Option<usize>| {
            let spec = RangeLimitedSpec { connect_range: 1.5, disconnect_range: 2.0, max_neighbors, hear };
            let s = spec.build(&outline).unwrap();
            (s.start_run().unwrap().update(0.0, &line).unwrap().edges().to_vec(), s.possible_edges())
        };
        let (any, _) = graph(Hear::Any, Some(2));
        assert_eq!(
            any,
            vec![(0, 1, 1.0), (2, 1, 1.0), (1, 2, 1.0), (3, 2, 1.0), (2, 3, 1.0), (4, 3, 1.0), (3, 4, 1.0)]
        );
        let (earlier, _) = graph(Hear::Earlier, Some(2));
        assert_eq!(earlier, vec![(0, 1, 1.0), (1, 2, 1.0), (2, 3, 1.0), (3, 4, 1.0)]);
        let (_, possible) = graph(Hear::Earlier, None);
        let possible = possible.unwrap();
        assert_eq!(possible.len(), 4 + 3 + 2 + 1, "the pairs j < i into the followers");
        assert!(possible.iter().all(|&(j, i)| j < i));
    }

    /// The graph from the grid equals the graph from comparing every pair.
    #[test]
    fn the_grid_finds_exactly_the_pairs_in_range() {
        let n = 400;
        let agents: Vec<String> = (0..n).map(|k| format!("a{k}")).collect();
        let outline = Outline { agents: &agents, leaders: &[0], duration: 1.0, seed: Default::default() };
        // a pseudo-random cloud 40 m wide, negative coordinates included
        let bodies: Vec<BodyState> = (0..n)
            .map(|k| {
                let h = |m: u64| (((k as u64 + 1) * m) % 1000) as f64 / 25.0 - 20.0;
                BodyState { position: Vector3::new(h(7919), h(104_729), h(1_299_709) / 4.0), ..Default::default() }
            })
            .collect();
        let s =
            RangeLimitedSpec { connect_range: 3.0, disconnect_range: 3.0, max_neighbors: Some(64), hear: Hear::Any }
                .build(&outline)
                .unwrap();
        let g = s.start_run().unwrap().update(0.0, &bodies).unwrap();
        let mut expected = Vec::new();
        for i in 1..n {
            for j in 0..n {
                if i != j && (bodies[i].position - bodies[j].position).norm() < 3.0 {
                    expected.push((j, i, 1.0));
                }
            }
        }
        expected.sort_by_key(|&(j, i, _)| (i, j));
        assert!(expected.len() > 500, "{} pairs in range", expected.len());
        assert_eq!(g.edges(), expected);
    }

    #[test]
    fn at_most_max_neighbors_are_heard_the_nearest_first() {
        let agents: Vec<String> = (0..5).map(|k| format!("a{k}")).collect();
        let outline = Outline { agents: &agents, leaders: &[0], duration: 1.0, seed: Default::default() };
        let s =
            RangeLimitedSpec { connect_range: 10.0, disconnect_range: 12.0, max_neighbors: Some(2), hear: Hear::Any }
                .build(&outline)
                .unwrap();
        assert_eq!((s.edge_slots(0), s.edge_slots(4)), (0, 2), "none for the leader");
        assert!(s.possible_edges().is_none());
        let mut s = s.start_run().unwrap();
        // a4 at 0 hears the two nearest of a0..a3 (at 1, 2, 3, 4 m): a0 and a1
        let bodies = [at(1.0), at(2.0), at(3.0), at(4.0), at(0.0)];
        let g = s.update(0.0, &bodies).unwrap();
        assert_eq!(g.in_neighbors(4), vec![(0, 1.0), (1, 1.0)]);
        // a1 moves to 5 m: still in range, so a4 keeps hearing it rather than the nearer a2
        let bodies = [at(1.0), at(5.0), at(3.0), at(4.0), at(0.0)];
        let g = s.update(0.1, &bodies).map(|g| g.in_neighbors(4));
        assert!(g.is_none() || g == Some(vec![(0, 1.0), (1, 1.0)]), "{g:?}");
    }

    /// A lattice of agents drifting and wobbling while its last row drifts away: the graphs with
    /// skipped updates are those of a full update after every step.
    #[test]
    fn skipped_updates_give_the_graphs_of_full_ones() {
        let (columns, rows) = (15, 20);
        let n = columns * rows;
        let agents: Vec<String> = (0..n).map(|k| format!("a{k}")).collect();
        let outline = Outline { agents: &agents, leaders: &[0], duration: 1.0, seed: Default::default() };
        let spec =
            RangeLimitedSpec { connect_range: 2.0, disconnect_range: 2.4, max_neighbors: Some(3), hear: Hear::Any };
        let mut skipping = spec.schedule(&outline).unwrap().fresh_run();
        let mut full = spec.schedule(&outline).unwrap().fresh_run();
        let start = |k: usize| Vector3::new(1.5 * (k % columns) as f64, -1.5 * (k / columns) as f64, 0.0);
        let position = |k: usize, t: f64| {
            let wobble = 0.05 * (3.0 * t + k as f64).sin();
            let away = if k / columns == rows - 1 { 0.4 * t } else { 0.0 };
            start(k) + Vector3::new(t + wobble, 0.5 * t - away, wobble)
        };
        let mut changes = 0;
        let steps = 400;
        for step in 0..steps {
            let t = step as f64 * 0.01;
            let bodies: Vec<BodyState> =
                (0..n).map(|k| BodyState { position: position(k, t), ..Default::default() }).collect();
            let quiet = skipping.update(t, &bodies);
            full.slack = 0.0; // never skips
            let reference = full.update(t, &bodies);
            assert_eq!(quiet.as_ref().map(|g| g.edges()), reference.as_ref().map(|g| g.edges()), "step {step}");
            changes += usize::from(reference.is_some());
        }
        assert_eq!(full.full_updates, steps);
        assert!(changes >= 2, "the graph changed {changes} times");
        assert!(skipping.full_updates < steps / 2, "{} full updates in {steps} steps", skipping.full_updates);
    }

    #[test]
    fn many_agents_need_a_neighbour_limit() {
        let agents: Vec<String> = (0..301).map(|k| format!("a{k}")).collect();
        let outline = Outline { agents: &agents, leaders: &[0], duration: 1.0, seed: Default::default() };
        let err = RangeLimitedSpec { connect_range: 1.0, disconnect_range: 1.0, max_neighbors: None, hear: Hear::Any }
            .build(&outline)
            .err()
            .unwrap();
        assert!(err.to_string().contains("max_neighbors"), "{err}");
    }
}
