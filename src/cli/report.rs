//! Reporting failures to a person: spec errors with the offending line shown, run errors with
//! what was kept.

use std::path::PathBuf;

use cohort::error::{Location, RunError, SpecError};
use miette::{Diagnostic, GraphicalReportHandler, GraphicalTheme, LabeledSpan, NamedSource};

/// Why a command failed.
#[derive(Debug, thiserror::Error)]
pub enum Failure {
    /// The spec is wrong (exit code 2).
    #[error(transparent)]
    Spec(#[from] SpecError),
    /// The run stopped (exit code 1).
    #[error("{error}")]
    Run {
        /// Why.
        error: RunError,
        /// Where what was recorded until then lies.
        kept: Option<PathBuf>,
    },
    /// A file could not be written (exit code 1).
    #[error("{0}")]
    Output(String),
    /// A sweep or its runs' specs are wrong (exit code 2).
    #[error("{0}")]
    Sweep(String),
    /// Stopped by Ctrl-C after writing what it had (exit code 130).
    #[error("{0}")]
    Interrupted(String),
}

impl Failure {
    /// The process exit code.
    pub fn exit_code(&self) -> u8 {
        match self {
            Failure::Spec(_) | Failure::Sweep(_) => 2,
            Failure::Run { error: RunError::Interrupted { .. }, .. } | Failure::Interrupted(_) => 130,
            Failure::Run { .. } | Failure::Output(_) => 1,
        }
    }
}

/// A spec error with its source text, for miette.
#[derive(Debug, thiserror::Error)]
#[error("{message}")]
struct SpecDiagnostic {
    message: String,
    help: Option<String>,
    code: Option<NamedSource<String>>,
    label: Option<(usize, String)>,
}

impl Diagnostic for SpecDiagnostic {
    fn help<'a>(&'a self) -> Option<Box<dyn std::fmt::Display + 'a>> {
        self.help.as_ref().map(|h| Box::new(h) as Box<dyn std::fmt::Display>)
    }
    fn source_code(&self) -> Option<&dyn miette::SourceCode> {
        self.code.as_ref().map(|s| s as &dyn miette::SourceCode)
    }
    fn labels(&self) -> Option<Box<dyn Iterator<Item = LabeledSpan> + '_>> {
        let (offset, text) = self.label.as_ref()?;
        Some(Box::new(std::iter::once(LabeledSpan::new(Some(text.clone()), *offset, 1))))
    }
}

fn spec_diagnostic(e: &SpecError) -> SpecDiagnostic {
    let with_source = |file: &PathBuf, location: Option<&Location>, text: &str| {
        let bytes = std::fs::read(file).ok()?;
        let source = String::from_utf8_lossy(&bytes);
        let source = source.strip_prefix('\u{feff}').unwrap_or(&source);
        let location = location?;
        let (excerpt, offset) = excerpt(source, location);
        Some((NamedSource::new(file.display().to_string(), excerpt), (offset, text.to_string())))
    };
    match e {
        SpecError::Parse { file, location, field, message } => {
            let found = with_source(file, Some(location), "here");
            SpecDiagnostic {
                message: e.to_string(),
                help: super::field_help::missing_field_help(message, field),
                code: found.as_ref().map(|f| f.0.clone()),
                label: found.map(|f| f.1),
            }
        }
        SpecError::Invalid { file, location, .. } => {
            let found = with_source(file, location.as_ref(), "here");
            SpecDiagnostic {
                message: e.to_string(),
                help: None,
                code: found.as_ref().map(|f| f.0.clone()),
                label: found.map(|f| f.1),
            }
        }
        SpecError::Io { .. } => SpecDiagnostic { message: e.to_string(), help: None, code: None, label: None },
    }
}

/// The longest line shown in full, characters.
const MAX_LINE: usize = 160;

/// The spec's text with every line cut to [`MAX_LINE`] characters (the line of `location` around
/// its column), so that a 200 KB line is shown as a readable window; the number of lines is
/// kept. Returns the text and the byte offset of `location` in it (columns count characters).
fn excerpt(source: &str, location: &Location) -> (String, usize) {
    let mut out = String::with_capacity(source.len().min(1 << 20));
    let mut offset = None;
    for (k, line) in source.split_inclusive('\n').enumerate() {
        let body = line.trim_end_matches(['\n', '\r']);
        let chars = body.chars().count();
        let column = location.column.saturating_sub(1);
        let (start, end) = if chars <= MAX_LINE {
            (0, chars)
        } else if k + 1 == location.line {
            let start = column.saturating_sub(MAX_LINE / 2).min(chars - MAX_LINE);
            (start, start + MAX_LINE)
        } else {
            (0, MAX_LINE)
        };
        if start > 0 {
            out.push('…');
        }
        for (c, ch) in body.chars().enumerate().skip(start).take(end - start) {
            if k + 1 == location.line && c == column {
                offset = Some(out.len());
            }
            out.push(ch);
        }
        if k + 1 == location.line && offset.is_none() {
            offset = Some(out.len());
        }
        if end < chars {
            out.push('…');
        }
        if line.len() > body.len() {
            out.push('\n');
        }
    }
    let offset = offset.unwrap_or(out.len());
    (out, offset)
}

/// Prints a failure on stderr.
pub fn print(failure: &Failure) {
    match failure {
        Failure::Spec(e) => {
            let diagnostic = spec_diagnostic(e);
            let mut out = String::new();
            let handler = GraphicalReportHandler::new_themed(if std::io::IsTerminal::is_terminal(&std::io::stderr()) {
                GraphicalTheme::unicode()
            } else {
                GraphicalTheme::unicode_nocolor()
            })
            // the message says line and column (in characters); the excerpt's own would differ
            // where a long line is cut
            .without_primary_span_start();
            if handler.render_report(&mut out, &diagnostic).is_ok() {
                eprintln!("error: invalid spec\n{out}");
            } else {
                eprintln!("error: {e}");
            }
        }
        Failure::Run { error, kept } => {
            eprintln!("error: {error}");
            if let Some(dir) = kept {
                eprintln!(
                    "  the samples recorded until then, and summary.json with the run's status, are in {}",
                    dir.display()
                );
            }
        }
        Failure::Output(message) => eprintln!("error: {message}"),
        Failure::Sweep(message) => eprintln!("error: {message}"),
        Failure::Interrupted(message) => eprintln!("interrupted: {message}"),
    }
}
