//! `cohort run SPEC`: simulate, write the time histories and the summary.

use std::io::IsTerminal;
use std::path::PathBuf;
use std::sync::atomic::Ordering;

use clap::Args;
use cohort::budget::{Limits, RunEstimate};
use cohort::prelude::*;
use cohort::record::RunFolder;
use cohort::run_outcome::RunOutcome;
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
    /// Threads to evaluate the network on (default: all cores; a network gets one thread per
    /// 256 agents at most, and its outputs do not depend on the count).
    #[arg(long, value_name = "N")]
    pub threads: Option<usize>,
    /// How to write the time histories: `csv` (agents.csv, edges.csv) or `parquet`
    /// (agents.parquet, edges.parquet: typed columns, fewer bytes, for large runs).
    #[arg(long, value_enum, default_value_t = Format::Csv)]
    pub format: Format,
    /// Do not draw the figures.
    #[arg(long)]
    pub no_figures: bool,
    /// Replace what the output folder holds of another spec's run (cohort's own files only).
    #[arg(long)]
    pub force: bool,
    /// Run even when the run's estimate exceeds cohort's limits (steps, samples, output size).
    #[arg(long)]
    pub no_limits: bool,
    /// The recording's id in the Rerun viewer (default: made from the spec's name, text and
    /// seed, so that the same spec gives the same id and two different runs never merge).
    #[cfg(feature = "rerun")]
    #[arg(long, value_name = "ID")]
    pub recording_id: Option<String>,
    /// Where to write the Rerun recording (default: `recording.rrd` in the run folder).
    #[cfg(feature = "rerun")]
    #[arg(long, value_name = "PATH")]
    pub rrd: Option<PathBuf>,
    /// Write no Rerun recording file.
    #[cfg(feature = "rerun")]
    #[arg(long, conflicts_with = "rrd")]
    pub no_rrd: bool,
    /// Also start the Rerun viewer and stream the run to it (`rerun` must be installed).
    #[cfg(feature = "rerun")]
    #[arg(long)]
    pub spawn: bool,
    /// Also stream the run to a running viewer (default URL: rerun+http://127.0.0.1:9876/proxy).
    #[cfg(feature = "rerun")]
    #[arg(long, value_name = "URL", num_args = 0..=1, default_missing_value = cohort::record::rerun::DEFAULT_URL)]
    pub connect: Option<String>,
    /// How long to wait at the end for a live viewer to take the data, s.
    #[cfg(feature = "rerun")]
    #[arg(long, value_name = "SECONDS", default_value_t = 10.0)]
    pub viewer_timeout: f64,
}

/// The `--format` of the time histories.
#[derive(Clone, Copy, clap::ValueEnum)]
pub enum Format {
    Csv,
    Parquet,
}

impl From<Format> for TableFormat {
    fn from(f: Format) -> TableFormat {
        match f {
            Format::Csv => TableFormat::Csv,
            Format::Parquet => TableFormat::Parquet,
        }
    }
}

