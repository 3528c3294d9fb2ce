//! Points sorted by the cell of a uniform grid, so that the points near a point are found among
//! those of its own and the 26 neighbouring cells instead of among all points: a point closer
//! than one cell side lies in a neighbouring cell. The range-limited schedule finds who is in
//! range with it, the separation tally the closest pair.
//!
//! Filling sorts the points by cell key in place (no allocation once the buffer has grown); a
//! query looks each of the 27 keys up by binary search.

use nalgebra::Vector3;

/// The points of one fill, sorted by the cell of side [`CellGrid::cell`] they are in.
#[derive(Clone, Debug, Default)]
pub struct CellGrid {
    cell: f64,
    /// (cell key, point index), sorted.
    entries: Vec<(u64, u32)>,
}

/// The key of a cell: its three coordinates, 21 bits each (a grid 2·10⁶ cells wide along each
/// axis; cells farther out wrap around, which only adds candidates that a distance test drops).
fn cell_key(c: [i64; 3]) -> u64 {
    let b = |v: i64| (v as u64) & 0x1f_ffff;
    (b(c[0]) << 42) | (b(c[1]) << 21) | b(c[2])
}

impl CellGrid {
    /// An empty grid with room for `n` points.
    pub fn with_capacity(n: usize) -> Self {
        CellGrid { cell: 1.0, entries: Vec::with_capacity(n) }
    }

    /// The side of a cell of the last fill.
    pub fn cell(&self) -> f64 {
        self.cell
    }

    fn cell_of(&self, p: &Vector3<f64>) -> [i64; 3] {
        [0, 1, 2].map(|k| (p[k] / self.cell).floor() as i64)
    }

    /// Sorts `points` (the k-th has index k) into cells of side `cell` (> 0).
    pub fn fill(&mut self, points: impl IntoIterator<Item = Vector3<f64>>, cell: f64) {
        self.cell = cell;
        self.entries.clear();
        for (i, p) in points.into_iter().enumerate() {
            let key = cell_key(self.cell_of(&p));
            self.entries.push((key, i as u32));
        }
        self.entries.sort_unstable();
    }

    /// Calls `f` with the index of every point in the 27 cells around p, cell by cell in key
    /// order (a point may come more than once only where cells wrap around).
    pub fn near(&self, p: &Vector3<f64>, mut f: impl FnMut(u32)) {
        let c = self.cell_of(p);
        let mut keys = [0u64; 27];
        let mut k = 0;
        for dx in -1..=1 {
            for dy in -1..=1 {
                for dz in -1..=1 {
                    keys[k] = cell_key([c[0] + dx, c[1] + dy, c[2] + dz]);
                    k += 1;
                }
            }
        }
        keys.sort_unstable();
        let mut last = None;
        for key in keys {
            if last == Some(key) {
                continue;
            }
            last = Some(key);
            let from = self.entries.partition_point(|e| e.0 < key);
            for e in self.entries[from..].iter().take_while(|e| e.0 == key) {
                f(e.1);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every pair closer than a cell side is found, whatever the points' spread.
    #[test]
    fn every_pair_within_a_cell_side_is_found() {
        let mut seed = 7u64;
        let mut next = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed % 10_000) as f64 / 1000.0 - 5.0
        };
        let points: Vec<Vector3<f64>> = (0..300).map(|_| Vector3::new(next(), next(), next())).collect();
        let mut grid = CellGrid::with_capacity(points.len());
        grid.fill(points.iter().copied(), 0.8);
        for (i, p) in points.iter().enumerate() {
            let mut found = Vec::new();
            grid.near(p, |j| found.push(j as usize));
            for (j, q) in points.iter().enumerate() {
                if (q - p).norm() < 0.8 {
                    assert!(found.contains(&j), "{i} and {j} are {} apart", (q - p).norm());
                }
            }
        }
    }
}
