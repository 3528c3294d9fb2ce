//! Paths into a spec's value tree, and the edit of the text they name.
//!
//! `templates.quadrotor.observer.RangeObserver.gamma`: a dot between segments; a field of a
//! struct, a key of a map (quotes left out) and the name of a plugin or an enum variant are all
//! written as a segment (`sign.Tanh` is the slope inside `Tanh(1000.0)`). `[uav2]` picks the
//! item of a list whose `name` (or, for groups, `prefix`) is `uav2`, `[3]` the item or
//! component of that index, `[*]` every item, and `.*` every key of a map
//! (`templates.*.observer.RangeObserver.gamma`); both are expanded before a sweep runs.
//! A field that a struct does not write is inserted, so that defaults can be varied; the loader
//! then says whether the field exists.

use std::fmt;
use std::ops::Range;

use super::ron_tree::{Kind, Node, parse_tree};

/// One step of a path.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Segment {
    /// A struct field, a map key, or a plugin's or variant's name.
    Key(String),
    /// The item of a list (or component of a tuple) at this index.
    Index(usize),
    /// The item of a list whose `name` or `prefix` is this.
    Named(String),
    /// Every named item of a list.
    All,
}

/// A path into a spec, as written in a sweep file.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SpecPath {
    /// The segments.
    pub segments: Vec<Segment>,
}

/// A path that cannot be read or does not name a value of the spec.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("`{path}`: {message}")]
pub struct PathError {
    /// The path as written.
    pub path: String,
    /// What is wrong, with the valid choices.
    pub message: String,
}

impl fmt::Display for SpecPath {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (k, s) in self.segments.iter().enumerate() {
            match s {
                Segment::Key(key) if k == 0 => write!(f, "{key}")?,
                Segment::Key(key) => write!(f, ".{key}")?,
                Segment::Index(i) => write!(f, "[{i}]")?,
                Segment::Named(n) => write!(f, "[{n}]")?,
                Segment::All if matches!(self.segments.get(k.wrapping_sub(1)), Some(Segment::Key(_))) || k == 0 => {
                    write!(f, "{}*", if k == 0 { "" } else { "." })?
                }
                Segment::All => write!(f, "[*]")?,
            }
        }
        Ok(())
    }
}

impl SpecPath {
    /// Reads a path (`agents[uav2].initial.position[0]`).
    pub fn parse(text: &str) -> Result<SpecPath, PathError> {
        let error = |message: &str| PathError { path: text.to_string(), message: message.to_string() };
        let mut segments = Vec::new();
        let mut rest = text.trim();
        if rest.is_empty() {
            return Err(error("is empty"));
        }
        let mut first = true;
        while !rest.is_empty() {
            if let Some(r) = rest.strip_prefix('[') {
                let end = r.find(']').ok_or_else(|| error("has a `[` without its `]`"))?;
                let inner = r[..end].trim();
                segments.push(match inner {
                    "" => return Err(error("has an empty `[]`; write an index, a name or `*`")),
                    "*" => Segment::All,
                    _ => match inner.parse::<usize>() {
                        Ok(i) => Segment::Index(i),
                        Err(_) => Segment::Named(inner.trim_matches('"').to_string()),
                    },
                });
                rest = &r[end + 1..];
            } else {
                let r = if first { rest } else { rest.strip_prefix('.').ok_or_else(|| error("expects `.` or `[`"))? };
                let end = r.find(['.', '[']).unwrap_or(r.len());
                let key = r[..end].trim();
                if key.is_empty() {
                    return Err(error("has an empty segment"));
                }
                segments.push(match key.parse::<usize>() {
                    Ok(i) => Segment::Index(i),
                    Err(_) if key == "*" => Segment::All,
                    Err(_) => Segment::Key(key.trim_matches('"').to_string()),
                });
                rest = &r[end..];
            }
            first = false;
        }
        Ok(SpecPath { segments })
    }

    fn error(&self, message: impl Into<String>) -> PathError {
        PathError { path: self.to_string(), message: message.into() }
    }

    /// Whether the path is the spec's top-level `seed`.
    pub fn is_seed(&self) -> bool {
        matches!(self.segments.as_slice(), [Segment::Key(k)] if k == "seed")
    }

