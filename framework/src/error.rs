//! The errors of the library: building a part, loading a spec, running a network.

use std::path::PathBuf;

use crate::signal::Bus;

/// A part (plant, sensor, observer, ...) could not be built from its spec.
#[derive(Debug, thiserror::Error)]
pub enum BuildError {
    /// A field of the part's spec has a value the part cannot work with.
    #[error("field `{field}` {message}")]
    Field {
        /// The field's name as written in the spec.
        field: String,
        /// What is wrong and what would be valid.
        message: String,
    },
    /// A signal could not be declared or wired.
    #[error("signal `{name}` on the {bus} bus: {message}")]
    Signal {
        /// The bus.
        bus: Bus,
        /// The signal's name.
        name: String,
        /// What is wrong.
        message: String,
    },
    /// The part needs a capability of its plant ([`crate::capability`]) that the plant does not
    /// provide.
    #[error(
        "the {part} needs its plant to provide `{capability}`, which the `{plant}` plant does not (it provides {})",
        provided_list(provided)
    )]
    MissingCapability {
        /// The part that asked (`inner_loop`, `protocol`, ...).
        part: String,
        /// The capability's name ([`crate::capability::Capability::NAME`]).
        capability: &'static str,
        /// The plant's name.
        plant: String,
        /// The capabilities the plant provides.
        provided: Vec<&'static str>,
    },
    /// What a part declared when it was built is not what its plugin's contract says
    /// ([`crate::contract::compare`]): the plugin's code and its contract disagree.
    #[error("`{plugin}` ({kind}) does not do what its contract says: it {}", differences.iter().map(ToString::to_string).collect::<Vec<_>>().join("; it "))]
    Contract {
        /// The plugin's registered name.
        plugin: &'static str,
        /// Its kind.
        kind: crate::plugin_kind::Kind,
        /// Every difference, in the order of the declarations, then of the contract.
        differences: Vec<crate::signal_use::Difference>,
    },
    /// Anything else, said in words.
    #[error("{0}")]
    Other(String),
}

/// `none`, or the names quoted and separated by commas.
fn provided_list(names: &[&str]) -> String {
    if names.is_empty() {
        return "none".into();
    }
    names.iter().map(|n| format!("`{n}`")).collect::<Vec<_>>().join(", ")
}

impl BuildError {
    /// A field error: `BuildError::field("mass", "must be positive, got -1")`.
    pub fn field(field: impl Into<String>, message: impl Into<String>) -> Self {
        BuildError::Field { field: field.into(), message: message.into() }
    }
}

/// Checks that a number is finite and strictly positive.
pub fn ensure_positive(field: &str, value: f64) -> Result<f64, BuildError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(BuildError::field(field, format!("must be a positive number, got {value}")))
    }
}

/// Checks that a number is finite and not negative.
pub fn ensure_non_negative(field: &str, value: f64) -> Result<f64, BuildError> {
    if value.is_finite() && value >= 0.0 {
        Ok(value)
    } else {
        Err(BuildError::field(field, format!("must be a finite number >= 0, got {value}")))
    }
}

/// Checks that a number is finite.
pub fn ensure_finite(field: &str, value: f64) -> Result<f64, BuildError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(BuildError::field(field, format!("must be a finite number, got {value}")))
    }
}

/// Checks that every number of a vector or list is finite.
pub fn ensure_all_finite(field: &str, values: &[f64]) -> Result<(), BuildError> {
    if values.iter().all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(BuildError::field(field, format!("must be finite numbers, got {values:?}")))
    }
}

/// Where in a spec file something is.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Location {
    /// 1-based line.
    pub line: usize,
    /// 1-based column.
    pub column: usize,
}

/// A spec could not be read, parsed or assembled into a network.
#[derive(Debug, thiserror::Error)]
pub enum SpecError {
    /// The file could not be read.
    #[error("cannot read {}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// The text is not a valid spec: RON syntax, an unknown plugin, a missing field, a wrong type.
    #[error("{}:{}:{}: {message}{}", file.display(), location.line, location.column, at_field(field))]
    Parse {
        /// The file (or a name standing for the text).
        file: PathBuf,
        /// Where.
        location: Location,
        /// The path of the field being read (`agents[2].plant.SpatialVehicle.mass`).
        field: String,
        /// What is wrong, with the valid choices when there is a list of them.
        message: String,
    },
    /// The spec parsed, but a value is not acceptable.
    #[error("{}: {field}: {message}{}", file.display(), location.as_ref().map(|l| format!(" (line {}, column {})", l.line, l.column)).unwrap_or_default())]
    Invalid {
        /// The file.
        file: PathBuf,
        /// Which part of the spec (`agents[2] (uav3).plant.SpatialVehicle.mass`).
        field: String,
        /// What is wrong and what would be valid.
        message: String,
        /// Where, when it could be found in the text.
        location: Option<Location>,
    },
}

/// A simulated time as written for people: rounded to the nanosecond, so that a time reached by
/// adding steps reads `18.101`, not `18.101000000000003`.
fn seconds(t: f64) -> f64 {
    (t * 1e9).round() / 1e9
}

fn at_field(field: &str) -> String {
    if field.is_empty() || field == "." { String::new() } else { format!(" (at `{field}`)") }
}

/// A run stopped before its end.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// A number of the state or of a recorded signal became NaN or infinite.
    #[error("at t = {} s, {what} became {value}; the run stopped (everything recorded until then was kept)", seconds(*t))]
    NonFinite {
        /// Simulated time.
        t: f64,
        /// Which number (`agent uav3, plant state [7]`, `agent auv5, signal desired_attitude`).
        what: String,
        /// Its value.
        value: f64,
    },
    /// A number left the spec's `bounds`: the run means nothing physically past it.
    #[error(
        "at t = {} s, {what} is {value:.4e}, beyond its bound {bound:.4e} (`bounds` in the spec); the run stopped (everything recorded until then was kept)",
        seconds(*t)
    )]
    OutOfBounds {
        /// Simulated time.
        t: f64,
        /// Which number.
        what: String,
        /// Its value.
        value: f64,
        /// The bound it passed.
        bound: f64,
    },
    /// The run was asked to stop (Ctrl-C) and stopped at the end of a step.
    #[error("interrupted at t = {} s; the run stopped there (everything recorded until then was kept)", seconds(*t))]
    Interrupted {
        /// The simulated time reached.
        t: f64,
    },
    /// The adaptive integrator could not meet its tolerances with a step of at least
    /// `min_step`.
    #[error(
        "{0}; the run stopped (everything recorded until then was kept): loosen `rtol` or `atol`, or lower `min_step`, in `time.integrator`"
    )]
    StepTooSmall(crate::integrate::StepTooSmall),
    /// A sampled law failed ([`crate::simulate::SampledLaw`]).
    #[error(
        "at t = {} s, the sampled law `{law}` failed: {message}; the run stopped (everything recorded until then was kept)",
        seconds(*t)
    )]
    Law {
        /// The law's name.
        law: String,
        /// Simulated time.
        t: f64,
        /// What went wrong.
        message: String,
    },
    /// A recorder failed to write.
    #[error("recording failed: {0}")]
    Record(#[from] RecordError),
    /// The run was set up wrongly by its driver (a state restored into a run of another model).
    #[error("{0}")]
    Setup(String),
}

/// A recorder failed.
#[derive(Debug, thiserror::Error)]
pub enum RecordError {
    /// Writing a file failed.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// Anything else.
    #[error("{0}")]
    Other(String),
}
