//! The spec language's own reference: every type a spec file may hold, described from the JSON
//! schema of [`NetworkSpec`] (derived by schemars from the spec types and their doc comments),
//! for `cohort list-plugins --markdown` and `docs/spec-reference.md`.

use crate::registry::{Param, fields_of, type_name};
use crate::spec::NetworkSpec;

/// One type of the spec language (the spec file itself, `time`, a group's `layout`, …),
/// described from its JSON schema.
#[derive(Clone, Debug)]
pub struct SpecType {
    /// The Rust type's name (`TimeSpec`), which the fields' types name.
    pub name: String,
    /// What it is.
    pub summary: String,
    /// A struct's fields.
    pub params: Vec<Param>,
    /// An enum's variants: name, what it is, and its fields (none for a unit variant; one
    /// unnamed field, named `0`, for a newtype or tuple variant).
    pub variants: Vec<(String, String, Vec<Param>)>,
}

/// The spec language, from the schema of [`NetworkSpec`] (derived by schemars from
/// the spec types and their doc comments): the spec file first, then every type it uses, in the
/// order they are first named.
pub fn spec_language() -> Vec<SpecType> {
    let schema = schemars::schema_for!(NetworkSpec);
    let root = schema.as_value().clone();
    let defs = root.get("$defs").cloned().unwrap_or_default();
    let mut out = vec![spec_type("NetworkSpec", &root, &defs)];
    let mut queue: Vec<String> = Vec::new();
    collect_refs(&root, &mut queue);
    walk(&mut out, &mut queue, &defs);
    // the graphs the schedules take (their own schema: a schedule is a plugin)
    let graph = schemars::schema_for!(crate::graph::GraphSpec);
    let graph = graph.as_value().clone();
    let graph_defs = graph.get("$defs").cloned().unwrap_or_default();
    out.push(spec_type("GraphSpec", &graph, &graph_defs));
    let mut queue = Vec::new();
    collect_refs(&graph, &mut queue);
    walk(&mut out, &mut queue, &graph_defs);
    out
}

/// The types a plugin's fields name that its field table cannot show whole: structs (a
/// `Noisy` sensor's `SignalNoise`) and enums with fields in their variants (its `NoiseModel`),
/// in the order they are first named. Enums of bare names or single values are written out
/// in the field's type already (`Desired | Value(number)`).
pub fn plugin_types(plugin: &crate::registry::Described) -> Vec<SpecType> {
    let schema = (plugin.schema)();
    let root = schema.as_value();
    let defs = root.get("$defs").cloned().unwrap_or_default();
    let mut queue = Vec::new();
    collect_refs(root, &mut queue);
    let mut all = Vec::new();
    walk(&mut all, &mut queue, &defs);
    all.retain(|t| {
        !t.params.is_empty() || t.variants.iter().any(|(_, _, fields)| fields.iter().any(|f| f.name != "0"))
    });
    all
}

/// Appends the types named in `queue` (and those they name, in turn) to `out`.
fn walk(out: &mut Vec<SpecType>, queue: &mut Vec<String>, defs: &serde_json::Value) {
    let mut k = 0;
    while k < queue.len() {
        let name = queue[k].clone();
        if let Some(def) = defs.get(&name) {
            out.push(spec_type(&name, def, defs));
            collect_refs(def, queue);
        }
        k += 1;
    }
}

/// A field's type in the language reference: a spec type by its name (which the reference
/// links), anything else as for plugins.
fn language_type(v: &serde_json::Value, defs: &serde_json::Value) -> String {
    let name_of = |r: &serde_json::Value| {
        r.get("$ref").and_then(|r| r.as_str()).and_then(|r| r.rsplit('/').next()).map(String::from)
    };
    if let Some(n) = name_of(v) {
        return n;
    }
    if let Some(any) = v.get("anyOf").and_then(|a| a.as_array())
        && any.len() == 2
        && any.iter().any(|s| s.get("type") == Some(&"null".into()))
        && let Some(n) = any.iter().find_map(name_of)
    {
        return n;
    }
    if v.get("type") == Some(&"array".into())
        && let Some(n) = v.get("items").and_then(name_of)
    {
        return format!("[{n}]");
    }
    type_name(v, defs)
}

/// The `$defs` names a schema refers to, in order, appended to `found` once each.
fn collect_refs(v: &serde_json::Value, found: &mut Vec<String>) {
    match v {
        serde_json::Value::Object(map) => {
            for (key, inner) in map {
                if key == "$defs" {
                    continue;
                }
                if key == "$ref"
                    && let Some(name) = inner.as_str().and_then(|r| r.rsplit('/').next())
                    && !found.iter().any(|f| f == name)
                {
                    found.push(name.to_string());
                }
                collect_refs(inner, found);
            }
        }
        serde_json::Value::Array(items) => items.iter().for_each(|i| collect_refs(i, found)),
        _ => {}
    }
}

fn spec_type(name: &str, v: &serde_json::Value, defs: &serde_json::Value) -> SpecType {
    let summary = v.get("description").and_then(|d| d.as_str()).unwrap_or("").replace('\n', " ");
    let mut variants = Vec::new();
    for c in v.get("enum").and_then(|e| e.as_array()).into_iter().flatten().filter_map(|c| c.as_str()) {
        variants.push((c.to_string(), String::new(), Vec::new()));
    }
    for var in v.get("oneOf").or_else(|| v.get("anyOf")).and_then(|o| o.as_array()).into_iter().flatten() {
        let about = var.get("description").and_then(|d| d.as_str()).unwrap_or("").replace('\n', " ");
        if let Some(c) = var.get("const").and_then(|c| c.as_str()) {
            variants.push((c.to_string(), about, Vec::new()));
        } else if let Some(values) = var.get("enum").and_then(|e| e.as_array()) {
            for c in values.iter().filter_map(|c| c.as_str()) {
                variants.push((c.to_string(), about.clone(), Vec::new()));
            }
        } else if let Some((vname, inner)) =
            var.get("properties").and_then(|p| p.as_object()).and_then(|p| p.iter().next())
        {
            let fields = if inner.get("properties").is_some() {
                fields_of(inner, defs, language_type)
            } else {
                vec![Param { name: "0".into(), ty: type_name(inner, defs), default: None, description: String::new() }]
            };
            variants.push((vname.clone(), about, fields));
        } else {
            // an untagged variant: its shape is its type
            variants.push((type_name(var, defs), about, Vec::new()));
        }
    }
    SpecType { name: name.to_string(), summary, params: fields_of(v, defs, language_type), variants }
}