    /// Whether this path, which may hold `*`, stands for `other` (a path it expands to).
    pub fn covers(&self, other: &SpecPath) -> bool {
        self.segments.len() == other.segments.len()
            && self.segments.iter().zip(&other.segments).all(|(a, b)| a == b || *a == Segment::All)
    }

    /// Whether the path has a `[*]`.
    pub fn has_wildcard(&self) -> bool {
        self.segments.contains(&Segment::All)
    }

    /// The paths a `[*]` stands for in this text (the path itself if it has none).
    pub fn expand(&self, text: &str) -> Result<Vec<SpecPath>, PathError> {
        let Some(k) = self.segments.iter().position(|s| *s == Segment::All) else {
            return Ok(vec![self.clone()]);
        };
        let root = parse_tree(text).map_err(|e| self.error(format!("the spec cannot be read: {e}")))?;
        let head = SpecPath { segments: self.segments[..k].to_vec() };
        let Found::Value(list) = head.find(&root, text)? else {
            return Err(self.error(format!("`{head}` is not written in the spec")));
        };
        if let Kind::Map(entries) = &list.kind {
            let mut out = Vec::new();
            for (key, _) in entries {
                let mut segments = self.segments.clone();
                segments[k] = Segment::Key(key.scalar_text(text).unwrap_or_default().to_string());
                out.extend(SpecPath { segments }.expand(text)?);
            }
            return Ok(out);
        }
        let Kind::List(items) = &list.kind else {
            return Err(self.error(format!("`*` needs a list or a map, and `{head}` is neither")));
        };
        let mut out = Vec::new();
        for (i, item) in items.iter().enumerate() {
            let name = item.field("name").or_else(|| item.field("prefix")).and_then(|n| n.scalar_text(text));
            let mut segments = self.segments.clone();
            segments[k] = name.map(|n| Segment::Named(n.to_string())).unwrap_or(Segment::Index(i));
            out.extend(SpecPath { segments }.expand(text)?);
        }
        Ok(out)
    }

