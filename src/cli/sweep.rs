//! `cohort sweep SWEEP.ron`: many runs of one spec, in parallel, one row each.

use std::io::IsTerminal;
use std::path::PathBuf;
use std::time::Instant;

use clap::{Args, Subcommand};
use cohort::sweep::metrics::Status;
use cohort::sweep::output;
use cohort::sweep::{LaneWidth, PreparedSweep, Shard, SweepFile, SweepOutcome};
use indicatif::{ProgressBar, ProgressStyle};

use super::report::Failure;

/// The arguments of `cohort sweep`.
#[derive(Args)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
pub struct SweepArgs {
    #[command(subcommand)]
    pub command: Option<SweepCommand>,
    /// The sweep file (RON; see docs/sweeps.md).
    #[arg(required = true)]
    pub sweep: Option<PathBuf>,
    /// Where to write the sweep (default: `runs/<sweep file stem>`).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Worker threads, one run each (default: every core).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Run only shard K of N, counted from 1 (`--shard 1/3` is the first of three, as in
    /// Playwright, Jest and Vitest): the runs with index % N == K - 1; writes `shard-K-of-N.*`.
    /// `0/N` is refused. Default: from SLURM_ARRAY_TASK_ID and SLURM_ARRAY_TASK_COUNT when
    /// they are set (the array's first task is shard 1).
    #[arg(long, value_name = "K/N")]
    pub shard: Option<String>,
    /// Validate every run's spec and print the plan, without running.
    #[arg(long)]
    pub check: bool,
    /// Print nothing but errors.
    #[arg(long, short)]
    pub quiet: bool,
    /// Draw no figures of the kept runs.
    #[arg(long)]
    pub no_figures: bool,
    /// How the kept runs write their time histories: `csv` or `parquet` (the table of runs is
    /// written in both).
    #[arg(long, value_enum, default_value_t = super::run::Format::Csv)]
    pub format: super::run::Format,
    /// Runs evaluated side by side on one thread, one per SIMD lane: 1 or 4 (default: 4 where
    /// it pays: the sweep varies only initial conditions and seeds of a fixed-step run without
    /// links or a state-dependent schedule, and every part has a lane form; `--check` says).
    /// Each run's row is the same with either.
    #[arg(long, value_name = "1|4", value_parser = parse_lanes)]
    pub lanes: Option<LaneWidth>,
}

fn parse_lanes(text: &str) -> Result<LaneWidth, String> {
    text.trim()
        .parse::<usize>()
        .ok()
        .and_then(LaneWidth::from_count)
        .ok_or_else(|| format!("`{text}` is not a lane width: 1 (one run at a time) or 4 (four runs side by side)"))
}

/// The subcommands of `cohort sweep`.
#[derive(Subcommand)]
pub enum SweepCommand {
    /// Join the shards of a sweep folder into the table a single run writes.
    Merge(super::sweep_merge::MergeArgs),
}

fn shard_of(args: &SweepArgs) -> Result<Option<Shard>, Failure> {
    if let Some(s) = &args.shard {
        return Shard::parse(s, "--shard").map(Some).map_err(Failure::Sweep);
    }
    match (std::env::var("SLURM_ARRAY_TASK_ID"), std::env::var("SLURM_ARRAY_TASK_COUNT")) {
        (Ok(id), Ok(count)) => {
            // the array's first task is the first shard, whether the array counts from 0 or 1
            let min = std::env::var("SLURM_ARRAY_TASK_MIN").ok().and_then(|m| m.parse::<usize>().ok()).unwrap_or(0);
            let id = id.trim().parse::<usize>().map(|i| (i.saturating_sub(min) + 1).to_string()).unwrap_or(id);
            Shard::parse(&format!("{id}/{count}"), "SLURM_ARRAY_TASK_ID / SLURM_ARRAY_TASK_COUNT")
                .map(Some)
                .map_err(Failure::Sweep)
        }
        _ => Ok(None),
    }
}

