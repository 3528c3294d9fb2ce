//! Sweeps that keep their word (issue 27): a mistyped path is an error in the sweep file, with
//! the names that exist; a list asked for a field hints at `[0]`; an unreadable `base` is named;
//! every invalid run is listed with its index, its values and its place in the sweep file; a
//! seed that the sweep writes is the run's seed, in one column; runs that differ only in grid
//! values draw the same noise unless `seeds: PerRun`; a kept run that diverged has its
//! `summary.json`; a diverged run's simulation time is measured.

use crate::util;

use std::path::{Path, PathBuf};
use std::process::Command;

use cohort::random::RunSeed;
use cohort::sweep::metrics::Status;
use cohort::sweep::table::Table;
use cohort::sweep::value::Cell;
use cohort::sweep::{PreparedSweep, SweepError, SweepFile};

fn temp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("cohort-sweep-word-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// A sweep file over a spec of `specs/`; its body starts on line 3.
fn sweep_file(dir: &Path, spec: &str, body: &str) -> PathBuf {
    let base = util::root().join("specs").join(spec);
    let path = dir.join("sweep.ron");
    std::fs::write(&path, format!("(\n    base: {:?},\n{body}\n)\n", base.display().to_string())).unwrap();
    path
}

fn prepare(path: &Path) -> Result<PreparedSweep, SweepError> {
    PreparedSweep::new(SweepFile::read(path).unwrap_or_else(|e| panic!("{e}")))
}

fn cohort(args: &[&str], dir: &Path) -> (bool, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_cohort")).args(args).current_dir(dir).output().expect("cohort runs");
    (out.status.success(), format!("{}{}", String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr)))
}

fn column(t: &Table, name: &str) -> Vec<Cell> {
    let c = t.column(name).unwrap_or_else(|| panic!("a column `{name}`"));
    t.rows.iter().map(|r| r[c].clone()).collect()
}

fn float(c: &Cell) -> f64 {
    c.as_f64().unwrap_or_else(|| panic!("a number: {c:?}"))
}

