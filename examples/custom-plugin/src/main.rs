//! Runs a spec in which this crate's unicycles drive in formation under the paper's
//! quadrotors, writes the run into `runs/custom-plugin/` (`agents.csv`, `edges.csv`,
//! `summary.json`) and prints the summary.
//!
//! ```sh
//! cargo run --release -p cohort-example-unicycle                 # examples/custom-plugin/spec.ron
//! cargo run --release -p cohort-example-unicycle -- my_spec.ron  # another spec
//! ```
//!
//! Paths are relative to the working directory (run it from the workspace root). The exit code
//! is 2 when the spec is wrong and 1 when the run or the output fails.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use cohort::budget::RunEstimate;
use cohort::error::{RunError, SpecError};
use cohort::prelude::*;
use cohort::record::{RunSummaryFile, Status};

// A binary must name the plugin crates it uses, or their typetag registrations are not linked.
use cohort_example_unicycle as _;
use cohort_plugins as _;

/// The spec run when none is given.
const DEFAULT_SPEC: &str = "examples/custom-plugin/spec.ron";
/// Where the run is written.
const OUT: &str = "runs/custom-plugin";

/// Why the program failed.
#[derive(Debug, thiserror::Error)]
enum Failure {
    /// The spec could not be read, parsed or assembled.
    #[error(transparent)]
    Spec(#[from] SpecError),
    /// The run stopped (what was recorded until then is kept).
    #[error(transparent)]
    Run(#[from] RunError),
    /// An output could not be written.
    #[error("{0}")]
    Output(String),
}

fn main() -> ExitCode {
    let spec = std::env::args_os().nth(1).map(PathBuf::from).unwrap_or_else(|| PathBuf::from(DEFAULT_SPEC));
    match run(&spec, Path::new(OUT)) {
        Ok(()) => ExitCode::SUCCESS,
        Err(failure) => {
            eprintln!("error: {failure}");
            ExitCode::from(if matches!(failure, Failure::Spec(_)) { 2 } else { 1 })
        }
    }
}

/// Loads, assembles and runs `spec`, writing into `out`.
fn run(spec: &Path, out: &Path) -> Result<(), Failure> {
    let loaded = load_spec(spec)?;
    let network = Model::assemble(&loaded)?;
    std::fs::create_dir_all(out).map_err(|e| Failure::Output(format!("cannot create {}: {e}", out.display())))?;

    let estimate = RunEstimate::new(&loaded.spec, &network, false);
    let mut sim = Simulation::new(network, loaded.spec.time.clone());
    let mut csv = CsvRecorder::new(out);
    let mut summary = SummaryRecorder::new(loaded.name(), loaded.spec.report.clone());
    let stats = sim.run(&mut [&mut csv, &mut summary], |_t| {})?;

    let mut summary = summary.into_summary().ok_or_else(|| Failure::Output("the run made no summary".into()))?;
    summary.wall_time_s = stats.wall_time.as_secs_f64();
    summary.set_integrator(&stats);
    let file = RunSummaryFile {
        spec: spec.display().to_string(),
        spec_file: spec.canonicalize().unwrap_or_else(|_| spec.to_path_buf()).display().to_string(),
        status: Status::Ok,
        error: None,
        t_reached: stats.t_final,
        last_sample_t: Some(summary.duration),
        step: loaded.spec.time.step,
        steps: stats.steps,
        evaluations: stats.evaluations,
        estimate: estimate.describe(),
        summary: Some(&summary),
    };
    let path = out.join("summary.json");
    let text = file.to_json().map_err(|e| Failure::Output(format!("the summary: {e}")))?;
    std::fs::write(&path, text).map_err(|e| Failure::Output(format!("cannot write {}: {e}", path.display())))?;

    print!("{}", summary.table());
    println!("\n  wrote {}/agents.csv, edges.csv, summary.json", out.display());
    Ok(())
}
