//! Sweeps: the same rows whatever the threads and the shards, run k the same in any sweep,
//! located errors, a diverging run as a row.

use crate::util;

use std::path::{Path, PathBuf};
use std::process::Command;

use cohort::sweep::metrics::Status;
use cohort::sweep::value::Cell;
use cohort::sweep::{PreparedSweep, SweepError, SweepFile};

fn temp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("cohort-sweep-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// A sweep file next to the paper spec's folder (its base is relative to it).
fn sweep_file(dir: &Path, body: &str) -> PathBuf {
    let base = util::root().join("specs/paper_section5.ron");
    let path = dir.join("sweep.ron");
    std::fs::write(&path, format!("(\n    base: {:?},\n{body}\n)\n", base.display().to_string())).unwrap();
    path
}

fn prepare(path: &Path) -> Result<PreparedSweep, SweepError> {
    PreparedSweep::new(SweepFile::read(path).unwrap_or_else(|e| panic!("{e}")))
}

/// Short paper runs (2 s) with perturbed initial positions and a varied observer gain.
const PERTURBED: &str = r#"    seed: 11,
    set: {"time.duration": 2.0},
    vary: [
        Grid({"templates.quadrotor.observer.RangeObserver.gamma": [3.0, 5.0]}),
        Random(draws: 3, per: {"agents[*].initial.position": Offset(Uniform(-0.5, 0.5))}),
    ],"#;

fn cohort(args: &[&str], dir: &Path) -> String {
    let out = Command::new(env!("CARGO_BIN_EXE_cohort")).args(args).current_dir(dir).output().expect("cohort runs");
    let text = format!("{}{}", String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
    assert!(out.status.success(), "cohort {args:?}: {text}");
    text
}

#[test]
fn the_rows_do_not_depend_on_threads_or_shards() {
    let dir = temp("threads");
    let file = sweep_file(&dir, PERTURBED);
    let p = prepare(&file).unwrap();
    assert_eq!(p.runs.len(), 6);
    let one = p.table(&p.run_all(1, |_| true, &dir, || {}).unwrap());
    let two = p.table(&p.run_all(2, |_| true, &dir, || {}).unwrap());
    assert_eq!(one, two);
    // the grid's gamma varies slowest, the draws fastest, and the draws repeat at each gamma
    let gamma = one.column("templates.quadrotor.observer.RangeObserver.gamma").unwrap();
    let x = one.column("agents[uav2].initial.position[0]").unwrap();
    let values: Vec<(Cell, Cell)> = one.rows.iter().map(|r| (r[gamma].clone(), r[x].clone())).collect();
    assert_eq!(values[0].0, Cell::Float(3.0));
    assert_eq!(values[3].0, Cell::Float(5.0));
    assert_eq!(values[0].1, values[3].1, "common random numbers across the grid");
    assert_ne!(values[0].1, values[1].1);
    let Cell::Float(x0) = values[0].1 else { panic!() };
    assert!((x0 - 3.0).abs() <= 0.5, "uav2 starts within 0.5 m of x = 3: {x0}");
    // every run finished and the final formation errors differ between perturbations
    let status = one.column("status").unwrap();
    assert!(one.rows.iter().all(|r| r[status] == Cell::Text("ok".into())));
    let (t_end, final_error) = (one.column("t_end").unwrap(), one.column("formation_final_error").unwrap());
    let finals: Vec<f64> = one
        .rows
        .iter()
        .map(|r| {
            assert_eq!(r[t_end], Cell::Float(2.0), "the run reached 2 s");
            let Cell::Float(e) = r[final_error] else { panic!("a final formation error: {:?}", r[final_error]) };
            e
        })
        .collect();
    // at 2 s the formation is still forming: measured 2.68 to 2.74 m; bound 10 % around them
    assert!(finals.iter().all(|e| (2.4..3.0).contains(e)), "final formation errors {finals:?}");
    for w in finals.windows(2) {
        assert_ne!(w[0], w[1], "the perturbations give different runs: {finals:?}");
    }

    // on the command line: the whole sweep, and three shards merged, give the same bytes
    let file = file.to_str().unwrap();
    cohort(&["sweep", file, "--out", "whole", "--threads", "2", "-q"], &dir);
    for k in 1..=3 {
        cohort(&["sweep", file, "--out", "sharded", "--threads", "1", "--shard", &format!("{k}/3"), "-q"], &dir);
    }
    let merged = cohort(&["sweep", "merge", "sharded"], &dir);
    assert!(merged.contains("merged 6 runs"), "{merged}");
    let whole = std::fs::read(dir.join("whole/runs.csv")).unwrap();
    assert_eq!(whole, std::fs::read(dir.join("sharded/runs.csv")).unwrap());
    let shard1 = std::fs::read_to_string(dir.join("sharded/shard-2-of-3.csv")).unwrap();
    let indices: Vec<&str> = shard1.lines().skip(1).map(|l| l.split(',').next().unwrap()).collect();
    assert_eq!(indices, ["1", "4"]);
    // the table written is the table computed
    let lines: Vec<&str> = std::str::from_utf8(&whole).unwrap().lines().collect();
    assert_eq!(lines.len(), 7);
    assert!(
        lines[0].starts_with(
            "index,seed,templates.quadrotor.observer.RangeObserver.gamma,agents[uav1].initial.position[0]"
        )
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn run_k_is_the_same_in_a_sweep_of_3_or_300() {
    let dir = temp("k");
    let body = |n: usize| {
        format!(
            r#"    seed: 5,
    set: {{"time.duration": 1.0}},
    vary: [Random(draws: {n}, per: {{"agents[*].initial.position": Offset(Normal(0.0, 0.3)), "templates.auv.observer.RangeObserver.alpha": LogUniform(1.0, 10.0)}})],"#
        )
    };
    let small = prepare(&sweep_file(&temp("k3"), &body(3))).unwrap();
    let large = prepare(&sweep_file(&temp("k300"), &body(300))).unwrap();
    assert_eq!(small.runs[2], large.runs[2]);
    assert_ne!(large.runs[2].varied, large.runs[3].varied);
    let a = small.run_one(&small.runs[2], None);
    let b = large.run_one(&large.runs[2], None);
    assert_eq!(a.status, Status::Ok);
    assert_eq!(a.cells, b.cells);
    // log-uniform draws stay in their range
    for r in &large.runs {
        let alpha = r.varied.iter().find(|(p, _)| p.ends_with("alpha")).unwrap();
        let cohort::sweep::value::Value::Float(v) = alpha.1 else { panic!() };
        assert!((1.0..10.0).contains(&v), "{v}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_path_that_names_nothing_is_located_in_the_sweep_file() {
    let dir = temp("path");
    let file = sweep_file(&dir, "    vary: [Grid({\n        \"agents[uav9].initial.position\": [(0.0, 0.0, 0.0)]})],");
    let Err(SweepError::Path { error, location, .. }) = prepare(&file) else { panic!("a path error") };
    assert_eq!(location.map(|l| (l.line, l.column)), Some((4, 9)));
    assert!(error.message.contains("no item named `uav9`"), "{error}");
    assert!(error.message.contains("`uav1`, `uav2`, `uav3`, `uav4`, `auv5`"), "{error}");
    // a misspelt field is not inserted: its path is an error in the sweep file, with the
    // fields that exist (tests/suite/sweep_promises.rs has more)
    let file = sweep_file(&dir, r#"    vary: [Grid({"templates.quadrotor.observer.RangeObserver.gama": [1.0]})],"#);
    let Err(SweepError::Path { error, location, .. }) = prepare(&file) else { panic!("a path error") };
    assert_eq!(location.map(|l| (l.line, l.column)), Some((3, 18)));
    assert!(error.message.contains("`gama`") && error.message.contains("`gamma`"), "{error}");
    // a sweep file's own mistakes are located too
    let file = sweep_file(&dir, "    vary: [Random(draws: 3, per: {\"seed\": Uniform(2.0, 1.0)})],");
    let e = SweepFile::read(&file).unwrap_err();
    assert_eq!((e.location.line, e.location.column), (3, 43));
    assert!(e.message.contains("a <= b"), "{e}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn an_invalid_varied_value_is_reported_with_its_run() {
    let dir = temp("invalid");
    let file =
        sweep_file(&dir, r#"    vary: [Zip({"templates.quadrotor.observer.RangeObserver.gamma": [5.0, -1.0, 2.0]})],"#);
    let p = prepare(&file).unwrap();
    let bad = p.validate(|_| true);
    assert_eq!(bad.len(), 1);
    assert_eq!(bad[0].index, 1);
    assert_eq!(bad[0].values, "templates.quadrotor.observer.RangeObserver.gamma = -1.0");
    assert_eq!(bad[0].location.as_ref().map(|l| (l.line, l.column)), Some((3, 17)), "the gamma path in the sweep file");
    // the quadrotor's observer, in the base spec
    let line =
        util::paper_text().lines().position(|l| l.contains("{\"RangeObserver\": (alpha: 5.0, gamma: 5.0")).unwrap() + 1;
    assert!(
        bad[0].error.contains(&format!("field `gamma` must be a positive number, got -1 (line {line}, column 54)")),
        "{}",
        bad[0].error
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_diverging_run_is_a_row_and_the_sweep_goes_on() {
    let dir = temp("diverge");
    let file = sweep_file(
        &dir,
        r#"    set: {"time.duration": 3.0, "time.sample_period": 0.25},
    vary: [Zip({"time.step": [0.001, 0.25, 0.002]})],"#,
    );
    let p = prepare(&file).unwrap();
    let rows = p.run_all(2, |_| true, &dir, || {}).unwrap();
    let statuses: Vec<Status> = rows.iter().map(|r| r.status).collect();
    assert_eq!(statuses, [Status::Ok, Status::Diverged, Status::Ok]);
    let t = p.table(&rows);
    let (message, t_end, settle) =
        (t.column("message").unwrap(), t.column("t_end").unwrap(), t.column("formation_settle_0.05").unwrap());
    let Cell::Text(m) = &t.rows[1][message] else { panic!() };
    // with 0.25 s steps the attitude loop overshoots: the leader's pitch passes ±π/2 at the
    // first sample after t = 0, and the run stops there (it became inf at 0.75 s before `bounds`)
    assert!(m.starts_with("at t = 0.25 s") && m.contains("singularity of its roll-pitch-yaw angles"), "{m}");
    assert_eq!(t.rows[1][t_end], Cell::Float(0.25));
    assert_eq!(t.rows[1][settle], Cell::Null);
    assert_eq!(t.rows[0][t_end], Cell::Float(3.0));
    assert_eq!(t.rows[2][t_end], Cell::Float(3.0));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn kept_runs_write_their_time_histories_as_csv_or_parquet() {
    use parquet::file::reader::{FileReader, SerializedFileReader};
    let dir = temp("kept");
    let file = sweep_file(
        &dir,
        r#"    set: {"time.duration": 1.0},
    vary: [Grid({"templates.quadrotor.observer.RangeObserver.gamma": [3.0, 5.0]})],
    keep: [1],"#,
    );
    let file = file.to_str().unwrap();
    cohort(&["sweep", file, "--out", "csv", "--no-figures", "-q"], &dir);
    cohort(&["sweep", file, "--out", "parquet", "--no-figures", "-q", "--format", "parquet"], &dir);
    let (csv, parquet) = (dir.join("csv/runs/1"), dir.join("parquet/runs/1"));
    assert!(!dir.join("csv/runs/0").exists() && !dir.join("parquet/runs/0").exists(), "run 0 is not kept");
    for table in ["agents", "edges"] {
        assert!(!parquet.join(format!("{table}.csv")).exists() && !csv.join(format!("{table}.parquet")).exists());
        let lines = std::fs::read_to_string(csv.join(format!("{table}.csv"))).unwrap().lines().count();
        let reader = SerializedFileReader::new(std::fs::File::open(parquet.join(format!("{table}.parquet"))).unwrap())
            .unwrap_or_else(|e| panic!("{table}.parquet opens: {e}"));
        // 101 samples (1 s at 10 ms) of 5 agents, or of the edges
        assert_eq!(reader.metadata().file_metadata().num_rows() as usize, lines - 1, "{table}");
        if table == "agents" {
            assert_eq!(lines - 1, 101 * 5);
        }
        // the rows hold the run: finite numbers, the last sample at 1 s
        let text = std::fs::read_to_string(csv.join(format!("{table}.csv"))).unwrap();
        assert!(!text.contains("NaN") && !text.contains("inf"), "{table}.csv: every number is finite");
        assert!(text.lines().last().is_some_and(|l| l.starts_with("1,")), "{table}.csv ends at t = 1 s");
    }
    // the table of runs is the same, in both formats
    for name in ["runs.csv", "runs.parquet"] {
        assert!(dir.join("csv").join(name).exists() && dir.join("parquet").join(name).exists(), "{name}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}
