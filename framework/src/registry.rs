//! The registry of plugins: every part a spec can name, with what it is and its parameters,
//! for `cohort list-plugins` and the generated spec reference.
//!
//! A plugin crate registers each spec type once, on the impl of its spec trait:
//!
//! ```ignore
//! #[derive(Serialize, Deserialize, schemars::JsonSchema)]
//! /// A unicycle: planar position and heading, driven by speed and turn rate.
//! struct UnicycleSpec { /* fields with doc comments, units at the end: "…, m" */ }
//!
//! #[cohort::plugin("Unicycle", contract = UNICYCLE_SIGNALS)]
//! impl PlantSpec for UnicycleSpec { /* fn build … */ }
//! ```
//!
//! The attribute makes the name the spec's name in RON (typetag), records a [`PluginInfo`] of the
//! trait's kind ([`PluginTrait`]), and checks every `build` against the contract
//! ([`crate::contract`]). `contract = …` may be left out: the plugin's signals are then listed as
//! not declared, and not checked.
//!
//! The older form, `#[typetag::serde(name = "Unicycle")]` on the impl and
//! [`register_plugin!`](crate::register_plugin) beside it, still registers a plugin (its crate
//! then depends on typetag itself); its contract is checked only by [`crate::contract::verify`].
//!
//! The parameters (name, type, default, description) come from the spec type's JSON schema,
//! derived by schemars from the serde attributes and the doc comments, so they cannot drift from
//! the code.

pub use inventory;
pub use schemars;

pub use crate::plugin_kind::Kind;

/// A spec trait, as its trait object: which kind of plugin implements it. `#[cohort::plugin]`
/// reads the kind of the plugin it registers from here (`<dyn PlantSpec as PluginTrait>::KIND`),
/// so that the kind is never written next to the name.
pub trait PluginTrait {
    /// The kind of the plugins that implement the trait.
    const KIND: Kind;
}

macro_rules! plugin_traits {
    ($($trait_:path => $kind:ident),* $(,)?) => {
        $(impl PluginTrait for dyn $trait_ { const KIND: Kind = Kind::$kind; })*
    };
}

plugin_traits! {
    crate::plant::PlantSpec => Plant,
    crate::sensor::SensorSpec => Sensor,
    crate::sensor::EdgeSensorSpec => EdgeSensor,
    crate::observer::AgentObserverSpec => AgentObserver,
    crate::observer::ObserverSpec => Observer,
    crate::protocol::ProtocolSpec => Protocol,
    crate::inner_loop::InnerLoopSpec => InnerLoop,
    crate::reference::ReferenceSpec => Reference,
    crate::schedule::ScheduleSpec => Schedule,
    crate::formation::FormationSpec => Formation,
}

/// One registered plugin.
pub struct PluginInfo {
    /// Its kind.
    pub kind: Kind,
    /// Its name in RON (its typetag name).
    pub name: &'static str,
    /// The JSON schema of its spec type.
    pub schema: fn() -> schemars::Schema,
    /// The module that registered it (its crate first).
    pub module: &'static str,
    /// What it reads and writes on each bus, if declared ([`crate::contract`]).
    pub contract: Option<&'static [crate::signal_use::SignalUse]>,
}

inventory::collect!(PluginInfo);

/// Registers a plugin's spec type under its kind and RON name, in the older form (see the module
/// documentation; `#[cohort::plugin]` replaces it), with its signal contract (`contract: CONST`, a `&'static [SignalUse]`, see
/// [`crate::contract`]); without one, the plugin's signals are listed as not declared.
#[macro_export]
macro_rules! register_plugin {
    ($kind:ident, $name:literal, $spec:ty) => {
        $crate::register_plugin!(@submit $kind, $name, $spec, None);
    };
    ($kind:ident, $name:literal, $spec:ty, contract: $contract:expr) => {
        $crate::register_plugin!(@submit $kind, $name, $spec, Some($contract));
    };
    (@submit $kind:ident, $name:literal, $spec:ty, $contract:expr) => {
        $crate::registry::inventory::submit! {
            $crate::registry::PluginInfo {
                kind: $crate::registry::Kind::$kind,
                name: $name,
                schema: || $crate::registry::schemars::schema_for!($spec),
                module: module_path!(),
                contract: $contract,
            }
        }
    };
}

/// The schema of a field that holds another plugin (`{"Name": (...)}`), for
/// `#[schemars(schema_with = "cohort::registry::plugin_field")]` on a `Box<dyn …Spec>` field.
pub fn plugin_field(_: &mut schemars::SchemaGenerator) -> schemars::Schema {
    schemars::json_schema!({ "title": "plugin", "description": "another plugin, written {\"Name\": (field: value, ...)}" })
}

