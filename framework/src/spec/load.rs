//! Reading a spec file: RON text to a [`NetworkSpec`], with errors that say where.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use ron::extensions::Extensions;

use super::text::{TextError, read_spec_text, without_bom};
use super::{IncludedSpec, Locator, NetworkSpec};
use crate::error::{Location, SpecError};

/// A parsed spec with the text it came from (kept to point at places in later errors).
#[derive(Debug)]
pub struct LoadedSpec {
    /// The spec, with its includes merged and its groups expanded.
    pub spec: NetworkSpec,
    /// The file it was read from.
    pub file: PathBuf,
    /// Its text.
    pub source: String,
    /// The files it includes and their texts.
    pub included: Vec<(PathBuf, String)>,
    /// Where the templates, references and agents not written in `source` were written, by
    /// `"templates/name"`, `"references/name"` or `"agents/name"`.
    pub origin: BTreeMap<String, Origin>,
}

/// Where a part of a spec that is not in its own text was written.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Origin {
    /// In the included file of this index (of [`LoadedSpec::included`]).
    Included(usize),
    /// Made by the group of agents with this prefix.
    Group(String),
}

impl LoadedSpec {
    /// The run's name: the spec's `name`, else the file's stem.
    pub fn name(&self) -> String {
        self.spec.name.clone().unwrap_or_else(|| {
            self.file.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "run".into())
        })
    }

    /// The file and text in which to look for the place that `anchors` (`["templates",
    /// "\"quadrotor\""]`, `["agents", "\"q3\""]`, …) point at, and the anchors to look for there.
    pub fn text_of(&self, anchors: &[String]) -> (&Path, &str, Vec<String>) {
        let own = (self.file.as_path(), self.source.as_str(), anchors.to_vec());
        let [section, name, rest @ ..] = anchors else { return own };
        match self.origin.get(&format!("{section}/{}", name.trim_matches('"'))) {
            Some(Origin::Included(k)) => {
                let (path, text) = &self.included[*k];
                (path.as_path(), text.as_str(), anchors.to_vec())
            }
            Some(Origin::Group(prefix)) => {
                let mut at = vec!["groups".to_string(), format!("\"{prefix}\"")];
                at.extend(rest.iter().cloned());
                (self.file.as_path(), self.source.as_str(), at)
            }
            None => own,
        }
    }
}

/// The most agents one group may make (a typo such as `count: 1000000` is an error, not a
/// network that takes all memory to build).
pub const MAX_GROUP_SIZE: usize = 10_000;

/// Reads and parses a spec file.
pub fn load_spec(path: impl AsRef<Path>) -> Result<LoadedSpec, SpecError> {
    let path = path.as_ref();
    let source = read_spec_text(path).map_err(|e| text_error(path, e))?;
    parse_spec(source, path)
}

/// Parses spec text; `file` names it in errors, and included files are found next to it.
///
/// `Option` fields may be written without `Some(...)` (RON's `implicit_some`). Plugins are
/// written in typetag's externally tagged form, `{"Name": (field: value, ...)}`.
pub fn parse_spec(source: String, file: impl AsRef<Path>) -> Result<LoadedSpec, SpecError> {
    parse_spec_with(source, file, &|path: &Path| read_spec_text(path))
}

/// A [`TextError`] of a spec file as a [`SpecError`] (a bad byte is located).
pub fn text_error(path: &Path, e: TextError) -> SpecError {
    match e {
        TextError::NotUtf8 { location, byte } => SpecError::Parse {
            file: path.to_path_buf(),
            location,
            field: String::new(),
            message: format!("byte 0x{byte:02x} is not UTF-8 text; a spec is UTF-8"),
        },
        TextError::Io(source) => SpecError::Io { path: path.to_path_buf(), source },
        TextError::TooLarge => SpecError::Io { path: path.to_path_buf(), source: std::io::Error::other(e.to_string()) },
    }
}