/// Runs a sweep.
pub fn sweep(args: SweepArgs) -> Result<(), Failure> {
    if let Some(SweepCommand::Merge(m)) = args.command {
        return super::sweep_merge::merge(m);
    }
    let Some(file) = args.sweep.clone() else {
        return Err(Failure::Sweep("name a sweep file: `cohort sweep SWEEP.ron`".into()));
    };
    let started = Instant::now();
    let shard = shard_of(&args)?;
    let sweep = SweepFile::read(&file).map_err(|e| Failure::Sweep(e.to_string()))?;
    let stem = file.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| sweep.name.clone());
    let out = args.out.clone().unwrap_or_else(|| PathBuf::from("runs").join(stem));
    let prepared = PreparedSweep::new(sweep).map_err(|e| match e {
        cohort::sweep::SweepError::Base(e) => Failure::Spec(e),
        e => Failure::Sweep(e.to_string()),
    })?;
    prepared.check_keep().map_err(Failure::Sweep)?;
    let select = |k: usize| shard.is_none_or(|s| s.holds(k));
    let chosen = (0..prepared.runs.len()).filter(|&k| select(k)).count();
    let threads =
        args.threads.unwrap_or_else(|| std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1)).max(1);
    let invalid = prepared.validate(if args.check { &(|_| true) as &(dyn Fn(usize) -> bool + Sync) } else { &select });
    if !invalid.is_empty() {
        return Err(Failure::Sweep(cohort::sweep::SweepError::Invalid { runs: invalid }.to_string()));
    }
    if args.check {
        let mut text = plan_text(&prepared, shard, chosen);
        text.push_str(&lanes_text(&prepared, args.lanes.unwrap_or_else(|| prepared.widest_that_pays())));
        text.push('\n');
        super::say(text);
        return Ok(());
    }

    let bar = progress_bar(chosen as u64, args.quiet);
    let mut prepared = prepared;
    prepared.stop = super::interrupt::stop_flag();
    prepared.kept_format = args.format.into();
    if let Some(lanes) = args.lanes {
        prepared.lanes = lanes;
    }
    let said = std::sync::atomic::AtomicBool::new(false);
    let runs_dir = out.join("runs");
    let outcome = prepared
        .run_whole(&file, threads, shard, &runs_dir, started, || {
            bar.inc(1);
            if prepared.stop.load(std::sync::atomic::Ordering::Relaxed) && !said.swap(true, std::sync::atomic::Ordering::Relaxed) && !args.quiet {
                bar.suspend(|| eprintln!("\ninterrupted: no new run starts; the running ones stop at their next step (Ctrl-C again quits at once)"));
            }
        })
        .map_err(|e| Failure::Output(e.to_string()))?;
    bar.finish_and_clear();
    let SweepOutcome { rows, table, record } = outcome;
    let (kept, interrupted, wall) = (record.kept.clone(), record.interrupted, record.wall_time_s);
    output::write(&out, shard, &table, &rows, &record).map_err(|e| Failure::Output(e.to_string()))?;
    if !args.no_figures {
        for k in &kept {
            crate::figures::draw_all(&runs_dir.join(k.to_string())).map_err(|e| Failure::Output(e.to_string()))?;
        }
    }
    if !args.quiet {
        let count = |s: Status| rows.iter().filter(|r| r.status == s).count();
        let mean = rows.iter().map(|r| r.wall_time).sum::<f64>() / rows.len().max(1) as f64;
        super::say(format!(
            "{}{}: {} runs{} on {threads} threads in {wall:.2} s ({mean:.3} s per run on one thread): {} ok, {} diverged, {} failed\n  {}\n  wrote {}/{}.csv, .parquet{}\n",
            if interrupted { "interrupted: " } else { "" },
            prepared.sweep.name,
            rows.len(),
            shard
                .map(|s| format!(" (shard {} of {}, of {})", s.number, s.count, prepared.runs.len()))
                .unwrap_or_default(),
            count(Status::Ok),
            count(Status::Diverged),
            count(Status::Failed),
            lanes_text(&prepared, prepared.lanes),
            out.display(),
            output::stem(shard),
            if kept.is_empty() { String::new() } else { format!("; kept runs {:?} in {}", kept, runs_dir.display()) },
        ));
    }
    if interrupted {
        return Err(Failure::Interrupted(format!(
            "the sweep stopped after {} of its {chosen} runs; their rows are in {}",
            rows.len(),
            out.display()
        )));
    }
    Ok(())
}

fn plan_text(p: &PreparedSweep, shard: Option<Shard>, chosen: usize) -> String {
    let mut out = format!(
        "{}: {} runs of {} (seed {}, seeds {:?}), every spec valid{}\n  varied columns: {}\n",
        p.sweep.name,
        p.runs.len(),
        p.sweep.base.display(),
        p.sweep.plan.seed,
        p.sweep.plan.seeds,
        shard.map(|s| format!("; shard {} of {} runs {chosen} of them", s.number, s.count)).unwrap_or_default(),
        if p.varied.is_empty() {
            "none".into()
        } else {
            p.varied.iter().map(|c| c.name.as_str()).collect::<Vec<_>>().join(", ")
        },
    );
    for r in p.runs.iter().take(5) {
        out.push_str(&format!("  run {}: seed {}, {}\n", r.index, r.seed.0, PreparedSweep::describe(r)));
    }
    if p.runs.len() > 5 {
        out.push_str(&format!("  ... {} more\n", p.runs.len() - 5));
    }
    if let Some((metric, paths)) = &p.sensitivity {
        out.push_str(&format!(
            "  sensitivity: each run adds {metric} and its derivatives with respect to {} (one run over dual numbers per four)\n",
            paths.iter().map(|p| format!("`{p}`")).collect::<Vec<_>>().join(", ")
        ));
    }
    out
}

/// How the runs are evaluated: in lanes, or alone and why.
fn lanes_text(p: &PreparedSweep, lanes: LaneWidth) -> String {
    match (lanes, &p.packing, &p.part_without_lanes) {
        (LaneWidth::Four, Some(why), _) => format!("lanes: each run alone, because {why}"),
        (LaneWidth::Four, None, None) => {
            "lanes: 4 runs side by side on each thread (runs kept with their outputs run alone)".into()
        }
        (LaneWidth::Four, None, Some(part)) => format!(
            "lanes: 4 runs side by side on each thread (asked by --lanes 4; the part {part} has no lane form and runs one lane at a time, slower than each run alone)"
        ),
        (LaneWidth::One, Some(why), _) => format!("lanes: each run alone ({why})"),
        (LaneWidth::One, None, Some(part)) => format!(
            "lanes: each run alone (the runs could share lanes, but the part {part} has no lane form: `--lanes 4` runs it one lane at a time, slower)"
        ),
        (LaneWidth::One, None, None) => "lanes: each run alone (--lanes 1)".into(),
    }
}

fn progress_bar(runs: u64, quiet: bool) -> ProgressBar {
    if quiet || !std::io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::new(runs);
    bar.set_style(
        ProgressStyle::with_template("{spinner} runs [{bar:40}] {pos}/{len}  {per_sec}  eta {eta}")
            .unwrap_or_else(|_| ProgressStyle::default_bar())
            .progress_chars("=> "),
    );
    bar
}