/// Runs a spec.
pub fn run(args: RunArgs) -> Result<(), Failure> {
    let loaded = load_spec(&args.spec)?;
    let name = loaded.name();
    let network = Model::assemble(&loaded)?;
    #[cfg(feature = "rerun")]
    let recording = !args.no_rrd || args.spawn || args.connect.is_some();
    #[cfg(not(feature = "rerun"))]
    let recording = false;
    let estimate = RunEstimate::new(&loaded.spec, &network, recording);
    let limits = if args.no_limits { Limits::none() } else { Limits::default() };
    limits.check(&estimate, &loaded)?;
    let stem = args.spec.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| name.clone());
    let out = args.out.clone().unwrap_or_else(|| PathBuf::from("runs").join(stem));
    RunFolder::prepare(&out, &args.spec, args.force).map_err(|e| Failure::Output(e.to_string()))?;

    let time = loaded.spec.time.clone();
    let mut sim = Simulation::new(network, time.clone());
    let threads = match args.threads {
        Some(n) => Threads::Exactly(n),
        None => Threads::UpTo(std::thread::available_parallelism().map_or(1, |n| n.get())),
    };
    sim.set_threads(threads).map_err(Failure::Output)?;
    let stop = super::interrupt::stop_flag();
    sim.stop_when(stop.clone());
    let format = TableFormat::from(args.format);
    let mut tables = TableRecorder::with_format(&out, format);
    let mut summary = SummaryRecorder::new(&name, loaded.spec.report.clone());
    let mut recorders: Vec<&mut dyn Recorder> = vec![&mut tables, &mut summary];
    #[cfg(feature = "rerun")]
    let (mut rerun, rrd) = rerun_recorder(&args, &loaded, &name, &out)?;
    #[cfg(feature = "rerun")]
    if let Some(r) = rerun.as_mut() {
        recorders.push(r);
    }
    let bar = progress_bar(time.duration, args.quiet);
    let mut last = 0.0;
    let mut said = false;
    let result = sim.run(&mut recorders, |t| {
        if t - last >= 0.05 * time.duration || t >= time.duration {
            bar.set_position((t * 1000.0) as u64);
            last = t;
        }
        if !said && !args.quiet && stop.load(Ordering::Relaxed) {
            bar.suspend(|| eprintln!("\ninterrupted: stopping at the end of this step (Ctrl-C again quits at once)"));
            said = true;
        }
    });
    bar.finish_and_clear();
    let stats = sim.last_run().clone();

    // the summary is written whatever happened: what the run reached, and why it stopped
    let outcome = RunOutcome::new(result, stats, summary.into_summary());
    let file = outcome.summary_file(&args.spec, time.step, &estimate);
    let path = out.join("summary.json");
    std::fs::write(&path, file.to_json().unwrap_or_default())
        .map_err(|e| Failure::Output(format!("cannot write {}: {e}", path.display())))?;
    let RunOutcome { result, summary, .. } = outcome;
    if let Err(error) = result {
        if !args.quiet
            && let Some(s) = &summary
        {
            super::say(s.table());
        }
        // a run that stopped still has its figures, up to where it stopped
        if !args.no_figures && summary.as_ref().is_some_and(|s| s.samples > 0) {
            let t = summary.as_ref().map_or(0.0, |s| s.duration);
            match crate::figures::draw_all(&out) {
                Ok(figures) if !args.quiet && !figures.is_empty() => super::say(format!(
                    "\n  drew {} figures of the run up to {t:.3} s in {}\n",
                    figures.len(),
                    out.join("figures").display()
                )),
                Ok(_) => {}
                Err(e) => eprintln!(
                    "  no figures: {e}\n  (`cohort plot {}` draws them from the files once they can be read)",
                    out.display()
                ),
            }
        }
        return Err(Failure::Run { error, kept: Some(out.clone()) });
    }
    let summary = summary.ok_or_else(|| Failure::Output("no summary was made".into()))?;
    let figures = if args.no_figures {
        Vec::new()
    } else {
        crate::figures::draw_all(&out).map_err(|e| Failure::Output(e.to_string()))?
    };
    if !args.quiet {
        super::say(summary.table());
        let [agents, edges] = format.files();
        super::say(format!("\n  wrote {}/{agents}, {edges}, summary.json\n", out.display()));
        #[cfg(feature = "rerun")]
        if let Some(path) = &rrd {
            super::say(format!("  recorded {} (open it with `rerun {}`)\n", path.display(), path.display()));
        }
        if !figures.is_empty() {
            super::say(format!("  drew {} figures in {}\n", figures.len(), out.join("figures").display()));
        }
    }
    Ok(())
}

/// The Rerun recorder the arguments ask for, and the file it writes.
#[cfg(feature = "rerun")]
fn rerun_recorder(
    args: &RunArgs,
    loaded: &LoadedSpec,
    name: &str,
    out: &std::path::Path,
) -> Result<(Option<cohort::record::rerun::RerunRecorder>, Option<PathBuf>), Failure> {
    use cohort::record::rerun::{RerunRecorder, RerunSink};
    let file = (!args.no_rrd).then(|| args.rrd.clone().unwrap_or_else(|| out.join("recording.rrd")));
    let mut sinks: Vec<RerunSink> = file.iter().cloned().map(RerunSink::File).collect();
    if args.spawn {
        sinks.push(RerunSink::Spawn);
    }
    if let Some(url) = &args.connect {
        sinks.push(RerunSink::Connect(url.clone()));
    }
    if sinks.is_empty() {
        return Ok((None, None));
    }
    let id = args.recording_id.clone().unwrap_or_else(|| default_recording_id(loaded, name));
    let recorder = RerunRecorder::with_id(name, &id, loaded.spec.time.duration, &loaded.spec.recording, &sinks)
        .map_err(|e| Failure::Output(e.to_string()))?
        .with_flush_timeout(std::time::Duration::from_secs_f64(args.viewer_timeout.max(0.0)));
    Ok((Some(recorder), file))
}

/// `cohort-NAME-HASH`: the hash (FNV-1a, 64 bits) of the spec's text, its included texts and
/// its seed, so that the same spec gives the same id and different specs different ones.
#[cfg(feature = "rerun")]
fn default_recording_id(loaded: &LoadedSpec, name: &str) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    let mut eat = |bytes: &[u8]| {
        for b in bytes {
            h = (h ^ u64::from(*b)).wrapping_mul(0x0000_0100_0000_01b3);
        }
    };
    eat(loaded.source.as_bytes());
    for (_, text) in &loaded.included {
        eat(text.as_bytes());
    }
    eat(&loaded.spec.seed.unwrap_or(0).to_le_bytes());
    format!("cohort-{name}-{h:016x}")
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
