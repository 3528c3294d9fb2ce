//! A base spec's text and the texts of the files it includes, edited by paths.

use std::path::{Path, PathBuf};

use super::path::{PathError, Segment, SpecPath};
use super::ron_tree::{Kind, Node, parse_tree};
use super::value::Value;
use crate::error::{Location, SpecError};
use crate::spec::{LoadedSpec, Locator, parse_spec_with, read_spec_text, text_error};

/// A spec's text with its included files, as a sweep edits them.
#[derive(Clone, Debug)]
pub struct SpecTexts {
    /// The spec file.
    pub file: PathBuf,
    /// Its text.
    pub text: String,
    /// The included files (as named in `include`, the path, the text).
    pub included: Vec<(String, PathBuf, String)>,
}

impl SpecTexts {
    /// Reads a spec and the files it includes.
    pub fn read(file: &Path) -> Result<SpecTexts, SpecError> {
        let text = read_spec_text(file).map_err(|e| text_error(file, e))?;
        Ok(Self::from_text(text, file))
    }

    /// A spec's text as if read from `file` (its includes are read relative to `file`'s
    /// folder, and its errors name `file`).
    pub fn from_text(text: String, file: &Path) -> SpecTexts {
        let mut included = Vec::new();
        if let Ok(root) = parse_tree(&text)
            && let Some(Node { kind: Kind::List(items), .. }) = root.field("include")
        {
            let dir = file.parent().map(Path::to_path_buf).unwrap_or_default();
            for item in items {
                if let Some(name) = item.scalar_text(&text) {
                    let path = dir.join(name);
                    if let Ok(t) = read_spec_text(&path) {
                        included.push((name.to_string(), path, t));
                    }
                }
            }
        }
        SpecTexts { file: file.to_path_buf(), text, included }
    }

    /// The text a path lives in: the spec's, or for a template or reference that an included
    /// file defines, that file's (index + 1; 0 is the spec).
    fn owner(&self, path: &SpecPath) -> usize {
        let in_text = |t: &str| parse_tree(t).ok().is_some_and(|root| path_prefix_written(path, &root, t));
        if in_text(&self.text) {
            return 0;
        }
        match path.segments.first() {
            Some(super::path::Segment::Key(k)) if k == "templates" || k == "references" => {
                self.included.iter().position(|(_, _, t)| in_text(t)).map(|k| k + 1).unwrap_or(0)
            }
            _ => 0,
        }
    }

    fn text_mut(&mut self, k: usize) -> &mut String {
        if k == 0 { &mut self.text } else { &mut self.included[k - 1].2 }
    }

    fn text_of(&self, k: usize) -> &str {
        if k == 0 { &self.text } else { &self.included[k - 1].2 }
    }

    /// Writes `value` at `path`.
    pub fn set(&mut self, path: &SpecPath, value: &Value) -> Result<(), PathError> {
        let k = self.owner(path);
        let edited = path.edit(self.text_of(k), |old| Ok(value.to_ron(old)))?;
        *self.text_mut(k) = edited;
        Ok(())
    }

    /// The numbers written at `path` (`None` if nothing is written there).
    pub fn numbers(&self, path: &SpecPath) -> Result<Option<Vec<f64>>, PathError> {
        let text = self.text_of(self.owner(path));
        let root = parse_tree(text).map_err(|e| PathError { path: path.to_string(), message: e.to_string() })?;
        match path.value(&root, text)? {
            None => Ok(None),
            Some(node) => node.numbers(text).map(Some).ok_or_else(|| PathError {
                path: path.to_string(),
                message: format!("is `{}`, not a number or a tuple of numbers", &text[node.span.clone()]),
            }),
        }
    }

    /// Checks that a value may be written at `path`: it names a value written in the text,
    /// or a field that the text leaves out and the spec's types know
    /// ([`known_fields`](super::known_fields)); a misspelt field is an error listing the names
    /// its type knows, so that it is never inserted.
    pub fn check_known(&self, path: &SpecPath) -> Result<(), PathError> {
        let text = self.text_of(self.owner(path));
        let root = parse_tree(text).map_err(|e| PathError { path: path.to_string(), message: e.to_string() })?;
        if path.value(&root, text)?.is_some() {
            return Ok(());
        }
        super::known_fields::check(path).map_err(|message| PathError {
            path: path.to_string(),
            message: format!("{message} (the spec does not write it, so it would be inserted)"),
        })
    }

    /// Of a run's writes, the last whose value (in the edited texts) holds `location` of
    /// `file`: the value an error at that place points into.
    pub fn written_at<'w>(
        &self,
        writes: &'w [(SpecPath, Value)],
        file: &Path,
        location: Location,
    ) -> Option<&'w SpecPath> {
        writes.iter().rev().map(|(p, _)| p).find(|p| {
            let k = self.owner(p);
            let own = if k == 0 { &self.file } else { &self.included[k - 1].1 };
            if own != file {
                return false;
            }
            let text = self.text_of(k);
            let Some(span) = super::path::span_of(p, text) else { return false };
            // from the field's name (where the loader points at a value it refuses) to the value's end
            let start = field_name_start(p, text).unwrap_or(span.start);
            let locator = Locator::new(text);
            let (a, b) = (locator.location(start), locator.location(span.end));
            let key = |l: &Location| (l.line, l.column);
            key(&a) <= key(&location) && key(&location) <= key(&b)
        })
    }

    /// The paths `[*]` stands for.
    pub fn expand(&self, path: &SpecPath) -> Result<Vec<SpecPath>, PathError> {
        path.expand(self.text_of(self.owner(path)))
    }

    /// Loads the edited spec as the loader reads a file (includes from the edited texts).
    pub fn load(&self) -> Result<LoadedSpec, SpecError> {
        parse_spec_with(self.text.clone(), &self.file, &|p: &Path| match self
            .included
            .iter()
            .find(|(_, path, _)| path == p)
        {
            Some((_, _, t)) => Ok(t.clone()),
            None => read_spec_text(p),
        })
    }
}

/// Where the field name of the struct field a path ends in is written (`gamma` of
/// `RangeObserver.gamma`), if it ends in one.
fn field_name_start(path: &SpecPath, text: &str) -> Option<usize> {
    let (Segment::Key(key), parent) = path.segments.split_last()? else { return None };
    let root = parse_tree(text).ok()?;
    let parent = SpecPath { segments: parent.to_vec() };
    match &parent.value(&root, text).ok()??.kind {
        Kind::Struct { fields, .. } => fields.iter().find(|(n, ..)| n == key).map(|(_, span, _)| span.start),
        _ => None,
    }
}

/// Whether the first two segments of a path (`templates.quadrotor`) are written in a text.
fn path_prefix_written(path: &SpecPath, root: &Node, text: &str) -> bool {
    let head = SpecPath { segments: path.segments.iter().take(2).cloned().collect() };
    matches!(head.value(root, text), Ok(Some(_)))
}
