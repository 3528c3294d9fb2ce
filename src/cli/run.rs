//! `cohort run SPEC`: simulate, write the time histories and the summary.

use std::io::IsTerminal;
use std::path::PathBuf;

use clap::Args;
use cohort::prelude::*;
use indicatif::{ProgressBar, ProgressStyle};

use super::report::Failure;

/// The arguments of `cohort run`.
#[derive(Args)]
pub struct RunArgs {
    /// The spec file (RON).
    pub spec: PathBuf,
    /// Where to write the run (default: `runs/<spec file stem>`).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Print nothing but errors.
    #[arg(long, short)]
    pub quiet: bool,
}

/// Runs a spec.
pub fn run(args: RunArgs) -> Result<(), Failure> {
    let loaded = load_spec(&args.spec)?;
    let name = loaded.name();
    let network = Network::assemble(&loaded)?;
    let stem = args.spec.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| name.clone());
    let out = args.out.clone().unwrap_or_else(|| PathBuf::from("runs").join(stem));
    std::fs::create_dir_all(&out).map_err(|e| Failure::Output(format!("cannot create {}: {e}", out.display())))?;

    let time = loaded.spec.time.clone();
    let mut sim = Simulation::new(network, time.clone());
    let mut csv = CsvRecorder::new(&out);
    let mut summary = SummaryRecorder::new(&name, loaded.spec.report.clone());
    let bar = progress_bar(time.duration, args.quiet);
    let mut last = 0.0;
    let result = sim.run(&mut [&mut csv, &mut summary], |t| {
        if t - last >= 0.05 * time.duration || t >= time.duration {
            bar.set_position((t * 1000.0) as u64);
            last = t;
        }
    });
    bar.finish_and_clear();
    let stats = result.map_err(|error| Failure::Run { error, kept: Some(out.clone()) })?;

    let mut summary = summary.into_summary().ok_or_else(|| Failure::Output("no summary was made".into()))?;
    summary.wall_time_s = stats.wall_time.as_secs_f64();
    let json = serde_json::json!({
        "spec": args.spec.display().to_string(),
        "step": time.step,
        "steps": stats.steps,
        "evaluations": stats.evaluations,
        "summary": summary,
    });
    let path = out.join("summary.json");
    std::fs::write(&path, serde_json::to_string_pretty(&json).unwrap_or_default())
        .map_err(|e| Failure::Output(format!("cannot write {}: {e}", path.display())))?;
    if !args.quiet {
        print!("{}", summary.table());
        println!("\n  wrote {}/agents.csv, edges.csv, summary.json", out.display());
    }
    Ok(())
}

fn progress_bar(duration: f64, quiet: bool) -> ProgressBar {
    if quiet || !std::io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::new((duration * 1000.0) as u64);
    bar.set_style(
        ProgressStyle::with_template("{spinner} simulating [{bar:40}] {msg}")
            .unwrap_or_else(|_| ProgressStyle::default_bar())
            .progress_chars("=> "),
    );
    bar
}
