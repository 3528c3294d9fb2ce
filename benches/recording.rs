//! What recording costs: the paper run (20 s at 1 ms) without recorders, with the summary alone,
//! with the CSV files and the summary, with the Parquet files and the summary, and with the
//! Rerun recording at the paper's 10 ms and at every step.
//!
//! `cargo bench --bench recording` (add `-- --runs 11` for more repetitions). The cases are
//! run round-robin, so that a slow moment of a shared machine hits all of them; the table gives
//! the median wall time of each, its ratio to the simulation alone, and the size of what it
//! wrote.

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use cohort::prelude::*;
use cohort_plugins as _;

#[derive(Clone, Copy, Debug, PartialEq)]
enum Case {
    Simulation,
    SummaryOnly,
    CsvAndSummary,
    ParquetAndSummary,
    #[cfg(feature = "rerun")]
    Rerun10ms,
    #[cfg(feature = "rerun")]
    RerunEveryStep,
}

fn dir_size(dir: &Path) -> u64 {
    std::fs::read_dir(dir)
        .map(|entries| entries.filter_map(|e| e.ok()).filter_map(|e| e.metadata().ok()).map(|m| m.len()).sum())
        .unwrap_or(0)
}

/// One run of the case; returns its wall time (assembly excluded) and the bytes it wrote.
fn run(case: Case, loaded: &LoadedSpec, out: &Path) -> (Duration, u64) {
    let _ = std::fs::remove_dir_all(out);
    std::fs::create_dir_all(out).unwrap();
    let net = Model::assemble(loaded).unwrap();
    let time = loaded.spec.time.clone();
    let started = Instant::now();
    let mut sim = Simulation::new(net, time.clone());
    match case {
        Case::Simulation => {
            sim.run(&mut [], |_| {}).unwrap();
        }
        Case::SummaryOnly => {
            let mut summary = SummaryRecorder::new("bench", loaded.spec.report.clone());
            sim.run(&mut [&mut summary], |_| {}).unwrap();
        }
        Case::CsvAndSummary | Case::ParquetAndSummary => {
            let format = if case == Case::CsvAndSummary { TableFormat::Csv } else { TableFormat::Parquet };
            let mut tables = TableRecorder::with_format(out, format);
            let mut summary = SummaryRecorder::new("bench", loaded.spec.report.clone());
            sim.run(&mut [&mut tables, &mut summary], |_| {}).unwrap();
        }
        #[cfg(feature = "rerun")]
        Case::Rerun10ms | Case::RerunEveryStep => {
            use cohort::record::rerun::{RerunRecorder, RerunSink};
            let mut spec = loaded.spec.recording.clone();
            if case == Case::RerunEveryStep {
                spec.period = Some(cohort::spec::Positive::new(time.step).expect("the step is positive"));
            }
            let sinks = [RerunSink::File(out.join("recording.rrd"))];
            let mut rec = RerunRecorder::new("bench", time.duration, &spec, &sinks).unwrap();
            sim.run(&mut [&mut rec], |_| {}).unwrap();
        }
    }
    (started.elapsed(), dir_size(out))
}

fn main() {
    let runs: usize = std::env::args().skip_while(|a| a != "--runs").nth(1).and_then(|n| n.parse().ok()).unwrap_or(7);
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let loaded = load_spec(root.join("specs/paper_section5.ron")).unwrap();
    let cases = [
        Case::Simulation,
        Case::SummaryOnly,
        Case::CsvAndSummary,
        Case::ParquetAndSummary,
        #[cfg(feature = "rerun")]
        Case::Rerun10ms,
        #[cfg(feature = "rerun")]
        Case::RerunEveryStep,
    ];
    let scratch = std::env::temp_dir().join(format!("cohort-bench-{}", std::process::id()));
    let mut times: Vec<Vec<Duration>> = vec![Vec::new(); cases.len()];
    let mut sizes = vec![0u64; cases.len()];
    for _ in 0..runs {
        for (k, case) in cases.iter().enumerate() {
            let (t, bytes) = run(*case, &loaded, &scratch.join(format!("{case:?}")));
            times[k].push(t);
            sizes[k] = bytes;
        }
    }
    let median = |v: &mut Vec<Duration>| {
        v.sort();
        v[v.len() / 2]
    };
    let base = median(&mut times[0].clone()).as_secs_f64();
    println!("paper run, 20 s at 1 ms (20 000 RK4 steps), median of {runs} interleaved runs:");
    println!("  {:<28} {:>10} {:>12} {:>12}", "case", "wall (s)", "vs sim only", "written");
    for (k, case) in cases.iter().enumerate() {
        let m = median(&mut times[k]).as_secs_f64();
        let label = match case {
            Case::Simulation => "simulation only".to_string(),
            Case::SummaryOnly => "summary only".to_string(),
            Case::CsvAndSummary => "CSV + summary at 10 ms".to_string(),
            Case::ParquetAndSummary => "Parquet + summary at 10 ms".to_string(),
            #[cfg(feature = "rerun")]
            Case::Rerun10ms => "Rerun file at 10 ms".to_string(),
            #[cfg(feature = "rerun")]
            Case::RerunEveryStep => "Rerun file at every step".to_string(),
        };
        let written = if sizes[k] == 0 { "-".to_string() } else { format!("{:.2} MB", sizes[k] as f64 / 1e6) };
        println!("  {label:<28} {m:>10.3} {:>11.2}x {written:>12}", m / base);
    }
    println!("  (recording's own cost = its wall time minus the simulation's)");
    let _ = std::fs::remove_dir_all(&scratch);
}
