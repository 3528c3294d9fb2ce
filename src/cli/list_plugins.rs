//! `cohort list-plugins`: every plugin a spec can name, by kind, with its parameters.

use clap::Args;
use cohort::registry::{Described, Kind, plugins};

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
    super::say(if args.markdown { markdown(&all) } else { text(&all) });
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

/// The Markdown reference: every plugin with its fields.
pub fn markdown(all: &[Described]) -> String {
    let mut out = String::from(
        "# Spec reference\n\n\
         Every plugin a spec can name, generated from the code by `cohort list-plugins --markdown`\n\
         (a test checks that this file is up to date). A plugin is written `{\"Name\": (field: value, ...)}`;\n\
         fields with a default may be left out; an `Option` may be written without `Some(...)`.\n\
         The structure of a spec itself (time, world, include, templates, references, agents,\n\
         groups, formation, topology, report, recording) is described in the README and in\n\
         `specs/paper_section5.ron`; `specs/quadrotor_ring.ron` shows `include` and `groups`.\n",
    );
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
                out.push_str("| field | type | default | meaning |\n|---|---|---|---|\n");
                for param in &p.params {
                    out.push_str(&format!(
                        "| `{}` | {} | {} | {} |\n",
                        param.name,
                        param.ty.replace('|', "\\|"),
                        param.default.as_deref().unwrap_or("required").replace('|', "\\|"),
                        param.description.replace('|', "\\|")
                    ));
                }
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