/// As [`parse_spec`], with included files read by `read` (a sweep passes its edited texts).
pub fn parse_spec_with(
    source: String,
    file: impl AsRef<Path>,
    read: &dyn Fn(&Path) -> Result<String, TextError>,
) -> Result<LoadedSpec, SpecError> {
    let file = file.as_ref().to_path_buf();
    let source = without_bom(source);
    let mut spec: NetworkSpec = parse_ron(&source, &file)?;
    let mut included = Vec::new();
    let mut origin = BTreeMap::new();
    let dir = file.parent().map(Path::to_path_buf).unwrap_or_default();
    for (k, name) in std::mem::take(&mut spec.include).into_iter().enumerate() {
        let path = dir.join(&name);
        let text = read(&path).map_err(|e| match e {
            TextError::NotUtf8 { .. } => text_error(&path, e),
            e => SpecError::Invalid {
                file: file.clone(),
                field: format!("include[{k}]"),
                message: format!(
                    "cannot read `{name}` ({}, relative to the spec's folder; an absolute path works too): {e}",
                    path.display()
                ),
                location: Locator::new(&source).find(&["include", &format!("{name:?}")]),
            },
        })?;
        let part: IncludedSpec = parse_ron(&text, &path)?;
        let clash = |what: &str, key: &str| SpecError::Invalid {
            file: file.clone(),
            field: format!("include[{k}] ({name})"),
            message: format!("defines the {what} `{key}`, which is defined already (give one of them another name)"),
            location: Locator::new(&source).find(&["include", &format!("{name:?}")]),
        };
        for (key, t) in part.templates {
            if spec.templates.contains_key(&key) {
                return Err(clash("template", &key));
            }
            origin.insert(format!("templates/{key}"), Origin::Included(included.len()));
            spec.templates.insert(key, t);
        }
        for (key, r) in part.references {
            if spec.references.contains_key(&key) {
                return Err(clash("reference", &key));
            }
            origin.insert(format!("references/{key}"), Origin::Included(included.len()));
            spec.references.insert(key, r);
        }
        included.push((path, text));
    }
    for (g, group) in std::mem::take(&mut spec.groups).into_iter().enumerate() {
        let group_error = |field: &str, message: String| SpecError::Invalid {
            file: file.clone(),
            field: format!("groups[{g}].{field}"),
            message,
            location: Locator::new(&source).find(&["groups", &format!("{:?}", group.prefix), field]),
        };
        if group.count > MAX_GROUP_SIZE {
            return Err(group_error(
                "count",
                format!("is {}; a group holds at most {MAX_GROUP_SIZE} agents", group.count),
            ));
        }
        if group.count == 0 {
            return Err(group_error("count", "is 0; a group holds at least one agent (or remove it)".into()));
        }
        if group.first_index.checked_add(group.count).is_none() {
            return Err(group_error(
                "first_index",
                format!(
                    "is {}; with {} agents their numbers would pass {}",
                    group.first_index,
                    group.count,
                    usize::MAX
                ),
            ));
        }
        if let Err(message) = group.layout.check() {
            return Err(group_error("layout", message));
        }
        if !group.initial.is_finite() {
            return Err(group_error("initial", "must hold finite numbers only (no NaN or inf)".into()));
        }
        for agent in group.expand() {
            origin.insert(format!("agents/{}", agent.name), Origin::Group(group.prefix.clone()));
            spec.agents.push(agent);
        }
    }
    Ok(LoadedSpec { spec, file, source, included, origin })
}

fn parse_ron<T: serde::de::DeserializeOwned>(source: &str, file: &Path) -> Result<T, SpecError> {
    let file = file.to_path_buf();
    let options = ron::Options::default().with_default_extension(Extensions::IMPLICIT_SOME);
    let spanned = |e: ron::error::SpannedError, field: String| {
        let message = e.code.to_string();
        let message = if matches!(e.code, ron::Error::ExceededRecursionLimit)
            || message.starts_with("Exceeded recursion limit")
        {
            "brackets nest deeper than any spec needs (at most 128 levels are read; a spec needs about 10)".to_string()
        } else {
            message
        };
        SpecError::Parse {
            file: file.clone(),
            location: Location { line: e.span.start.line, column: e.span.start.col },
            field: shortened(field),
            message,
        }
    };
    let mut de = ron::Deserializer::from_str_with_options(source, &options).map_err(|e| spanned(e, String::new()))?;
    let parsed: Result<T, _> = serde_path_to_error::deserialize(&mut de);
    let value = match parsed {
        Ok(value) => value,
        Err(e) => {
            let field = e.path().to_string();
            let inner = e.into_inner();
            return Err(spanned(de.span_error(inner), field));
        }
    };
    if let Err(e) = de.end() {
        return Err(spanned(de.span_error(e), String::new()));
    }
    Ok(value)
}

/// A field path of at most 200 characters (a 10^5-deep nesting gives one of 300 KB), without
/// the `?` serde writes for a field it had not named yet.
fn shortened(field: String) -> String {
    const MAX: usize = 200;
    let field = match field.strip_suffix('?') {
        Some(head) => head.trim_end_matches('.').to_string(),
        None => field,
    };
    if field.chars().count() <= MAX {
        return field;
    }
    let head: String = field.chars().take(MAX).collect();
    format!("{head}…")
}
