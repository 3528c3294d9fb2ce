//! Numbers valid by construction (parse, don't validate).
//!
//! A spec field of one of these types is checked while the spec is parsed, so a bad value is
//! reported with its file, line, column and field path, like a syntax error, and the code that
//! reads the field holds the fact in its type instead of checking again:
//!
//! | type | holds | for |
//! |---|---|---|
//! | [`Positive`] | 0 < x < ∞ | weights, periods, tolerances |
//! | [`PositiveOrInfinite`] | 0 < x ≤ ∞ | bounds (∞: no bound) |
//! | [`NonNegative`] | 0 ≤ x < ∞ | lengths that may be zero (0: none) |
//! | [`Finite`] | −∞ < x < ∞ | vectors such as gravity |
//! | [`RelativeTolerance`] | 0 ≤ x < 1 | an integrator's `rtol` |
//!
//! Each reads and writes as a plain RON number and shows as one in the spec reference; `get`
//! gives the `f64`, and `new` builds one in code, returning the reason when the number is not
//! valid.

use std::borrow::Cow;
use std::fmt;

use serde::{Deserialize, Deserializer, Serialize, Serializer};

/// A number that is not valid for its field: what it must be and what it was.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("must be {must_be}, got {got:?}")]
pub struct InvalidNumber {
    /// What the field's numbers must be, in words ("a positive number").
    pub must_be: &'static str,
    /// The number given.
    pub got: f64,
}

macro_rules! checked_number {
    ($(#[$doc:meta])* $name:ident, $must_be:literal, |$x:ident| $valid:expr) => {
        $(#[$doc])*
        #[derive(Clone, Copy, Debug, PartialEq, PartialOrd)]
        pub struct $name(f64);

        impl $name {
            /// What every value of this type is, in words.
            pub const MUST_BE: &'static str = $must_be;

            /// `x`, if it is valid.
            pub const fn new($x: f64) -> Result<Self, InvalidNumber> {
                if $valid { Ok($name($x)) } else { Err(InvalidNumber { must_be: $must_be, got: $x }) }
            }

            /// A constant: `const G: Positive = Positive::of(9.81)` fails to compile if the
            /// number is not valid.
            pub const fn of($x: f64) -> Self {
                match $name::new($x) {
                    Ok(v) => v,
                    Err(_) => panic!(concat!("not ", $must_be)),
                }
            }

            /// The number.
            pub fn get(self) -> f64 {
                self.0
            }
        }

        impl TryFrom<f64> for $name {
            type Error = InvalidNumber;
            fn try_from(x: f64) -> Result<Self, InvalidNumber> {
                $name::new(x)
            }
        }

        impl From<$name> for f64 {
            fn from(x: $name) -> f64 {
                x.0
            }
        }

        impl fmt::Display for $name {
            fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                self.0.fmt(f)
            }
        }

        impl Serialize for $name {
            fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
                self.0.serialize(s)
            }
        }

        impl<'de> Deserialize<'de> for $name {
            fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
                $name::new(f64::deserialize(d)?).map_err(serde::de::Error::custom)
            }
        }

        impl schemars::JsonSchema for $name {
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
    };
}

checked_number!(
    /// 0 < x < ∞.
    Positive,
    "a positive number",
    |x| x.is_finite() && x > 0.0
);

checked_number!(
    /// 0 < x ≤ ∞: a bound, where `inf` means none.
    PositiveOrInfinite,
    "a positive number (inf: no bound)",
    |x| x > 0.0
);

checked_number!(
    /// 0 ≤ x < ∞.
    NonNegative,
    "a number >= 0",
    |x| x.is_finite() && x >= 0.0
);

checked_number!(
    /// −∞ < x < ∞.
    Finite,
    "a finite number",
    |x| x.is_finite()
);

checked_number!(
    /// 0 ≤ x < 1: a relative tolerance.
    RelativeTolerance,
    "a relative tolerance, 0 <= rtol < 1 (1e-6, say)",
    |x| x.is_finite() && x >= 0.0 && x < 1.0
);

/// The numbers of a vector of [`Finite`] components.
pub fn finite_vector<const N: usize>(v: [Finite; N]) -> [f64; N] {
    v.map(Finite::get)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_type_admits_exactly_its_numbers() {
        let cases = [0.0, -0.0, 1e-300, 0.5, 1.0, 1e300, f64::INFINITY, f64::NEG_INFINITY, -1.0, f64::NAN];
        let admitted = |f: fn(f64) -> bool| cases.iter().map(|&x| f(x)).collect::<Vec<_>>();
        assert_eq!(
            admitted(|x| Positive::new(x).is_ok()),
            [false, false, true, true, true, true, false, false, false, false]
        );
        assert_eq!(
            admitted(|x| PositiveOrInfinite::new(x).is_ok()),
            [false, false, true, true, true, true, true, false, false, false]
        );
        assert_eq!(
            admitted(|x| NonNegative::new(x).is_ok()),
            [true, true, true, true, true, true, false, false, false, false]
        );
        assert_eq!(
            admitted(|x| Finite::new(x).is_ok()),
            [true, true, true, true, true, true, false, false, true, false]
        );
        assert_eq!(
            admitted(|x| RelativeTolerance::new(x).is_ok()),
            [true, true, true, true, false, false, false, false, false, false]
        );
    }

    #[test]
    fn a_bad_number_is_a_parse_error_that_says_what_is_valid() {
        #[derive(Debug, Deserialize)]
        struct S {
            #[allow(dead_code)]
            w: Positive,
        }
        let e = ron::from_str::<S>("(w: -2.5)").unwrap_err();
        assert_eq!(e.code.to_string(), "must be a positive number, got -2.5");
        let tiny = ron::from_str::<S>("(w: -1e-8)").unwrap_err();
        assert_eq!(tiny.code.to_string(), "must be a positive number, got -1e-8");
        let ok: S = ron::from_str("(w: 3)").unwrap();
        assert_eq!(ok.w.get(), 3.0);
        assert_eq!(ron::to_string(&Positive::new(0.25).unwrap()).unwrap(), "0.25");
    }
}
