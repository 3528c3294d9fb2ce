//! Formation shapes generated from a few numbers, the agents taking the slots in their order.
//!
//! Agent 0 (the first agent of the spec, usually the leader) takes the first slot; the
//! formation's origin is where the references are.

use std::f64::consts::TAU;

use serde::{Deserialize, Serialize};

use cohort::formation::ConstantFormation;
use cohort::prelude::*;
use cohort::schedule::Outline;

/// A straight line: p_k = k · spacing · direction (agent 0 at the origin).
#[derive(Clone, Debug, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct LineSpec {
    /// The distance between neighbours on the line, m.
    pub spacing: f64,
    /// The direction of the line (normalised), in the inertial frame.
    pub direction: [f64; 3],
}

#[cohort::plugin("Line", contract = &[])]
impl FormationSpec for LineSpec {
    fn build(&self, outline: &Outline<'_>) -> Result<Box<dyn Formation>, BuildError> {
        ensure_positive("spacing", self.spacing)?;
        ensure_all_finite("direction", &self.direction)?;
        let d = nalgebra::Vector3::from(self.direction);
        if d.norm() == 0.0 {
            return Err(BuildError::field("direction", "must not be zero"));
        }
        let u = d / d.norm() * self.spacing;
        let offsets =
            (0..outline.agents.len()).flat_map(|k| (u * k as f64).iter().copied().collect::<Vec<_>>()).collect();
        Ok(Box::new(ConstantFormation::new(3, offsets)))
    }
}

/// A horizontal grid, row by row, optionally in layers one above another: agent k, the
/// (k mod n_l)-th of layer l = ⌊k / n_l⌋ (n_l = `per_layer`, every agent in one layer when 0),
/// has p_k = (spacing_x · (k' mod columns), −spacing_y · ⌊k' / columns⌋, −layer_spacing · l)
/// with k' = k mod n_l.
#[derive(Clone, Debug, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct GridSpec {
    /// Agents per row.
    pub columns: usize,
    /// The distance between columns (along x) and between rows (along −y), m.
    pub spacing: (f64, f64),
    /// Agents per layer (0: a single layer).
    #[serde(default)]
    pub per_layer: usize,
    /// The distance from one layer down to the next (along −z), m.
    #[serde(default)]
    pub layer_spacing: f64,
}

#[cohort::plugin("Grid", contract = &[])]
impl FormationSpec for GridSpec {
    fn build(&self, outline: &Outline<'_>) -> Result<Box<dyn Formation>, BuildError> {
        if self.columns == 0 {
            return Err(BuildError::field("columns", "must be at least 1"));
        }
        ensure_positive("spacing.0", self.spacing.0)?;
        ensure_positive("spacing.1", self.spacing.1)?;
        if self.per_layer > 0 {
            ensure_positive("layer_spacing", self.layer_spacing)?;
        }
        let per_layer = if self.per_layer == 0 { usize::MAX } else { self.per_layer };
        let offsets = (0..outline.agents.len())
            .flat_map(|k| {
                let (layer, k) = (k / per_layer, k % per_layer);
                let (c, r) = ((k % self.columns) as f64, (k / self.columns) as f64);
                [self.spacing.0 * c, -self.spacing.1 * r, -self.layer_spacing * layer as f64]
            })
            .collect();
        Ok(Box::new(ConstantFormation::new(3, offsets)))
    }
}

/// A horizontal ring around the origin: p_k = ρ (cos(φ_0 + 2πk/N), sin(φ_0 + 2πk/N), 0), every
/// agent on the ring (a leader's reference is then the ring's centre).
#[derive(Clone, Debug, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RingSpec {
    /// ρ, the ring's radius, m.
    pub radius: f64,
    /// φ_0, the angle of agent 0's slot, rad.
    #[serde(default)]
    pub phase: f64,
}

