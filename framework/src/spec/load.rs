//! Reading a spec file: RON text to a [`NetworkSpec`], with errors that say where.

use std::path::{Path, PathBuf};

use ron::extensions::Extensions;

use super::NetworkSpec;
use crate::error::{Location, SpecError};

/// A parsed spec with the text it came from (kept to point at places in later errors).
#[derive(Debug)]
pub struct LoadedSpec {
    /// The spec.
    pub spec: NetworkSpec,
    /// The file it was read from.
    pub file: PathBuf,
    /// Its text.
    pub source: String,
}

impl LoadedSpec {
    /// The run's name: the spec's `name`, else the file's stem.
    pub fn name(&self) -> String {
        self.spec.name.clone().unwrap_or_else(|| {
            self.file.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "run".into())
        })
    }
}

/// Reads and parses a spec file.
pub fn load_spec(path: impl AsRef<Path>) -> Result<LoadedSpec, SpecError> {
    let path = path.as_ref();
    let source = std::fs::read_to_string(path).map_err(|source| SpecError::Io { path: path.to_path_buf(), source })?;
    parse_spec(source, path)
}

/// Parses spec text; `file` names it in errors.
///
/// `Option` fields may be written without `Some(...)` (RON's `implicit_some`). Plugins are
/// written in typetag's externally tagged form, `{"Name": (field: value, ...)}`.
pub fn parse_spec(source: String, file: impl AsRef<Path>) -> Result<LoadedSpec, SpecError> {
    let file = file.as_ref().to_path_buf();
    let options = ron::Options::default().with_default_extension(Extensions::IMPLICIT_SOME);
    let spanned = |e: ron::error::SpannedError, field: String| SpecError::Parse {
        file: file.clone(),
        location: Location { line: e.span.start.line, column: e.span.start.col },
        field,
        message: e.code.to_string(),
    };
    let mut de = ron::Deserializer::from_str_with_options(&source, &options).map_err(|e| spanned(e, String::new()))?;
    let parsed: Result<NetworkSpec, _> = serde_path_to_error::deserialize(&mut de);
    let spec = match parsed {
        Ok(spec) => spec,
        Err(e) => {
            let field = e.path().to_string();
            let inner = e.into_inner();
            return Err(spanned(de.span_error(inner), field));
        }
    };
    if let Err(e) = de.end() {
        return Err(spanned(de.span_error(e), String::new()));
    }
    Ok(LoadedSpec { spec, file, source })
}