    /// The value the path names in this text, if it is written there.
    pub fn value<'n>(&self, root: &'n Node, text: &str) -> Result<Option<&'n Node>, PathError> {
        Ok(match self.find(root, text)? {
            Found::Value(n) => Some(n),
            Found::Missing { .. } => None,
        })
    }

    /// Writes `value` (RON text) where the path points: in place of the value written there,
    /// or as a new field of the innermost struct the path reaches. `value` gets the value
    /// written there now, if any (to choose brackets or to offset it).
    pub fn edit(
        &self,
        text: &str,
        value: impl FnOnce(Option<&Node>) -> Result<String, PathError>,
    ) -> Result<String, PathError> {
        let root = parse_tree(text).map_err(|e| self.error(format!("the spec cannot be read: {e}")))?;
        let (range, replacement) = match self.find(&root, text)? {
            Found::Value(node) => (node.span.clone(), value(Some(node))?),
            Found::Missing { open, fields } => {
                let mut inner = value(None)?;
                for f in fields.iter().skip(1).rev() {
                    inner = format!("({f}: {inner})");
                }
                (open..open, format!("{}: {inner}, ", fields[0]))
            }
        };
        let mut out = String::with_capacity(text.len() + replacement.len());
        out.push_str(&text[..range.start]);
        out.push_str(&replacement);
        out.push_str(&text[range.end..]);
        Ok(out)
    }

    fn find<'n>(&self, root: &'n Node, text: &str) -> Result<Found<'n>, PathError> {
        let mut node = root;
        let mut segs = self.segments.iter().enumerate().peekable();
        while let Some((k, seg)) = segs.next() {
            let at = || SpecPath { segments: self.segments[..k].to_vec() }.to_string();
            let next = match (seg, &node.kind) {
                (Segment::Key(key), Kind::Struct { name, fields, open }) => {
                    if name.as_deref() == Some(key.as_str()) {
                        Some(node)
                    } else if let Some((_, _, v)) = fields.iter().find(|(n, ..)| n == key) {
                        Some(v)
                    } else {
                        let rest: Result<Vec<String>, PathError> = self.segments[k..]
                            .iter()
                            .map(|s| match s {
                                Segment::Key(f) => Ok(f.clone()),
                                _ => Err(self.error(format!("`{}` is not written in the spec", at_key(&at(), key)))),
                            })
                            .collect();
                        return Ok(Found::Missing { open: *open, fields: rest? });
                    }
                }
                (Segment::Key(key), Kind::Map(entries)) => {
                    let hit = entries.iter().find(|(k, _)| k.scalar_text(text) == Some(key.as_str()));
                    match hit {
                        Some((_, v)) => Some(v),
                        None => {
                            let keys: Vec<String> = entries
                                .iter()
                                .filter_map(|(k, _)| k.scalar_text(text))
                                .map(|k| format!("`{k}`"))
                                .collect();
                            return Err(self.error(format!(
                                "`{}` has no key `{key}`; its keys are {}",
                                at(),
                                if keys.is_empty() { "none".into() } else { keys.join(", ") }
                            )));
                        }
                    }
                }
                (Segment::Key(key), Kind::Tuple { name: Some(name), items }) if name == key => {
                    // `sign.Tanh` names the value inside a one-item variant
                    match (items.len(), segs.peek()) {
                        (1, None) => Some(&items[0]),
                        _ => Some(node),
                    }
                }
                (Segment::Index(i), Kind::Tuple { items, .. } | Kind::List(items)) => match items.get(*i) {
                    Some(v) => Some(v),
                    None => {
                        return Err(self.error(format!("`{}` has {} items; [{i}] is not one", at(), items.len())));
                    }
                },
                (Segment::Named(want), Kind::List(items)) => {
                    let name_of =
                        |n: &'n Node| n.field("name").or_else(|| n.field("prefix")).and_then(|v| v.scalar_text(text));
                    match items.iter().find(|n| name_of(n) == Some(want.as_str())) {
                        Some(v) => Some(v),
                        None => {
                            let names: Vec<String> =
                                items.iter().filter_map(name_of).map(|n| format!("`{n}`")).collect();
                            return Err(self.error(format!(
                                "`{}` has no item named `{want}` (only items written in the spec can be varied; agents of a group through the group); the names are {}",
                                at(),
                                if names.is_empty() { "none".into() } else { names.join(", ") }
                            )));
                        }
                    }
                }
                (Segment::All, _) => return Err(self.error("`[*]` must be expanded first")),
                _ => None,
            };
            match next {
                Some(n) => node = n,
                None => {
                    let what = match &node.kind {
                        Kind::Scalar => format!("the value `{}`", &text[node.span.clone()]),
                        Kind::Struct { .. } => "a struct".into(),
                        Kind::Tuple { .. } => "a tuple".into(),
                        Kind::List(_) => "a list".into(),
                        Kind::Map(_) => "a map".into(),
                    };
                    let step = SpecPath { segments: vec![seg.clone()] }.to_string();
                    let hint = match (seg, &node.kind) {
                        (Segment::Key(key), Kind::List(items)) => list_hint(&at(), key, items, text),
                        _ => String::new(),
                    };
                    return Err(self.error(format!("`{}` is {what}, which has no `{step}`{hint}", at())));
                }
            }
        }
        Ok(Found::Value(node))
    }
}

/// What to write to reach `key` inside a list's items: `[k]` for the items that hold it (by
/// name when they have one), or `[0]` and `[*]`.
fn list_hint(at: &str, key: &str, items: &[Node], text: &str) -> String {
    let holds = |n: &Node| match &n.kind {
        Kind::Map(entries) => entries.iter().any(|(k, _)| k.scalar_text(text) == Some(key)),
        Kind::Struct { name, fields, .. } => name.as_deref() == Some(key) || fields.iter().any(|(f, ..)| f == key),
        Kind::Tuple { name, .. } => name.as_deref() == Some(key),
        _ => false,
    };
    let pick = |i: usize, n: &Node| {
        let name = n.field("name").or_else(|| n.field("prefix")).and_then(|v| v.scalar_text(text));
        format!("`{at}[{}].{key}`", name.map(str::to_string).unwrap_or_else(|| i.to_string()))
    };
    let with: Vec<String> = items.iter().enumerate().filter(|(_, n)| holds(n)).map(|(i, n)| pick(i, n)).collect();
    match with.as_slice() {
        [] if items.is_empty() => "; the list is empty".into(),
        [] => format!(
            "; pick an item first: `{at}[0].{key}` is in the first item, `{at}[*].{key}` in every item (none of its {} items holds `{key}`)",
            items.len()
        ),
        [one] => format!("; pick the item first: {one}, or `{at}[*].{key}` for every item"),
        many => format!("; pick an item first: {} (or `{at}[*].{key}` for every item)", many.join(", ")),
    }
}

