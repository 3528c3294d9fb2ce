//! The capabilities the paper's plants provide to the laws built around them
//! ([`cohort::capability`]): a law asks for what it needs of its plant's model, never for the
//! plant's type.
//!
//! | capability | provided by | asked for by |
//! |---|---|---|
//! | [`VehicleParams`] (m, diag(I), D_ν, D_ω, G, the thrust axis) | `SpatialVehicle` | `AttitudeCascade`, `ActuatorLimits` (`Weight(k)`), `SlotineLiFormation` (its angle χ by default) |
//! | [`ChainShape`] (m, n) | `IntegratorChain` | `GeneralizedSlotineLi` |

use cohort::capability::Capability;

pub use crate::vehicle::VehicleParams;

impl Capability for VehicleParams {
    const NAME: &'static str = "VehicleParams";
}

/// The shape of an integrator chain x^(m) = u, x ∈ Rⁿ.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ChainShape {
    /// m, the order.
    pub order: usize,
    /// n, the dimension of x.
    pub dim: usize,
}

impl Capability for ChainShape {
    const NAME: &'static str = "ChainShape";
}

#[cfg(test)]
mod tests {
    use cohort::prelude::*;

    /// A spec whose one template puts `law` (a protocol) on `plant`.
    fn spec_with(plant: &str, law: &str) -> String {
        format!(
            r#"(
    name: "capabilities",
    time: (step: 0.01, duration: 0.1, sample_period: 0.01),
    world: (gravity: (0.0, 0.0, 0.0)),
    templates: {{
        "a": (plant: {plant}, protocol: {law}),
    }},
    agents: [(name: "a0", template: "a"), (name: "a1", template: "a")],
    topology: (schedule: {{"Fixed": (graph: (name: "g", receives: {{"a1": ["a0"]}}))}}),
)"#
        )
    }

    /// A law on a plant that does not provide what it needs is refused at assembly, and the
    /// error says which capability, which part asked, and what the plant provides instead.
    #[test]
    fn a_law_on_a_plant_without_its_capability_is_refused_by_name() {
        let vehicle = r#"{"SpatialVehicle": (mass: 1.0, inertia: (0.01, 0.01, 0.02), thrust_axis: Z)}"#;
        let chain_law = r#"{"GeneralizedSlotineLi": (alpha: [4.0, 4.0], k: [9.0, 6.0])}"#;
        let loaded = parse_spec(spec_with(vehicle, chain_law), "capabilities.ron").expect("the spec parses");
        let error = Model::assemble(&loaded).err().expect("a vehicle is no chain").to_string();
        assert!(
            error.contains(
                "templates `a`.protocol (GeneralizedSlotineLi) (used by agents `a0`, `a1`): the protocol needs its plant \
                 to provide `ChainShape`, which the `SpatialVehicle` plant does not (it provides `VehicleParams`)"
            ),
            "{error}"
        );
        // the same law on a chain assembles
        let chain = r#"{"IntegratorChain": (order: 3, dim: 3)}"#;
        let loaded = parse_spec(spec_with(chain, chain_law), "capabilities.ron").expect("the spec parses");
        assert!(Model::assemble(&loaded).is_ok());
    }
}
