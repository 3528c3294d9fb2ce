//! `cohort`: run, check and inspect multi-agent control specs.
//!
//! Exit codes: 0 success; 1 a run that stopped (non-finite state, a number beyond the spec's
//! bounds, a file that could not be written); 2 a spec that cannot be read, parsed or
//! assembled, or a run beyond the limits; 130 interrupted (Ctrl-C).

use std::process::ExitCode;

use clap::{Parser, Subcommand};

// Link the paper's plugins so that their typetag registrations are present.
use cohort_plugins as _;

mod cli;
mod figures;

/// Multi-agent control systems from RON specs.
#[derive(Parser)]
#[command(name = "cohort", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run a spec: write its time histories (CSV), summary and figures, print the summary.
    Run(cli::run::RunArgs),
    /// Run many variants of a spec in parallel (a sweep file), or merge a sweep's shards.
    Sweep(cli::sweep::SweepArgs),
    /// The exact derivatives of a run's metric with respect to spec numbers (dual numbers).
    Sensitivity(cli::sensitivity::SensitivityArgs),
    /// Draw the paper-style figures (PNG) of a run folder, or the figures of a sweep folder.
    Plot(cli::plot::PlotArgs),
    /// Validate a spec without running it, and show the network it assembles.
    Check(cli::check::CheckArgs),
    /// List every plugin a spec can name, with its parameters.
    ListPlugins(cli::list_plugins::ListArgs),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let outcome = match cli.command {
        Command::Run(args) => cli::run::run(args),
        Command::Sweep(args) => cli::sweep::sweep(args),
        Command::Sensitivity(args) => cli::sensitivity::sensitivity_command(args),
        Command::Plot(args) => cli::plot::plot(args),
        Command::Check(args) => cli::check::check(args),
        Command::ListPlugins(args) => cli::list_plugins::list(args),
    };
    match outcome {
        Ok(()) => ExitCode::SUCCESS,
        Err(failure) => {
            cli::report::print(&failure);
            ExitCode::from(failure.exit_code())
        }
    }
}
