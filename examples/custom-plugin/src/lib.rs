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
//! cohort_example_unicycle as _;`), or its registrations are not linked.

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
    use cohort::prelude::*;
    use cohort::registry::plugins;

    /// `cohort list-plugins` (or any program linking this crate) describes both plugins from
    /// their doc comments: what each is, and every field with its unit.
    #[test]
    fn the_plugins_describe_themselves() {
        let unicycle: &dyn PlantSpec = &crate::UnicycleSpec { hand_offset: 0.4, altitude: 0.0 };
        let law: &dyn ProtocolSpec =
            &crate::HandPointConsensusSpec { alpha: 1.0, neighbor_velocity: crate::NeighborVelocity::Velocity };
        let all = plugins();
        for (name, fields) in [
            (unicycle.typetag_name(), &["hand_offset", "altitude"][..]),
            (law.typetag_name(), &["alpha", "neighbor_velocity"][..]),
        ] {
            let p = all.iter().find(|p| p.name == name).expect("registered");
            assert_eq!(p.krate, "cohort_example_unicycle");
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
