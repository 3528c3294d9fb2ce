//! Separation: the smallest distance between two agents over a run's samples, the pair and
//! when, and whether it fell below the report's `safety_radius`.
//!
//! At each sample the closest pair of agents is found exactly. Up to [`BRUTE_FORCE_AGENTS`]
//! agents every pair is compared (n(n − 1)/2 distances). Above, a uniform grid of cells of side
//! h is filled (the agents sorted by cell, in place) and each agent is compared with those of
//! its own and the 26 neighbouring cells only: a pair closer than h lies in neighbouring cells,
//! so a closest pair found at a distance d ≤ h is the closest of all; otherwise h grows and the
//! search is repeated. h starts from the previous sample's closest distance (1.5 d), for which a
//! cell holds a bounded number of agents (they are at least about d apart), so a sample costs
//! O(N log N) for 10 000 agents as for 100. Nothing is allocated after [`SeparationTally::start`].
//! Between samples the distance is not looked at: the minimum is the minimum over the samples.

use nalgebra::Vector3;
use serde::Serialize;

use crate::cell_grid::CellGrid;
use crate::run::RunView;

/// Up to this many agents every pair is compared; above, a cell grid finds the closest pair.
pub const BRUTE_FORCE_AGENTS: usize = 64;

/// The closest approach of two agents over a run.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct SeparationSummary {
    /// The smallest distance |ξ_i − ξ_j| between two agents over the samples, m.
    pub min_distance: f64,
    /// The (first) sample time at which it occurred, s.
    pub t: f64,
    /// The two agents, in the spec's order.
    pub agents: [String; 2],
    /// The report's `safety_radius`, m, when it sets one.
    pub safety_radius: Option<f64>,
    /// Whether `min_distance` is below `safety_radius`.
    pub below_safety_radius: bool,
    /// The first sample time at which two agents were closer than `safety_radius`, s.
    pub first_below: Option<f64>,
    /// In how many samples two agents were closer than `safety_radius`.
    pub samples_below: u64,
}

/// The closest pair of a set of points: (distance, i, j) with i < j, or `None` for fewer than
/// two points. `grid` is scratch space (kept between calls, so that nothing is allocated once
/// it holds as many entries as points), `cell` the grid's starting cell side (0 for a guess),
/// updated for the next call.
pub fn closest_pair(points: &[Vector3<f64>], grid: &mut CellGrid, cell: &mut f64) -> Option<(f64, usize, usize)> {
    let n = points.len();
    if n < 2 {
        return None;
    }
    if n <= BRUTE_FORCE_AGENTS {
        return brute_force(points);
    }
    let mut h = *cell;
    if !(h.is_finite() && h > 0.0) {
        h = spread(points) / (n as f64).cbrt();
    }
    if !(h.is_finite() && h > 0.0) {
        h = 1.0;
    }
    // h grows fourfold per round: 64 rounds reach any finite spread from 1e-300
    for _ in 0..64 {
        let best = grid_search(points, grid, h);
        if let Some((d, _, _)) = best
            && d <= h
        {
            *cell = (1.5 * d).max(h * 1e-6).max(f64::MIN_POSITIVE);
            return best;
        }
        h = match best {
            Some((d, _, _)) if d.is_finite() => d.max(4.0 * h),
            _ => 4.0 * h,
        };
    }
    brute_force(points)
}

/// Every pair compared.
fn brute_force(points: &[Vector3<f64>]) -> Option<(f64, usize, usize)> {
    let mut best: Option<(f64, usize, usize)> = None;
    for i in 0..points.len() {
        for j in i + 1..points.len() {
            let d2 = (points[j] - points[i]).norm_squared();
            if best.is_none_or(|b| d2 < b.0) {
                best = Some((d2, i, j));
            }
        }
    }
    best.map(|(d2, i, j)| (d2.sqrt(), i, j))
}

/// The largest extent of the points' bounding box.
fn spread(points: &[Vector3<f64>]) -> f64 {
    let (mut lo, mut hi) = (points[0], points[0]);
    for p in points {
        lo = lo.inf(p);
        hi = hi.sup(p);
    }
    (hi - lo).max()
}

/// The closest pair among the pairs in neighbouring cells of side h.
fn grid_search(points: &[Vector3<f64>], grid: &mut CellGrid, h: f64) -> Option<(f64, usize, usize)> {
    grid.fill(points.iter().copied(), h);
    let mut best: Option<(f64, usize, usize)> = None;
    for (i, p) in points.iter().enumerate() {
        grid.near(p, |j| {
            let j = j as usize;
            if j <= i {
                return;
            }
            let d2 = (points[j] - p).norm_squared();
            if best.is_none_or(|b| d2 < b.0 || (d2 == b.0 && (i, j) < (b.1, b.2))) {
                best = Some((d2, i, j));
            }
        });
    }
    best.map(|(d2, i, j)| (d2.sqrt(), i, j))
}

