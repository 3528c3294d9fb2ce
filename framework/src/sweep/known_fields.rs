//! Whether the spec's types know a path that the spec's text does not write.
//!
//! A sweep inserts a field that a struct leaves at its default (`time.integrator`,
//! `agents[uav2].initial.euler`), so that defaults can be varied. A misspelt field
//! (`RangeObserver.gama`) would be inserted too, and the loader would then report it against the
//! base spec. So before anything is inserted, the path is walked through the JSON schema of
//! the spec's types: [`NetworkSpec`]'s (schemars), and for a plugin named in the path, the
//! schema the plugin registered ([`crate::registry::PluginInfo::schema`]). A name that the
//! type at that level does not have is an error that lists the names it has; where the schema
//! says nothing definite (a value of any shape), the path is accepted and the loader decides.

use serde_json::{Value as Json, json};

use super::path::{Segment, SpecPath};
use crate::registry::PluginInfo;
use crate::spec::NetworkSpec;

/// A schema with the definitions its `$ref`s point into (a plugin's schema has its own).
#[derive(Clone)]
struct Typed {
    schema: Json,
    defs: Json,
}

/// What one segment of a path reaches in a type.
enum Step {
    /// The types it may be (several when the type is a union, or plugins share a name).
    Next(Vec<Typed>),
    /// The schema does not say (any value): the rest of the path is not checked.
    Open,
    /// The type has no such name; what it has, in words.
    Missing(String),
}

/// Checks that the spec's types know `path`: `Ok` if they do (or cannot say), else what the
/// type at the first unknown segment has (`RangeObserver has no field `gama`; its fields are
/// `alpha`, `gamma`, ...`).
pub fn check(path: &SpecPath) -> Result<(), String> {
    let root = schemars::schema_for!(NetworkSpec).as_value().clone();
    let defs = root.get("$defs").cloned().unwrap_or_default();
    let mut here = vec![Typed { schema: root, defs }];
    for (k, seg) in path.segments.iter().enumerate() {
        let at = SpecPath { segments: path.segments[..k].to_vec() }.to_string();
        let at = if at.is_empty() { "the spec".to_string() } else { format!("`{at}`") };
        match step(&here, seg) {
            Step::Next(next) => here = next,
            Step::Open => return Ok(()),
            Step::Missing(what) => return Err(format!("{at} {what}")),
        }
    }
    Ok(())
}

/// The concrete alternatives of a schema: `$ref`s followed, `anyOf`/`oneOf`/`allOf` opened.
fn alternatives(t: &Typed, out: &mut Vec<Typed>, depth: usize) {
    if depth > 16 {
        return;
    }
    if let Some(r) = t.schema.get("$ref").and_then(Json::as_str) {
        let name = r.rsplit('/').next().unwrap_or("");
        if let Some(def) = t.defs.get(name) {
            alternatives(&Typed { schema: def.clone(), defs: t.defs.clone() }, out, depth + 1);
        } else {
            out.push(Typed { schema: json!({}), defs: t.defs.clone() });
        }
        return;
    }
    let mut opened = false;
    for key in ["anyOf", "oneOf", "allOf"] {
        if let Some(list) = t.schema.get(key).and_then(Json::as_array) {
            opened = true;
            for s in list {
                alternatives(&Typed { schema: s.clone(), defs: t.defs.clone() }, out, depth + 1);
            }
        }
    }
    // a struct with `properties` besides its `allOf` (serde's flatten) keeps them
    if !opened || t.schema.get("properties").is_some() {
        out.push(t.clone());
    }
}

fn title(s: &Json) -> Option<&str> {
    s.get("title").and_then(Json::as_str)
}

fn types(s: &Json) -> Vec<&str> {
    match s.get("type") {
        Some(Json::String(t)) => vec![t.as_str()],
        Some(Json::Array(ts)) => ts.iter().filter_map(Json::as_str).collect(),
        _ => Vec::new(),
    }
}

/// Whether a schema says nothing of its value's shape (`{}` or `true`).
fn open(s: &Json) -> bool {
    s == &Json::Bool(true)
        || s.as_object().is_some_and(|o| {
            !["type", "properties", "items", "prefixItems", "enum", "const", "additionalProperties"]
                .iter()
                .any(|k| o.contains_key(*k))
                && title(s).is_none_or(|t| !t.starts_with("plugin"))
        })
}

