//! The speed of a sweep (`docs/sweeps.md`): `specs/sweeps/bench_1000.ron`, the paper run with
//! every initial position perturbed by U(-0.5, 0.5) m per component.
//!
//! `cargo bench --bench sweep -- [--draws K] [--rounds R] [--all]`:
//! - the first K runs (default 100) on one thread and on two, R rounds interleaved (default 3),
//!   with the medians and their ratio;
//! - the overhead of a run: its wall time (spec editing, parsing, assembly, the simulation with
//!   its summary, the metrics and the row) less its simulation, against its simulation;
//! - with `--all`, the whole sweep of 1,000 runs once on every core.

use std::path::Path;
use std::time::{Duration, Instant};

use cohort::sweep::{PreparedSweep, RunRow, SweepFile};
use cohort_plugins as _;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// Runs the sweep's runs below `draws` on `threads` threads: the wall time and the rows.
fn sweep_on(prepared: &PreparedSweep, draws: usize, threads: usize) -> (Duration, Vec<RunRow>) {
    let nowhere = std::env::temp_dir().join("cohort-bench-sweep-keeps-nothing");
    let started = Instant::now();
    let rows = prepared.run_all(threads, |k| k < draws, &nowhere, || {}).expect("the sweep's threads start");
    let wall = started.elapsed();
    assert!(rows.iter().all(|r| r.status == cohort::sweep::metrics::Status::Ok), "every run of the sweep ends ok");
    (wall, rows)
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).filter(|a| a != "--bench").collect();
    let value =
        |name: &str| args.iter().position(|a| a == name).and_then(|k| args.get(k + 1)).and_then(|v| v.parse().ok());
    let draws: usize = value("--draws").unwrap_or(100).max(1);
    let rounds: usize = value("--rounds").unwrap_or(3).max(1);
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("specs/sweeps/bench_1000.ron");
    let prepared = PreparedSweep::new(SweepFile::read(&path).expect("bench_1000.ron reads")).expect("the sweep plans");
    let draws = draws.min(prepared.runs.len());
    assert!(prepared.validate(|k| k < draws).is_empty(), "every run's spec is valid");

    println!("sweep of {draws} perturbed paper runs, 1 and 2 threads ({rounds} rounds, interleaved):");
    let (mut one, mut two, mut overhead) = (Vec::new(), Vec::new(), Vec::new());
    for _ in 0..rounds {
        for (threads, times) in [(1, &mut one), (2, &mut two)] {
            let (wall, rows) = sweep_on(&prepared, draws, threads);
            times.push(wall.as_secs_f64());
            if threads == 1 {
                // on one thread no other run competes for the core: wall time less simulation
                // is the run's own overhead
                overhead.extend(rows.iter().map(|r| (r.wall_time - r.simulate_time) / r.simulate_time));
            }
        }
    }
    let (a, b) = (median(one), median(two));
    println!("  1 thread   {a:>8.2} s   {:>7.1} ms per run", a / draws as f64 * 1e3);
    println!("  2 threads  {b:>8.2} s   {:>7.1} ms per run   speedup {:.2}x", b / draws as f64 * 1e3, a / b);
    println!(
        "  overhead per run (editing, parsing, assembly, metrics, row) against its simulation: median {:.2} %",
        median(overhead) * 100.0
    );

    if args.iter().any(|a| a == "--all") {
        let cores = std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1);
        let (wall, rows) = sweep_on(&prepared, prepared.runs.len(), cores);
        println!("all {} runs on {cores} threads: {:.1} s", rows.len(), wall.as_secs_f64());
    }
}