#[test]
fn a_mistyped_path_is_located_in_the_sweep_file_with_the_names_that_exist() {
    let dir = temp("mistyped");
    let line = r#"    vary: [Grid({"templates.quadrotor.observer.RangeObserver.gama": [1.0]})],"#;
    let Err(e @ SweepError::Path { .. }) = prepare(&sweep_file(&dir, "paper_section5.ron", line)) else {
        panic!("a path error")
    };
    let SweepError::Path { error, location, file } = &e else { unreachable!() };
    assert_eq!(file, &dir.join("sweep.ron"));
    // line 3, at the path's opening quote
    assert_eq!(location.as_ref().map(|l| (l.line, l.column)), Some((3, 18)));
    assert!(error.message.contains("has no field or variant `gama`"), "{e}");
    for name in ["`alpha`", "`gamma`", "`sign`", "`initial_range`"] {
        assert!(error.message.contains(name), "{name} is listed: {e}");
    }
    assert!(e.to_string().starts_with(&format!("{}:3:18: ", dir.join("sweep.ron").display())), "{e}");
    assert!(!e.to_string().contains("paper_section5.ron"), "not reported against the base: {e}");
    // through a `*`: located at the path as written
    let line = r#"    set: {"templates.*.observer.RangeObserver.gama": 1.0},"#;
    let Err(SweepError::Path { error, location, .. }) = prepare(&sweep_file(&dir, "paper_section5.ron", line)) else {
        panic!("a path error")
    };
    assert_eq!(location.map(|l| (l.line, l.column)), Some((3, 11)));
    assert!(error.message.contains("`gamma`"), "{error}");
    // a field the spec leaves at its default is known to its type, and is inserted
    let line =
        r#"    set: {"time.duration": 0.01, "time.integrator": Rk4, "agents[uav2].initial.euler": (0.0, 0.0, 0.1)},"#;
    let p = prepare(&sweep_file(&dir, "paper_section5.ron", line)).unwrap_or_else(|e| panic!("{e}"));
    let text = p.text(&p.runs[0]).unwrap();
    assert!(text.contains("integrator: Rk4") && text.contains("euler: (0.0, 0.0, 0.1)"), "{text}");
    // a mistyped top-level field, and a step into a number
    let line = r#"    set: {"tme.duration": 1.0},"#;
    let Err(SweepError::Path { error, .. }) = prepare(&sweep_file(&dir, "paper_section5.ron", line)) else {
        panic!("a path error")
    };
    assert!(error.message.starts_with("the spec has no field or variant `tme`"), "{error}");
    assert!(error.message.contains("`time`") && error.message.contains("`topology`"), "{error}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_list_asked_for_a_plugin_hints_at_its_index() {
    let dir = temp("hint");
    let line = r#"    vary: [Grid({"templates.quadrotor.edge_sensors.Noisy.rate": [10.0, 30.0]})],"#;
    let Err(e @ SweepError::Path { .. }) = prepare(&sweep_file(&dir, "paper_section5_real.ron", line)) else {
        panic!("a path error")
    };
    let text = e.to_string();
    assert!(text.contains("`templates.quadrotor.edge_sensors` is a list, which has no `Noisy`"), "{text}");
    assert!(text.contains("pick the item first: `templates.quadrotor.edge_sensors[0].Noisy`"), "{text}");
    assert!(text.contains("`templates.quadrotor.edge_sensors[*].Noisy` for every item"), "{text}");
    assert!(text.starts_with(&format!("{}:3:18:", dir.join("sweep.ron").display())), "{text}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn an_unreadable_base_is_named_and_located() {
    let dir = temp("base");
    let file = dir.join("sweep.ron");
    std::fs::write(&file, "(\n    base: \"broken/../hetero4.ron\",\n    vary: [],\n)\n").unwrap();
    let Err(e @ SweepError::BaseUnreadable { .. }) = prepare(&file) else { panic!("a base error") };
    let text = e.to_string();
    assert!(text.starts_with(&format!("{}:2:11: base: cannot read", file.display())), "{text}");
    assert!(text.contains("hetero4.ron") && text.contains("relative to the sweep file's folder"), "{text}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn every_invalid_run_is_listed_with_its_index_values_and_place_the_first_included() {
    let dir = temp("first");
    let line = r#"    vary: [Zip({"templates.quadrotor.observer.RangeObserver.gamma": [-1.0, 5.0, -2.0]})],"#;
    let file = sweep_file(&dir, "paper_section5.ron", line);
    let Err(e @ SweepError::Invalid { .. }) = prepare(&file) else { panic!("invalid runs") };
    let SweepError::Invalid { runs } = &e else { unreachable!() };
    assert_eq!(runs.iter().map(|r| r.index).collect::<Vec<_>>(), [0, 2]);
    assert_eq!(runs[0].values, "templates.quadrotor.observer.RangeObserver.gamma = -1.0");
    // the value the error points into is written at the gamma path: line 3, column 17
    assert_eq!(runs[0].location.as_ref().map(|l| (l.line, l.column)), Some((3, 17)));
    assert!(runs[0].error.contains("field `gamma` must be a positive number, got -1"), "{}", runs[0].error);
    let text = e.to_string();
    let first = format!("run 0 (templates.quadrotor.observer.RangeObserver.gamma = -1.0; {}:3:17): ", file.display());
    assert!(text.starts_with("2 of the sweep's runs have an invalid spec:") && text.contains(&first), "{text}");
    assert!(text.contains("run 2 (templates.quadrotor.observer.RangeObserver.gamma = -2.0; "), "{text}");
    // the command line says the same, and no snippet of the unedited base
    let (ok, out) = cohort(&["sweep", file.to_str().unwrap(), "--check"], &dir);
    assert!(!ok && out.contains(&first), "{out}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_seed_the_sweep_writes_is_the_runs_seed_in_one_column() {
    let dir = temp("seed");
    let varied = sweep_file(
        &dir,
        "paper_section5_real.ron",
        r#"    set: {"time.duration": 0.3},
    vary: [Grid({"seed": [3, 4]})],
    keep: [0],"#,
    );
    let (ok, out) = cohort(&["sweep", varied.to_str().unwrap(), "--out", "varied", "--no-figures", "-q"], &dir);
    assert!(ok, "{out}");
    let csv = std::fs::read_to_string(dir.join("varied/runs.csv")).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    assert_eq!(header.iter().filter(|c| **c == "seed").count(), 1, "{header:?}");
    assert_eq!(&header[..2], ["index", "seed"]);
    let seeds: Vec<&str> = csv.lines().skip(1).map(|l| l.split(',').nth(1).unwrap()).collect();
    assert_eq!(seeds, ["3", "4"]);
    // the run's spec and its summary say seed 3
    let spec = std::fs::read_to_string(dir.join("varied/runs/0/spec.ron")).unwrap();
    assert!(spec.contains("seed: 3,") && !spec.contains("seed: 1,"), "the run's spec: {spec}");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("varied/runs/0/summary.json")).unwrap()).unwrap();
    assert_eq!(summary["seed"], 3);
    let record: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("varied/sweep.json")).unwrap()).unwrap();
    assert_eq!(record["varied"], serde_json::json!(["seed"]));

    // `set: {"seed": 3}` is honoured: the same noise, the same numbers as the varied seed 3;
    // seed 4 draws other noise
    let p = prepare(&varied).unwrap();
    let grid = p.table(&p.run_all(2, |_| true, &dir.join("kept"), || {}).unwrap());
    let fixed = prepare(&sweep_file(
        &temp("seed-set"),
        "paper_section5_real.ron",
        r#"    set: {"time.duration": 0.3, "seed": 3},"#,
    ))
    .unwrap();
    assert_eq!(fixed.runs[0].seed, RunSeed(3));
    let one = fixed.table(&fixed.run_all(1, |_| true, &dir.join("kept1"), || {}).unwrap());
    assert_eq!(one.columns, grid.columns);
    assert_eq!(one.rows[0][1..], grid.rows[0][1..], "set and varied seed 3 give the same run");
    let range = column(&grid, "range_final_error");
    assert!(
        float(&range[0]) > 0.0 && float(&range[0]) != float(&range[1]),
        "seeds 3 and 4 draw other noise: {range:?}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn runs_that_differ_only_in_grid_values_share_their_noise_unless_per_run() {
    let dir = temp("crn");
    // the grid's value (the report's range tolerance) does not act on the dynamics: with common
    // seeds, runs of one draw are the same run; the draws differ
    let body = |seeds: &str| {
        format!(
            r#"    seed: 9,{seeds}
    set: {{"time.duration": 0.3}},
    vary: [
        Grid({{"report.range_tolerance": [0.01, 0.02]}}),
        Random(draws: 2, per: {{"agents[uav2].initial.position": Offset(Uniform(-0.1, 0.1))}}),
    ],"#
        )
    };
    let common = prepare(&sweep_file(&dir, "paper_section5_real.ron", &body(""))).unwrap();
    let seeds: Vec<RunSeed> = common.runs.iter().map(|r| r.seed).collect();
    let draw = |j: u64| RunSeed::for_run(9, j);
    assert_eq!(seeds, [draw(0), draw(1), draw(0), draw(1)], "the seed follows the draw only");
    let t = common.table(&common.run_all(2, |_| true, &dir, || {}).unwrap());
    assert_eq!(column(&t, "seed"), seeds.iter().map(|s| Cell::Int(s.0 as i64)).collect::<Vec<_>>());
    let (range, formation) = (column(&t, "range_final_error"), column(&t, "formation_final_error"));
    assert_eq!(range[0], range[2], "one draw, two grid values: the same noise");
    assert_eq!(formation[1], formation[3]);
    assert_ne!(range[0], range[1], "two draws differ");

    let per_run =
        prepare(&sweep_file(&temp("crn-per"), "paper_section5_real.ron", &body("\n    seeds: PerRun,"))).unwrap();
    let seeds: Vec<RunSeed> = per_run.runs.iter().map(|r| r.seed).collect();
    assert_eq!(seeds, (0..4).map(|k| RunSeed::for_run(9, k)).collect::<Vec<_>>());
    let t = per_run.table(&per_run.run_all(2, |_| true, &dir, || {}).unwrap());
    let range = column(&t, "range_final_error");
    assert_ne!(range[0], range[2], "per-run seeds: other noise at the other grid value");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_kept_run_that_diverged_has_its_summary_and_its_simulation_time() {
    let dir = temp("diverged");
    let file = sweep_file(
        &dir,
        "paper_section5.ron",
        r#"    set: {"time.duration": 3.0, "time.sample_period": 0.25},
    vary: [Zip({"time.step": [0.002, 0.25]})],
    keep: [1],"#,
    );
    let (ok, out) = cohort(&["sweep", file.to_str().unwrap(), "--out", "out", "--no-figures", "-q"], &dir);
    assert!(ok, "{out}");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("out/runs/1/summary.json")).unwrap()).unwrap();
    assert_eq!(summary["run"], 1);
    assert_eq!(summary["status"], "diverged");
    assert_eq!(summary["t_reached"], 0.25);
    let error = summary["error"].as_str().unwrap();
    assert!(error.starts_with("at t = 0.25 s") && error.contains("singularity"), "{error}");
    // what it recorded until it stopped: the sample at t = 0 (the one at 0.25 s is out of bounds)
    assert_eq!(
        (&summary["summary"]["samples"], &summary["summary"]["duration"]),
        (&1.into(), &0.0.into()),
        "{summary}"
    );
    assert_eq!(summary["steps"], 1);
    assert!(summary["summary"]["agents"].as_array().is_some_and(|a| a.len() == 5), "{summary}");
    // timing.csv: the diverged run's simulation took time, less than its whole run
    let timing = std::fs::read_to_string(dir.join("out/timing.csv")).unwrap();
    let row: Vec<&str> = timing.lines().nth(2).unwrap().split(',').collect();
    assert_eq!(&row[..2], ["1", "diverged"], "{timing}");
    let (wall, simulate): (f64, f64) = (row[2].parse().unwrap(), row[3].parse().unwrap());
    assert!(simulate > 0.0 && simulate <= wall, "simulate_s {simulate} in (0, wall_time_s {wall}]");
    // in memory as well
    let p = prepare(&file).unwrap();
    let rows = p.run_all(1, |k| k == 1, &dir.join("again"), || {}).unwrap();
    assert_eq!(rows[0].status, Status::Diverged);
    assert!(rows[0].simulate_time > 0.0 && rows[0].simulate_time <= rows[0].wall_time);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn shards_count_from_one() {
    let dir = temp("shards");
    let file = sweep_file(
        &dir,
        "paper_section5.ron",
        r#"    set: {"time.duration": 0.05},
    vary: [Grid({"templates.quadrotor.observer.RangeObserver.gamma": [3.0, 4.0, 5.0]})],"#,
    );
    let file = file.to_str().unwrap();
    let (ok, out) = cohort(&["sweep", file, "--out", "s", "--shard", "0/2", "-q"], &dir);
    assert!(!ok && out.contains("shards count from 1") && out.contains("`1/2` is the first of 2"), "{out}");
    assert!(!dir.join("s").exists(), "nothing is run for a shard that does not exist");
    let help = cohort(&["sweep", "--help"], &dir).1;
    assert!(help.contains("counted from 1") && help.contains("--shard 1/3"), "{help}");
    for k in ["1/2", "2/2"] {
        let (ok, out) = cohort(&["sweep", file, "--out", "s", "--shard", k, "-q"], &dir);
        assert!(ok, "{out}");
    }
    let indices = |name: &str| -> Vec<String> {
        let text = std::fs::read_to_string(dir.join("s").join(name)).unwrap();
        text.lines().skip(1).map(|l| l.split(',').next().unwrap().to_string()).collect()
    };
    assert_eq!(indices("shard-1-of-2.csv"), ["0", "2"]);
    assert_eq!(indices("shard-2-of-2.csv"), ["1"]);
    let record: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("s/shard-2-of-2.json")).unwrap()).unwrap();
    assert_eq!(record["shard"], serde_json::json!([2, 2]));
    let (ok, out) = cohort(&["sweep", "merge", "s"], &dir);
    assert!(ok && out.contains("merged 3 runs"), "{out}");
    assert_eq!(indices("runs.csv"), ["0", "1", "2"]);
    let _ = std::fs::remove_dir_all(&dir);
}