fn at_key(at: &str, key: &str) -> String {
    if at.is_empty() { key.to_string() } else { format!("{at}.{key}") }
}

enum Found<'n> {
    Value(&'n Node),
    /// Fields to insert, outermost first, just after the struct's `(` at `open`.
    Missing {
        open: usize,
        fields: Vec<String>,
    },
}

/// The span of the value a path names, for messages (`None` if it is not written).
pub fn span_of(path: &SpecPath, text: &str) -> Option<Range<usize>> {
    let root = parse_tree(text).ok()?;
    path.value(&root, text).ok().flatten().map(|n| n.span.clone())
}

#[cfg(test)]
mod tests {
    use super::*;

    const SPEC: &str = r#"(
    templates: {"quadrotor": (observer: {"RangeObserver": (alpha: 5.0, gamma: 5.0, sign: Tanh(1000.0))})},
    agents: [
        (name: "uav1", initial: (position: (-1.0, 1.5, 7.0))),
        (name: "uav2"),
    ],
    groups: [(prefix: "q", count: 3)],
)"#;

    fn set(path: &str, value: &str) -> Result<String, PathError> {
        SpecPath::parse(path)?.edit(SPEC, |_| Ok(value.to_string()))
    }

    #[test]
    fn edits_values_in_place_and_inserts_missing_fields() {
        let t = set("templates.quadrotor.observer.RangeObserver.gamma", "2.5").unwrap();
        assert!(t.contains("(alpha: 5.0, gamma: 2.5, sign"), "{t}");
        let t = set("templates.quadrotor.observer.RangeObserver.sign.Tanh", "50.0").unwrap();
        assert!(t.contains("sign: Tanh(50.0))"), "{t}");
        let t = set("agents[uav1].initial.position[2]", "9.0").unwrap();
        assert!(t.contains("(-1.0, 1.5, 9.0)"), "{t}");
        let t = set("agents[uav2].initial.euler", "(0.1, 0.0, 0.0)").unwrap();
        assert!(t.contains(r#"(initial: (euler: (0.1, 0.0, 0.0)), name: "uav2")"#), "{t}");
        let t = set("groups[q].count", "7").unwrap();
        assert!(t.contains("count: 7"), "{t}");
        let t = set("seed", "42").unwrap();
        assert!(t.starts_with("(seed: 42, \n"), "{t}");
    }

    #[test]
    fn a_path_that_names_nothing_says_what_is_there() {
        let e = set("agents[uav9].initial.position", "0").unwrap_err();
        assert!(e.message.contains("no item named `uav9`") && e.message.contains("`uav1`, `uav2`"), "{e}");
        let e = set("templates.hexarotor.plant", "0").unwrap_err();
        assert_eq!(e.message, "`templates` has no key `hexarotor`; its keys are `quadrotor`");
        let e = set("agents[uav1].initial.position[3]", "0").unwrap_err();
        assert!(e.message.contains("has 3 items"), "{e}");
        let e = set("agents.initial", "0").unwrap_err();
        assert!(e.message.contains("`agents[uav1].initial`, or `agents[*].initial`"), "{e}");
        let e = set("agents.plant", "0").unwrap_err();
        assert!(e.message.contains("`agents[0].plant` is in the first item"), "{e}");
        let e = set("agents[uav1].name.first", "0").unwrap_err();
        assert!(e.message.contains("is the value `\"uav1\"`"), "{e}");
        assert!(SpecPath::parse("agents[uav1").is_err());
        let all = SpecPath::parse("agents[*].initial.position").unwrap().expand(SPEC).unwrap();
        let names: Vec<String> = all.iter().map(|p| p.to_string()).collect();
        assert_eq!(names, ["agents[uav1].initial.position", "agents[uav2].initial.position"]);
        let keys = SpecPath::parse("templates.*.observer").unwrap();
        assert_eq!(keys.to_string(), "templates.*.observer");
        let names: Vec<String> = keys.expand(SPEC).unwrap().iter().map(|p| p.to_string()).collect();
        assert_eq!(names, ["templates.quadrotor.observer"]);
    }
}
