//! Turning what is wrong with a spec into a [`SpecError::Invalid`] that says where: the file
//! (an included part or the spec itself), the line and column, the field path and what would be
//! valid.

use crate::error::{BuildError, Location, SpecError};
use crate::spec::{LoadedSpec, Locator};

/// Reports the problems of one loaded spec, locating each in its text.
pub(super) struct Reporter<'a> {
    pub(super) loaded: &'a LoadedSpec,
}

impl Reporter<'_> {
    /// `field`: `message`, located by the `anchors` (quoted keys that lead to the place, as
    /// `["agents", "\"uav1\""]`) and then by the words of `path`.
    pub(super) fn invalid(
        &self,
        field: impl Into<String>,
        message: impl Into<String>,
        anchors: &[String],
        path: &str,
    ) -> SpecError {
        let (file, source, mut tokens) = self.loaded.text_of(anchors);
        tokens.extend(path_tokens(path));
        let location = locate_best(&Locator::new(source), &tokens);
        SpecError::Invalid { file: file.to_path_buf(), field: field.into(), message: message.into(), location }
    }

    /// A plugin's [`BuildError`], in the context of the part it was building.
    pub(super) fn build(&self, context: String, anchors: &[String], err: BuildError) -> SpecError {
        let path = match &err {
            BuildError::Field { field, .. } => field.clone(),
            BuildError::Signal { name, .. } => name.clone(),
            BuildError::MissingCapability { .. } | BuildError::Contract { .. } | BuildError::Other(_) => String::new(),
        };
        self.invalid(context, err.to_string(), anchors, &path)
    }
}

/// The words of a field path worth searching for: `graphs[1].receives.uav2` gives
/// `graphs`, `receives`, `uav2`.
fn path_tokens(path: &str) -> Vec<String> {
    path.split(|c: char| !(c.is_alphanumeric() || c == '_' || c == '-'))
        .filter(|t| !t.is_empty() && !t.chars().all(|c| c.is_ascii_digit()))
        .map(str::to_string)
        .collect()
}

/// Finds as many of the tokens as can be found in order (each as `"token"` or as a word) and
/// returns the place of the last one found.
fn locate_best(locator: &Locator<'_>, tokens: &[String]) -> Option<Location> {
    let mut found: Vec<String> = Vec::new();
    let mut at = None;
    for t in tokens {
        let quoted = if t.starts_with('"') { t.clone() } else { format!("\"{t}\"") };
        for candidate in [quoted, t.trim_matches('"').to_string()] {
            let mut seq: Vec<&str> = found.iter().map(String::as_str).collect();
            seq.push(&candidate);
            if let Some(loc) = locator.find(&seq) {
                at = Some(loc);
                found.push(candidate);
                break;
            }
        }
    }
    at
}
