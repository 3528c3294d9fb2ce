//! Capabilities: what a plant's model offers the parts built around it.
//!
//! A law that needs a model of its plant (an attitude controller needs a vehicle's mass and
//! inertia, a chain protocol the chain's order m and dimension n) asks for a *capability* instead
//! of the plant's concrete type: a plain value, defined by the plugins that share it, that a plant
//! declares it provides ([`Plant::provide`](crate::plant::Plant::provide)). Any plant that
//! provides the capability serves the law, and one that does not is refused at build with a
//! [`BuildError::MissingCapability`] that names the capability, the part that asked for it and
//! what the plant provides instead.
//!
//! ```
//! use cohort::capability::{Capabilities, Capability};
//!
//! /// m, kg: what a point-mass law needs of its plant.
//! #[derive(Clone, Debug, PartialEq)]
//! struct Mass(f64);
//! impl Capability for Mass {
//!     const NAME: &'static str = "Mass";
//! }
//!
//! let mut provided = Capabilities::new("PointMass");
//! provided.provide(Mass(2.0));
//! assert_eq!(provided.names(), ["Mass"]);
//! assert_eq!(provided.take::<Mass>(), Some(Mass(2.0)));
//! ```

use std::any::Any;

use crate::error::BuildError;

/// A value a plant may provide to the parts built around it (a vehicle's physical parameters).
pub trait Capability: Any + Send + Sync {
    /// The capability's name in error messages (`VehicleParams`).
    const NAME: &'static str;
}

/// The capabilities one plant provides, by type: at most one value of each.
pub struct Capabilities {
    provider: &'static str,
    values: Vec<(&'static str, Box<dyn Any + Send + Sync>)>,
}

impl Capabilities {
    /// No capability yet, of the plant `provider` (its name in error messages).
    pub fn new(provider: &'static str) -> Self {
        Capabilities { provider, values: Vec::new() }
    }

    /// Provides a capability (replacing a value of the same type given before).
    pub fn provide<T: Capability>(&mut self, value: T) -> &mut Self {
        self.values.retain(|(_, v)| !v.is::<T>());
        self.values.push((T::NAME, Box::new(value)));
        self
    }

    /// The value of capability `T`, taken out, if it was provided.
    pub fn take<T: Capability>(&mut self) -> Option<T> {
        let k = self.values.iter().position(|(_, v)| v.is::<T>())?;
        self.values.swap_remove(k).1.downcast::<T>().ok().map(|b| *b)
    }

    /// The names of the capabilities provided, in the order they were given.
    pub fn names(&self) -> Vec<&'static str> {
        self.values.iter().map(|(n, _)| *n).collect()
    }

    /// The name of the plant that provides them.
    pub fn provider(&self) -> &'static str {
        self.provider
    }

    /// Capability `T`, or the error that says who asked for it (`part`, the part being built)
    /// and what the plant provides instead.
    pub fn require<T: Capability>(mut self, part: impl Into<String>) -> Result<T, BuildError> {
        let provided = self.names();
        self.take::<T>().ok_or_else(|| BuildError::MissingCapability {
            part: part.into(),
            capability: T::NAME,
            plant: self.provider.to_string(),
            provided,
        })
    }
}

/// A source of capabilities: the agent's plant as the parts built after it see it. Every
/// [`Plant`](crate::plant::Plant) is one (a blanket implementation forwards to
/// [`Plant::provide`](crate::plant::Plant::provide)), so that building needs nothing else of
/// the plant.
pub trait Provider: Send + Sync {
    /// The capabilities provided.
    fn capabilities(&self) -> Capabilities;
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Debug, PartialEq)]
    struct Order(usize);
    impl Capability for Order {
        const NAME: &'static str = "Order";
    }

    #[derive(Debug, PartialEq)]
    struct Inertia([f64; 3]);
    impl Capability for Inertia {
        const NAME: &'static str = "Inertia";
    }

    #[test]
    fn a_provided_capability_is_found_by_type_and_replaced_by_a_second_one() {
        let mut c = Capabilities::new("Chain");
        c.provide(Order(2)).provide(Inertia([1.0, 2.0, 3.0])).provide(Order(3));
        assert_eq!(c.names(), ["Inertia", "Order"]);
        assert_eq!(c.take::<Order>(), Some(Order(3)));
        assert_eq!(c.take::<Order>(), None);
    }

    #[test]
    fn a_missing_capability_names_the_part_the_plant_and_what_it_provides() {
        let mut c = Capabilities::new("Chain");
        c.provide(Order(2));
        let e = c.require::<Inertia>("inner_loop").unwrap_err();
        assert_eq!(
            e.to_string(),
            "the inner_loop needs its plant to provide `Inertia`, which the `Chain` plant does not (it provides `Order`)"
        );
        let e = Capabilities::new("Ball").require::<Order>("protocol").unwrap_err();
        assert_eq!(
            e.to_string(),
            "the protocol needs its plant to provide `Order`, which the `Ball` plant does not (it provides none)"
        );
    }
}
