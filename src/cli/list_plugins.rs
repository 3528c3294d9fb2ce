//! `cohort list-plugins`: every plugin a spec can name, by kind, with its parameters.

use clap::Args;
use cohort::registry::{Described, Kind, Param, plugins};
use cohort::spec_language::{SpecType, plugin_types, spec_language};

use super::report::Failure;

/// The arguments of `cohort list-plugins`.
#[derive(Args)]
pub struct ListArgs {
    /// Write Markdown (the format of docs/spec-reference.md) instead of plain text.
    #[arg(long)]
    pub markdown: bool,
}

/// Prints the registry.
pub fn list(args: ListArgs) -> Result<(), Failure> {
    let all = plugins();
    super::say(if args.markdown { markdown(&all, &spec_language()) } else { text(&all) });
    Ok(())
}

fn text(all: &[Described]) -> String {
    let mut out = String::new();
    for kind in Kind::ALL {
        let of_kind: Vec<&Described> = all.iter().filter(|p| p.kind == kind).collect();
        if of_kind.is_empty() {
            continue;
        }
        out.push_str(&format!("{kind} (in `{}`)\n", kind.spec_field()));
        for p in of_kind {
            out.push_str(&format!("  {:<20} {}\n", p.name, first_sentence(&p.summary)));
            for param in &p.params {
                let default = param.default.as_ref().map(|d| format!(" = {d}")).unwrap_or_default();
                out.push_str(&format!(
                    "      {:<24} {}{default}\n{:30}{}\n",
                    param.name,
                    param.ty,
                    "",
                    first_sentence(&param.description)
                ));
            }
            for t in plugin_types(p) {
                let fields: Vec<String> = t.params.iter().map(|f| format!("{}: {}", f.name, f.ty)).collect();
                let variants: Vec<String> = t
                    .variants
                    .iter()
                    .map(|(name, _, fields)| match fields.as_slice() {
                        [] => name.clone(),
                        fields => {
                            format!("{name}({})", fields.iter().map(|f| f.name.as_str()).collect::<Vec<_>>().join(", "))
                        }
                    })
                    .collect();
                let shape = if variants.is_empty() { format!("({})", fields.join(", ")) } else { variants.join(" | ") };
                out.push_str(&format!("      type {}: {shape}\n", t.name));
            }
            match p.contract {
                None => out.push_str("      signals: not declared\n"),
                Some([]) => out.push_str("      signals: none\n"),
                Some(contract) => {
                    out.push_str("      signals:\n");
                    for s in contract {
                        let notes = s.notes(p.kind);
                        let notes = if notes.is_empty() { String::new() } else { format!(" ({notes})") };
                        out.push_str(&format!(
                            "        {:<12} {:<30} {:<18} {}{notes}\n",
                            s.verb(),
                            s.name,
                            s.type_text(),
                            s.unit
                        ));
                    }
                }
            }
        }
        out.push('\n');
    }
    out
}

