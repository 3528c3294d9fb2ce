//! Which of a sweep's runs may share lanes, and how many lanes a sweep uses
//! ([`super::lanes`] runs them).

use super::path::Segment;
use super::vary::PlannedRun;
use crate::model::Model;
use crate::run::LANES;
use crate::spec::LoadedSpec;

/// How many runs a sweep evaluates side by side.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum LaneWidth {
    /// One run at a time.
    #[default]
    One,
    /// Four runs side by side where they pack ([`PreparedSweep::packing`]), one otherwise.
    Four,
}

impl LaneWidth {
    /// The width from its number (1 or 4).
    pub fn from_count(n: usize) -> Option<LaneWidth> {
        match n {
            1 => Some(LaneWidth::One),
            4 => Some(LaneWidth::Four),
            _ => None,
        }
    }

    /// The number of runs side by side.
    pub fn count(self) -> usize {
        match self {
            LaneWidth::One => 1,
            LaneWidth::Four => LANES,
        }
    }
}

/// Whether a written path only sets a starting value: a seed or an initial condition.
pub(crate) fn starts_only(segments: &[Segment]) -> bool {
    match segments {
        [Segment::Key(k)] if k == "seed" => true,
        [Segment::Key(list), _, Segment::Key(initial), ..] => {
            (list == "agents" || list == "groups") && initial == "initial"
        }
        _ => false,
    }
}

/// Why the runs of a sweep whose first run is `first` (loaded and assembled) cannot share lanes,
/// or `None` if they can.
pub(crate) fn packing(runs: &[PlannedRun], set_count: usize, first: &LoadedSpec, model: &Model) -> Option<String> {
    let varied = runs.iter().flat_map(|r| r.writes.iter().skip(set_count));
    if let Some((path, _)) = varied.clone().find(|(p, _)| !starts_only(&p.segments)) {
        return Some(format!(
            "the sweep varies `{path}`, which is more than an initial condition or a seed (only runs that differ in those share lanes)"
        ));
    }
    if !first.spec.time.integrator.is_rk4() {
        return Some("the adaptive integrator takes each run's own steps".into());
    }
    if model.has_links() {
        return Some("links that lose or delay packets draw each run's own packets".into());
    }
    if model.is_state_dependent() {
        return Some("a state-dependent schedule gives each run its own graphs".into());
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sweep::path::SpecPath;

    #[test]
    fn only_starting_values_pack() {
        let packs = |p: &str| starts_only(&SpecPath::parse(p).unwrap().segments);
        assert!(packs("seed"));
        assert!(packs("agents[*].initial.position[0]"));
        assert!(packs("agents[uav2].initial.euler"));
        assert!(packs("groups[c].initial.position"));
        assert!(!packs("agents[*].protocol.SlotineLiFormation.k_1"));
        assert!(!packs("time.step"));
        assert!(!packs("agents[*].name"));
    }
}
