//! What a missing field of a spec should hold, for the help line of its error: its type (the
//! valid choices of an enum) and its meaning, from the schema of the plugin or spec type that
//! lacks it.

use cohort::registry::{Param, plugins};
use cohort::spec_language::spec_language;

/// "`thrust_axis` is X | Y | Z: The body axis of the thrust." for a parse error `message`
/// (RON's "Unexpected missing field named `thrust_axis` in `SpatialVehicleSpec`") at field path
/// `path` (`templates.hull_y.plant.SpatialVehicle`); `None` for any other error.
pub fn missing_field_help(message: &str, path: &str) -> Option<String> {
    let rest = message.split("missing field named `").nth(1)?;
    let (field, rest) = rest.split_once('`')?;
    let outer = rest.split('`').nth(1).unwrap_or("");
    let param = plugin_param(path, field).or_else(|| language_param(outer, field))?;
    let meaning = if param.description.is_empty() { String::new() } else { format!(": {}", param.description) };
    Some(format!("`{field}` is {}{meaning}", param.ty))
}

/// The field of the plugin named last in `path` (a plugin is written `{"Name": (...)}`, so the
/// path of its fields ends with its name).
fn plugin_param(path: &str, field: &str) -> Option<Param> {
    let name = path.rsplit('.').next()?;
    plugins().into_iter().filter(|p| p.name == name).find_map(|p| p.params.into_iter().find(|f| f.name == field))
}

/// The field of the spec language's type `outer` (`TimeSpec`).
fn language_param(outer: &str, field: &str) -> Option<Param> {
    spec_language().into_iter().find(|t| t.name == outer).and_then(|t| t.params.into_iter().find(|f| f.name == field))
}
