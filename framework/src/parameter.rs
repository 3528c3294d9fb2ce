//! A part's number that a sensitivity run can differentiate with respect to.
//!
//! A gain is a spec number that a part keeps and computes with. For an ordinary run it is an
//! `f64`. For a sensitivity run ([`crate::sensitivity`]), whose scalar is a dual number
//! ([`Dual4`](crate::lane::Dual4)), the gain asked about must enter the part's math as a
//! variable pₖ, with ∂pₖ/∂pₖ = 1, so that every number computed from it carries its derivative.
//! A part declares such a number as a [`Parameter`] instead of an `f64`, and reads it in its
//! math with [`Parameter::get`]:
//!
//! ```text
//! let k_1: R = self.k_1.get();          // an f64 or F64x4 run: the value; a dual run: pₖ if seeded
//! nu = z_dot - s * k_1;
//! ```
//!
//! In a spec a parameter is a plain number (`k_1: 3.0`). A sensitivity run writes the gains it
//! differentiates as `Tangent(3.0, k)` in the spec's text before it is loaded: parameter k of the
//! run's four. Nothing else writes that form; a field that is a plain `f64` refuses it, which is
//! how a sensitivity run finds a number it cannot differentiate.

use std::borrow::Cow;
use std::fmt;

use serde::de::{self, SeqAccess, Visitor};
use serde::{Deserialize, Deserializer, Serialize, Serializer};

use crate::lane::Real;

/// The RON name of a seeded parameter, `Tangent(value, k)`.
pub const TANGENT: &str = "Tangent";

/// A finite number of a part that derivatives may be taken with respect to: a gain.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Parameter {
    value: f64,
    /// Which of a dual run's parameters it is, if it is one.
    tangent: Option<u8>,
}

impl Parameter {
    /// A parameter of value `value`, not differentiated.
    pub const fn new(value: f64) -> Self {
        Parameter { value, tangent: None }
    }

    /// Parameter `k` of a sensitivity run.
    pub const fn seeded(value: f64, k: u8) -> Self {
        Parameter { value, tangent: Some(k) }
    }

    /// The number.
    pub fn value(self) -> f64 {
        self.value
    }

    /// Which of a sensitivity run's parameters this is, if it is one.
    pub fn tangent(self) -> Option<usize> {
        self.tangent.map(usize::from)
    }

    /// The number over the run's scalar: the value for `f64` and lanes; for a dual number the
    /// value with its unit tangent when the parameter is seeded ([`Real::variable`]), a constant
    /// otherwise.
    #[inline(always)]
    pub fn get<R: Real>(self) -> R {
        match self.tangent {
            None => R::splat(self.value),
            Some(k) => R::variable(self.value, usize::from(k)),
        }
    }
}

impl From<f64> for Parameter {
    fn from(value: f64) -> Self {
        Parameter::new(value)
    }
}

impl fmt::Display for Parameter {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        self.value.fmt(f)
    }
}

/// A parameter writes as its number: the seed is the sensitivity run's, not the spec's.
impl Serialize for Parameter {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        self.value.serialize(s)
    }
}

impl<'de> Deserialize<'de> for Parameter {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let p = d.deserialize_any(ParameterVisitor)?;
        if !p.value.is_finite() {
            return Err(de::Error::custom(format_args!("must be a finite number, got {:?}", p.value)));
        }
        Ok(p)
    }
}

struct ParameterVisitor;

impl<'de> Visitor<'de> for ParameterVisitor {
    type Value = Parameter;

    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str("a number")
    }
    fn visit_f64<E: de::Error>(self, v: f64) -> Result<Parameter, E> {
        Ok(Parameter::new(v))
    }
    fn visit_i64<E: de::Error>(self, v: i64) -> Result<Parameter, E> {
        Ok(Parameter::new(v as f64))
    }
    fn visit_u64<E: de::Error>(self, v: u64) -> Result<Parameter, E> {
        Ok(Parameter::new(v as f64))
    }
    /// `Tangent(value, k)`, as a sensitivity run writes it.
    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Parameter, A::Error> {
        let value: f64 = seq.next_element()?.ok_or_else(|| de::Error::invalid_length(0, &self))?;
        let k: u8 = seq.next_element()?.ok_or_else(|| de::Error::invalid_length(1, &self))?;
        Ok(Parameter::seeded(value, k))
    }
}

impl schemars::JsonSchema for Parameter {
    fn inline_schema() -> bool {
        true
    }
    fn schema_name() -> Cow<'static, str> {
        <f64 as schemars::JsonSchema>::schema_name()
    }
    fn json_schema(generator: &mut schemars::SchemaGenerator) -> schemars::Schema {
        <f64 as schemars::JsonSchema>::json_schema(generator)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lane::Dual4;

    #[derive(Deserialize)]
    struct Gains {
        k: Parameter,
    }

    #[test]
    fn a_plain_number_is_a_parameter_without_tangent() {
        let g: Gains = ron::from_str("(k: 3)").unwrap();
        assert_eq!(g.k, Parameter::new(3.0));
        let g: Gains = ron::from_str("(k: -2.5)").unwrap();
        assert_eq!(g.k.get::<f64>(), -2.5);
    }

    #[test]
    fn the_seeded_form_gives_a_dual_unit_tangent() {
        let g: Gains = ron::from_str("(k: Tangent(3.0, 2))").unwrap();
        assert_eq!(g.k, Parameter::seeded(3.0, 2));
        let d: Dual4 = g.k.get();
        assert_eq!(d.value, 3.0);
        assert_eq!(d.tangent, [0.0, 0.0, 1.0, 0.0]);
        // an ordinary run sees the value
        assert_eq!(g.k.get::<f64>(), 3.0);
    }

    #[test]
    fn text_is_refused_with_what_is_expected() {
        let e = ron::from_str::<Gains>("(k: \"three\")").err().unwrap().to_string();
        assert!(e.contains("a number"), "{e}");
        let e = ron::from_str::<Gains>("(k: inf)").err().unwrap().to_string();
        assert!(e.contains("finite"), "{e}");
    }
}