#[cohort::plugin("Ring", contract = &[])]
impl FormationSpec for RingSpec {
    fn build(&self, outline: &Outline<'_>) -> Result<Box<dyn Formation>, BuildError> {
        ensure_positive("radius", self.radius)?;
        ensure_finite("phase", self.phase)?;
        let n = outline.agents.len();
        let offsets = (0..n)
            .flat_map(|k| {
                let (s, c) = (self.phase + TAU * k as f64 / n as f64).sin_cos();
                [self.radius * c, self.radius * s, 0.0]
            })
            .collect();
        Ok(Box::new(ConstantFormation::new(3, offsets)))
    }
}

/// The paper's inverted square pyramid, for five agents: a horizontal square of side s with
/// agent 0 at its upper-left corner and agents 1–3 clockwise (seen from above), and agent 4
/// under its centre, `depth` lower: p = (0,0,0), (s,0,0), (s,−s,0), (0,−s,0), (s/2,−s/2,−depth).
#[derive(Clone, Debug, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct PyramidSpec {
    /// s, the side of the square, m.
    pub side: f64,
    /// How far under the square's centre the apex is, m.
    pub depth: f64,
}

#[cohort::plugin("Pyramid", contract = &[])]
impl FormationSpec for PyramidSpec {
    fn build(&self, outline: &Outline<'_>) -> Result<Box<dyn Formation>, BuildError> {
        ensure_positive("side", self.side)?;
        ensure_finite("depth", self.depth)?;
        if outline.agents.len() != 5 {
            return Err(BuildError::Other(format!(
                "the Pyramid formation has five slots; this network has {} agents (use Offsets, Grid or Ring)",
                outline.agents.len()
            )));
        }
        let s = self.side;
        let offsets = vec![0.0, 0.0, 0.0, s, 0.0, 0.0, s, -s, 0.0, 0.0, -s, 0.0, s / 2.0, -s / 2.0, -self.depth];
        Ok(Box::new(ConstantFormation::new(3, offsets)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn offsets(spec: &dyn FormationSpec, n: usize) -> Vec<[f64; 3]> {
        let agents: Vec<String> = (0..n).map(|k| format!("a{k}")).collect();
        let f =
            spec.build(&Outline { agents: &agents, leaders: &[0], duration: 1.0, seed: Default::default() }).unwrap();
        (0..n)
            .map(|k| {
                let mut p = [0.0; 3];
                f.offset(k, 0.0, &mut p);
                p
            })
            .collect()
    }

    #[test]
    fn the_pyramid_is_the_papers() {
        let p = offsets(&PyramidSpec { side: 5.0, depth: 15.0 }, 5);
        assert_eq!(p, vec![[0.0; 3], [5.0, 0.0, 0.0], [5.0, -5.0, 0.0], [0.0, -5.0, 0.0], [2.5, -2.5, -15.0]]);
    }

    #[test]
    fn generated_shapes_place_their_slots() {
        let line = offsets(&LineSpec { spacing: 2.0, direction: [0.0, 3.0, 4.0] }, 3);
        assert!((line[2][1] - 2.4).abs() < 1e-12 && (line[2][2] - 3.2).abs() < 1e-12);
        let grid = offsets(&GridSpec { columns: 3, spacing: (1.0, 2.0), per_layer: 0, layer_spacing: 0.0 }, 7);
        assert_eq!(grid[4], [1.0, -2.0, 0.0]);
        assert_eq!(grid[6], [0.0, -4.0, 0.0]);
        let layers = offsets(&GridSpec { columns: 2, spacing: (1.0, 1.0), per_layer: 4, layer_spacing: 3.0 }, 9);
        assert_eq!(layers[3], [1.0, -1.0, 0.0]);
        assert_eq!(layers[5], [1.0, 0.0, -3.0]);
        assert_eq!(layers[8], [0.0, 0.0, -6.0]);
        let ring = offsets(&RingSpec { radius: 2.0, phase: 0.0 }, 4);
        assert!((ring[1][1] - 2.0).abs() < 1e-12 && ring[1][0].abs() < 1e-12);
        for p in &ring {
            assert!(((p[0] * p[0] + p[1] * p[1]).sqrt() - 2.0).abs() < 1e-12);
        }
    }
}