/// The schema of a field that holds a list of plugins (`[{"A": (...)}, {"B": (...)}]`).
pub fn plugin_list(_: &mut schemars::SchemaGenerator) -> schemars::Schema {
    schemars::json_schema!({ "title": "plugin list", "description": "a list of plugins, each written {\"Name\": (field: value, ...)}" })
}

/// The schema of a field that holds plugins by name (`{"circle": {"Circle": (...)}}`).
pub fn plugin_map(_: &mut schemars::SchemaGenerator) -> schemars::Schema {
    schemars::json_schema!({ "title": "plugin map", "description": "a map from names to plugins, written {\"name\": {\"Name\": (field: value, ...)}}" })
}

/// One parameter of a plugin.
#[derive(Clone, Debug, PartialEq)]
pub struct Param {
    /// Its name in RON.
    pub name: String,
    /// Its type, in words (`number`, `[number; 3]`, `Tanh(number) | Discontinuous`, …).
    pub ty: String,
    /// Its default, as JSON, if it may be left out.
    pub default: Option<String>,
    /// What it is, with its unit.
    pub description: String,
}

/// A registered plugin, described.
#[derive(Clone, Debug)]
pub struct Described {
    /// Its kind.
    pub kind: Kind,
    /// Its name in RON.
    pub name: &'static str,
    /// One paragraph on what it is.
    pub summary: String,
    /// Its parameters, in the order of the spec type.
    pub params: Vec<Param>,
    /// The crate that provides it.
    pub krate: &'static str,
    /// What it reads and writes on each bus, if declared.
    pub contract: Option<&'static [crate::signal_use::SignalUse]>,
    /// Its JSON schema (for the types its fields name: [`crate::spec_language::plugin_types`]).
    pub schema: fn() -> schemars::Schema,
}

/// Every registered plugin, by kind then name.
pub fn plugins() -> Vec<Described> {
    let mut out: Vec<Described> = inventory::iter::<PluginInfo>.into_iter().map(describe).collect();
    out.sort_by(|a, b| (a.kind, a.name).cmp(&(b.kind, b.name)));
    out
}

fn describe(info: &PluginInfo) -> Described {
    let schema = (info.schema)();
    let root = schema.as_value();
    let defs = root.get("$defs").cloned().unwrap_or_default();
    let summary = root.get("description").and_then(|d| d.as_str()).unwrap_or("").replace('\n', " ");
    let params = fields_of(root, &defs, type_name);
    let krate = info.module.split("::").next().unwrap_or(info.module);
    Described { kind: info.kind, name: info.name, summary, params, krate, contract: info.contract, schema: info.schema }
}

/// A JSON default as it is written in RON: lists of numbers as tuples, enum variants bare,
/// `null` as "(optional)".
fn as_ron(v: &serde_json::Value) -> String {
    use serde_json::Value;
    match v {
        Value::Null => "(optional)".into(),
        Value::String(s) => s.clone(),
        Value::Array(items) if items.iter().all(|i| i.is_number()) => {
            format!("({})", items.iter().map(as_ron).collect::<Vec<_>>().join(", "))
        }
        Value::Array(items) => format!("[{}]", items.iter().map(as_ron).collect::<Vec<_>>().join(", ")),
        Value::Number(n) => {
            let s = n.to_string();
            if n.is_f64() && !s.contains(['.', 'e']) { format!("{s}.0") } else { s }
        }
        Value::Object(map) => {
            let fields: Vec<String> = map.iter().map(|(k, v)| format!("{k}: {}", as_ron(v))).collect();
            format!("({})", fields.join(", "))
        }
        Value::Bool(b) => b.to_string(),
    }
}

fn resolve<'a>(v: &'a serde_json::Value, defs: &'a serde_json::Value) -> Option<&'a serde_json::Value> {
    let r = v.get("$ref")?.as_str()?;
    defs.get(r.rsplit('/').next()?)
}

