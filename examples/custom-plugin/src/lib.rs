//! # cohort-example-unicycle
//!
//! A crate of one's own for cohort: a vehicle and a control law that the paper's plugins do not
//! have, written as any user writes them, and run next to the paper's quadrotors
//! (`examples/custom-plugin/spec.ron`). `docs/writing-a-plugin.md` walks through it.
//!
//! | kind | name | what | equations |
//! |---|---|---|---|
//! | plant | `Unicycle` | planar nonholonomic vehicle whose position is its hand point | (U1), (U2) of [`hand_point`] |
//! | protocol | `HandPointConsensus` | Lemma 1's consensus law for the hand point, by feedback linearisation | (H1), (U3) |
//! | plant | `PointMass` | a drag-damped point mass that publishes what the paper's laws subscribe, so a paper quadrotor can follow it | (P1) of [`point_mass`] |
//! | protocol | `PointMassFormation` | a second-order formation law with acceleration and offset feedforward | (F1), (F2) of [`point_mass_formation`] |
//!
//! A program that loads specs naming these plugins must link this crate (`use
//! cohort_example_unicycle as _;`), or typetag never sees their registrations.

pub mod hand_point;
pub mod hand_point_consensus;
pub mod point_mass;
pub mod point_mass_formation;
pub mod signals;
pub mod unicycle;

pub use hand_point_consensus::{HandPointConsensus, HandPointConsensusSpec, NeighborVelocity};
pub use point_mass::{PointMass, PointMassModel, PointMassSpec};
pub use point_mass_formation::{PointMassFormation, PointMassFormationSpec};
pub use unicycle::{HandOffset, Unicycle, UnicycleSpec};

#[cfg(test)]
mod tests {
    use cohort::registry::{Kind, plugins};

    /// `cohort list-plugins` (or any program linking this crate) describes both plugins from
    /// their doc comments: what each is, and every field with its unit.
    #[test]
    fn the_plugins_describe_themselves() {
        let all = plugins();
        for (kind, name, fields) in [
            (Kind::Plant, "Unicycle", &["hand_offset", "altitude"][..]),
            (Kind::Protocol, "HandPointConsensus", &["alpha", "neighbor_velocity"][..]),
        ] {
            let p = all.iter().find(|p| p.kind == kind && p.name == name).expect("registered");
            assert!(p.summary.contains("ω"), "{name}: {}", p.summary);
            let names: Vec<&str> = p.params.iter().map(|q| q.name.as_str()).collect();
            assert_eq!(names, fields);
            for q in &p.params {
                let unit = q.description.rsplit(", ").next().unwrap_or("");
                assert!(["m.", "1/s.", "m/s."].contains(&unit), "{name}.{}: {}", q.name, q.description);
            }
        }
    }
}