/// The schemas of every registered plugin named `name` (a sensor and an edge sensor may share
/// one: `Noisy`).
fn plugins_named(name: &str) -> Vec<Typed> {
    inventory::iter::<PluginInfo>
        .into_iter()
        .filter(|p| p.name == name)
        .map(|p| {
            let schema = (p.schema)().as_value().clone();
            let defs = schema.get("$defs").cloned().unwrap_or_default();
            Typed { schema, defs }
        })
        .collect()
}

fn step(here: &[Typed], seg: &Segment) -> Step {
    let mut all = Vec::new();
    for t in here {
        alternatives(t, &mut all, 0);
    }
    let mut next = Vec::new();
    let mut fields: Vec<String> = Vec::new();
    let mut shapes: Vec<&str> = Vec::new();
    for t in &all {
        let s = &t.schema;
        if open(s) {
            return Step::Open;
        }
        let plugin = |defs: &Json| Typed { schema: json!({"title": "plugin"}), defs: defs.clone() };
        match (seg, title(s)) {
            (Segment::Key(name), Some("plugin")) => {
                let found = plugins_named(name);
                if found.is_empty() {
                    shapes.push("holds a plugin, and no plugin has that name");
                }
                next.extend(found);
                continue;
            }
            (Segment::Key(_), Some("plugin map")) => {
                next.push(plugin(&t.defs));
                continue;
            }
            (Segment::Index(_) | Segment::Named(_) | Segment::All, Some("plugin list")) => {
                next.push(plugin(&t.defs));
                continue;
            }
            _ => {}
        }
        match seg {
            Segment::Key(name) => {
                let props = s.get("properties").and_then(Json::as_object);
                if let Some(p) = props.and_then(|p| p.get(name)) {
                    next.push(Typed { schema: p.clone(), defs: t.defs.clone() });
                } else if let Some(extra) = s.get("additionalProperties").filter(|a| a.is_object()) {
                    next.push(Typed { schema: extra.clone(), defs: t.defs.clone() });
                } else if let Some(p) = props {
                    fields.extend(p.keys().cloned());
                } else {
                    shapes.push(shape(s));
                }
            }
            Segment::Index(i) => {
                if let Some(item) = s.get("prefixItems").and_then(|p| p.get(*i)).or_else(|| s.get("items")) {
                    next.push(Typed { schema: item.clone(), defs: t.defs.clone() });
                } else {
                    shapes.push(shape(s));
                }
            }
            Segment::Named(_) | Segment::All => match s.get("items") {
                Some(item) => next.push(Typed { schema: item.clone(), defs: t.defs.clone() }),
                None => shapes.push(shape(s)),
            },
        }
    }
    if !next.is_empty() {
        return Step::Next(next);
    }
    let step = SpecPath { segments: vec![seg.clone()] }.to_string();
    let step = step.trim_start_matches('.');
    if !fields.is_empty() {
        fields.sort();
        fields.dedup();
        let names: Vec<String> = fields.iter().map(|f| format!("`{f}`")).collect();
        return Step::Missing(format!(
            "has no field or variant `{step}`; the names its type knows are {}",
            names.join(", ")
        ));
    }
    shapes.sort();
    shapes.dedup();
    Step::Missing(format!(
        "{}, which has no `{step}`",
        if shapes.is_empty() { "is a value".into() } else { shapes.join(" or ") }
    ))
}

fn shape(s: &Json) -> &'static str {
    let t = types(s);
    if s.get("enum").is_some() || s.get("const").is_some() {
        "is a name (a unit variant)"
    } else if t.contains(&"array") {
        "is a list"
    } else if t.contains(&"number") || t.contains(&"integer") {
        "is a number"
    } else if t.contains(&"string") {
        "is a string"
    } else if t.contains(&"boolean") {
        "is `true` or `false`"
    } else {
        "is a value"
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn check_str(p: &str) -> Result<(), String> {
        check(&SpecPath::parse(p).unwrap())
    }

    #[test]
    fn fields_the_types_know_pass_and_others_list_what_is_there() {
        for ok in ["time.integrator", "time.step", "seed", "agents[uav2].initial.euler", "groups[q].count", "bounds"] {
            assert_eq!(check_str(ok), Ok(()), "{ok}");
        }
        let e = check_str("time.integrater").unwrap_err();
        assert!(e.starts_with("`time` has no field or variant `integrater`"), "{e}");
        assert!(e.contains("`integrator`") && e.contains("`step`") && e.contains("`duration`"), "{e}");
        let e = check_str("sed").unwrap_err();
        assert!(e.starts_with("the spec has no field or variant `sed`") && e.contains("`seed`"), "{e}");
        let e = check_str("time.step.x").unwrap_err();
        assert!(e.contains("is a number, which has no `x`"), "{e}");
    }
}