/// The Markdown reference: the spec language, then every plugin with its fields and signals.
pub fn markdown(all: &[Described], language: &[SpecType]) -> String {
    let mut out = String::from(
        "# Spec reference\n\n\
         Generated from the code by `cohort list-plugins --markdown` (a test checks that this file is\n\
         up to date): first [the spec language](#the-spec-language), from the spec's own types, then\n\
         [every plugin](#plugins) a spec can name, with its fields and its signal contract.\n\
         `specs/paper_section5.ron` is a commented example; `specs/quadrotor_ring.ron` shows `include`\n\
         and `groups`.\n\n\
         RON in brief: a struct is written `(field: value, ...)`, a list `[a, b]`, a map `{\"key\": value}`,\n\
         an enum variant bare (`Run`) or with its fields (`Ring(radius: 9.0)`); a field with a default\n\
         may be left out; an `Option` may be written without `Some(...)`. A plugin is written\n\
         `{\"Name\": (field: value, ...)}`.\n\n\
         ## The spec language\n",
    );
    let names: Vec<&str> = language.iter().map(|t| t.name.as_str()).collect();
    let link = |ty: &str| -> String {
        let mut t = ty.replace('|', "\\|");
        for n in &names {
            if ty.split(|c: char| !c.is_alphanumeric()).any(|w| w == *n) {
                t = t.replace(n, &format!("[{n}](#{})", n.to_lowercase()));
            }
        }
        if ty.contains("plugin") {
            t = t.replace("plugin", "[plugin](#plugins)");
        }
        t
    };
    let table = |params: &[Param]| -> String {
        let mut out = String::from("| field | type | default | meaning |\n|---|---|---|---|\n");
        for param in params {
            out.push_str(&format!(
                "| `{}` | {} | {} | {} |\n",
                param.name,
                link(&param.ty),
                param.default.as_deref().unwrap_or("required").replace('|', "\\|"),
                param.description.replace('|', "\\|")
            ));
        }
        out
    };
    let render = |t: &SpecType, heading: &str| -> String {
        let mut out = String::new();
        let title = if t.name == "NetworkSpec" { "NetworkSpec: the spec file".to_string() } else { t.name.clone() };
        out.push_str(&format!("\n{heading} {title}\n\n"));
        if !t.summary.is_empty() {
            out.push_str(&format!("{}\n\n", t.summary));
        }
        if !t.params.is_empty() {
            out.push_str(&table(&t.params));
        }
        if !t.variants.is_empty() {
            out.push_str("One of:\n\n");
            for (name, about, fields) in &t.variants {
                let shape = match fields.as_slice() {
                    [] => format!("`{name}`"),
                    [only] if only.name == "0" => format!("`{name}({})`", only.ty),
                    fields => format!(
                        "`{name}({})`",
                        fields.iter().map(|f| format!("{}: …", f.name)).collect::<Vec<_>>().join(", ")
                    ),
                };
                out.push_str(&format!(
                    "- {shape}{}\n",
                    if about.is_empty() { String::new() } else { format!(": {about}") }
                ));
            }
            for (name, _, fields) in &t.variants {
                if fields.len() > 1 || fields.first().is_some_and(|f| f.name != "0") {
                    out.push_str(&format!("\nThe fields of `{name}`:\n\n{}", table(fields)));
                }
            }
        }
        out
    };
    for t in language {
        out.push_str(&render(t, "###"));
    }
    out.push_str("\n## Plugins\n");
    for kind in Kind::ALL {
        let of_kind: Vec<&Described> = all.iter().filter(|p| p.kind == kind).collect();
        if of_kind.is_empty() {
            continue;
        }
        let title = kind.to_string();
        let mut chars = title.chars();
        let title: String =
            chars.next().map(|c| c.to_uppercase().collect::<String>() + chars.as_str()).unwrap_or_default();
        out.push_str(&format!("\n## {title} (`{}`)\n", kind.spec_field()));
        for p in of_kind {
            out.push_str(&format!("\n### `{}`\n\n{}\n\n", p.name, p.summary));
            if p.params.is_empty() {
                out.push_str("No fields: `{\"");
                out.push_str(p.name);
                out.push_str("\": ()}`.\n");
            } else {
                out.push_str(&table(&p.params));
            }
            for t in plugin_types(p) {
                out.push_str(&render(&t, "####"));
            }
            out.push_str(&contract_markdown(p));
        }
    }
    out
}

/// A plugin's signal contract as a Markdown table (nothing for a plugin without signals).
fn contract_markdown(p: &Described) -> String {
    match p.contract {
        None => "\nSignals: not declared.\n".into(),
        Some([]) => String::new(),
        Some(contract) => {
            let mut out = String::from("\n| signals | name | type | unit | notes |\n|---|---|---|---|---|\n");
            for s in contract {
                out.push_str(&format!(
                    "| {} | `{}` | {} | {} | {} |\n",
                    s.verb(),
                    s.name,
                    s.type_text(),
                    s.unit,
                    s.notes(p.kind).replace('|', "\\|")
                ));
            }
            out
        }
    }
}

fn first_sentence(s: &str) -> &str {
    match s.find(". ") {
        Some(i) => &s[..=i],
        None => s,
    }
}
