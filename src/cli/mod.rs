//! The commands of the `cohort` program.

pub mod check;
mod field_help;
pub mod interrupt;
pub mod list_plugins;
pub mod plot;
pub mod report;
pub mod run;
pub mod sensitivity;
pub mod sweep;
pub mod sweep_merge;

/// Prints to stdout; a closed pipe (`cohort run … | head`) ends the output quietly.
pub fn say(text: impl std::fmt::Display) {
    use std::io::Write as _;
    let mut out = std::io::stdout().lock();
    if let Err(e) = write!(out, "{text}").and_then(|_| out.flush())
        && e.kind() != std::io::ErrorKind::BrokenPipe
    {
        eprintln!("error: cannot write to stdout: {e}");
    }
}