/// A short human name of a schema type.
pub(crate) fn type_name(v: &serde_json::Value, defs: &serde_json::Value) -> String {
    if let Some(target) = resolve(v, defs) {
        let name = v["$ref"].as_str().unwrap_or("").rsplit('/').next().unwrap_or("").to_string();
        return if target.get("oneOf").is_some() || target.get("enum").is_some() {
            variants_of(target, defs).unwrap_or(name)
        } else {
            name
        };
    }
    if let Some(any) = v.get("anyOf").and_then(|a| a.as_array()) {
        let parts: Vec<String> =
            any.iter().filter(|s| s.get("type") != Some(&"null".into())).map(|s| type_name(s, defs)).collect();
        return parts.join(" | ");
    }
    if v.get("oneOf").is_some() || v.get("enum").is_some() {
        return variants_of(v, defs).unwrap_or_else(|| "enum".into());
    }
    match v.get("title").and_then(|t| t.as_str()) {
        Some("plugin") => return "plugin".into(),
        Some("plugin list") => return "[plugin]".into(),
        Some("plugin map") => return "{name: plugin}".into(),
        _ => {}
    }
    match v.get("type") {
        Some(serde_json::Value::String(t)) => match t.as_str() {
            "array" => {
                if let Some(parts) = v.get("prefixItems").and_then(|p| p.as_array()) {
                    let parts: Vec<String> = parts.iter().map(|p| type_name(p, defs)).collect();
                    return format!("({})", parts.join(", "));
                }
                let item = v.get("items").map(|i| type_name(i, defs)).unwrap_or_else(|| "value".into());
                match (v.get("minItems"), v.get("maxItems")) {
                    (Some(a), Some(b)) if a == b => format!("({item} × {a})"),
                    _ => format!("[{item}]"),
                }
            }
            "object" => match v.get("additionalProperties") {
                Some(inner) if inner.is_object() => format!("{{name: {}}}", type_name(inner, defs)),
                _ => "struct".into(),
            },
            "integer" => "integer".into(),
            other => other.into(),
        },
        Some(serde_json::Value::Array(ts)) => {
            let named: Vec<&str> = ts.iter().filter_map(|t| t.as_str()).filter(|t| *t != "null").collect();
            // an optional value (`["array", "null"]`) is written as the value
            if let [one] = named.as_slice() {
                let mut single = v.clone();
                single["type"] = (*one).into();
                return type_name(&single, defs);
            }
            named.join(" | ")
        }
        _ => "value".into(),
    }
}

/// `A | B(number) | C(...)` for an enum schema.
fn variants_of(v: &serde_json::Value, defs: &serde_json::Value) -> Option<String> {
    if let Some(values) = v.get("enum").and_then(|e| e.as_array()) {
        return Some(values.iter().filter_map(|x| x.as_str()).collect::<Vec<_>>().join(" | "));
    }
    let variants = v.get("oneOf")?.as_array()?;
    let names: Vec<String> = variants
        .iter()
        .map(|var| {
            if let Some(c) = var.get("const").and_then(|c| c.as_str()) {
                return c.to_string();
            }
            if let Some(values) = var.get("enum").and_then(|e| e.as_array()) {
                return values.iter().filter_map(|x| x.as_str()).collect::<Vec<_>>().join(" | ");
            }
            if let Some(props) = var.get("properties").and_then(|p| p.as_object())
                && let Some((name, inner)) = props.iter().next()
            {
                // a struct variant shows its fields, a newtype variant its type
                if let Some(fields) = inner.get("properties").and_then(|f| f.as_object()) {
                    let fields: Vec<String> =
                        fields.iter().map(|(f, t)| format!("{f}: {}", type_name(t, defs))).collect();
                    return format!("{name}({})", fields.join(", "));
                }
                return format!("{name}({})", type_name(inner, defs));
            }
            "…".into()
        })
        .collect();
    Some(names.join(" | "))
}

/// A struct's fields from its schema's `properties`, each type written by `ty`.
pub(crate) fn fields_of(
    v: &serde_json::Value,
    defs: &serde_json::Value,
    ty: fn(&serde_json::Value, &serde_json::Value) -> String,
) -> Vec<Param> {
    let required: Vec<&str> = v
        .get("required")
        .and_then(|r| r.as_array())
        .map(|r| r.iter().filter_map(|x| x.as_str()).collect())
        .unwrap_or_default();
    let mut params = Vec::new();
    if let Some(props) = v.get("properties").and_then(|p| p.as_object()) {
        for (name, prop) in props {
            let description = prop
                .get("description")
                .and_then(|d| d.as_str())
                .or_else(|| resolve(prop, defs).and_then(|d| d.get("description")).and_then(|d| d.as_str()))
                .unwrap_or("")
                .replace('\n', " ");
            let default = prop
                .get("default")
                .map(as_ron)
                .or_else(|| (!required.contains(&name.as_str())).then(|| "(optional)".to_string()));
            params.push(Param { name: name.clone(), ty: ty(prop, defs), default, description });
        }
    }
    params
}