/// Accumulates the separation over the samples.
#[derive(Debug, Default)]
pub(super) struct SeparationTally {
    safety_radius: Option<f64>,
    points: Vec<Vector3<f64>>,
    grid: CellGrid,
    cell: f64,
    /// (distance, t, i, j) of the closest approach so far.
    best: Option<(f64, f64, usize, usize)>,
    first_below: Option<f64>,
    samples_below: u64,
}

impl SeparationTally {
    /// A tally for the run's agents, its buffers allocated.
    pub fn start(net: &RunView<'_>, safety_radius: Option<f64>) -> SeparationTally {
        let n = net.agent_count();
        SeparationTally {
            safety_radius,
            points: Vec::with_capacity(n),
            grid: CellGrid::with_capacity(n),
            ..Default::default()
        }
    }

    pub fn sample(&mut self, t: f64, net: &RunView<'_>) {
        self.points.clear();
        self.points.extend((0..net.agent_count()).map(|i| net.body(i).position));
        let Some((d, i, j)) = closest_pair(&self.points, &mut self.grid, &mut self.cell) else { return };
        if self.best.is_none_or(|b| d < b.0) {
            self.best = Some((d, t, i, j));
        }
        if self.safety_radius.is_some_and(|r| d < r) {
            self.first_below.get_or_insert(t);
            self.samples_below += 1;
        }
    }

    pub fn finish(&self, net: &RunView<'_>) -> Option<SeparationSummary> {
        let (d, t, i, j) = self.best?;
        let names = net.agent_names();
        Some(SeparationSummary {
            min_distance: d,
            t,
            agents: [names[i].clone(), names[j].clone()],
            safety_radius: self.safety_radius,
            below_safety_radius: self.safety_radius.is_some_and(|r| d < r),
            first_below: self.first_below,
            samples_below: self.samples_below,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A pseudo-random cloud (a fixed linear congruential sequence), some points in clusters.
    fn cloud(n: usize, seed: u64, width: f64) -> Vec<Vector3<f64>> {
        let mut s = seed;
        let mut next = || {
            s = s.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1_442_695_040_888_963_407);
            (s >> 11) as f64 / (1u64 << 53) as f64
        };
        (0..n).map(|_| Vector3::new(width * (next() - 0.5), width * (next() - 0.5), 0.1 * width * next())).collect()
    }

    /// The grid finds exactly the pair that comparing every pair finds, whatever its starting
    /// cell (much too small, much too large, a guess), and again with the cell it leaves.
    #[test]
    fn the_grid_finds_the_closest_pair_of_all() {
        for (n, seed, width) in [(65, 1, 10.0), (300, 2, 100.0), (2000, 3, 50.0), (500, 4, 1e-3)] {
            let points = cloud(n, seed, width);
            let exact = brute_force(&points).unwrap();
            for start in [0.0, 1e-9, 1e9, width / 7.0] {
                let (mut grid, mut cell) = (CellGrid::default(), start);
                assert_eq!(closest_pair(&points, &mut grid, &mut cell), Some(exact), "n = {n}, h0 = {start}");
                assert_eq!(closest_pair(&points, &mut grid, &mut cell), Some(exact), "n = {n}, again");
            }
        }
    }

    /// The cost at 10 000 agents (a 100 m square, two layers, as `specs/swarm_10k.ron`): printed,
    /// and the grid's result is the brute force's.
    #[test]
    fn ten_thousand_agents() {
        let points = cloud(10_000, 5, 100.0);
        let (mut grid, mut cell) = (CellGrid::with_capacity(points.len()), 0.0);
        let first = closest_pair(&points, &mut grid, &mut cell);
        let start = std::time::Instant::now();
        let again = closest_pair(&points, &mut grid, &mut cell);
        let grid_time = start.elapsed();
        let start = std::time::Instant::now();
        let exact = brute_force(&points);
        println!("10 000 agents: grid {grid_time:?} per sample, every pair {:?}", start.elapsed());
        assert_eq!((first, again), (exact, exact));
    }

    /// Two points that coincide, and a pair planted close among many far apart.
    #[test]
    fn coincident_and_planted_pairs_are_found() {
        let mut points: Vec<Vector3<f64>> = (0..200).map(|k| Vector3::new(3.0 * k as f64, 0.0, 0.0)).collect();
        points[150] = Vector3::new(30.0 + 0.25, 0.0, 0.0); // 0.25 m from point 10
        let (mut grid, mut cell) = (CellGrid::default(), 0.0);
        assert_eq!(closest_pair(&points, &mut grid, &mut cell), Some((0.25, 10, 150)));
        points[7] = points[3];
        assert_eq!(closest_pair(&points, &mut grid, &mut cell), Some((0.0, 3, 7)));
        assert_eq!(closest_pair(&points[..1], &mut grid, &mut cell), None);
    }
}
