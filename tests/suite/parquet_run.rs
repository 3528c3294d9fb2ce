//! `cohort run --format parquet`: the same columns and the same numbers as the CSV files, to the
//! bit; typed columns; and a file that opens after a run that diverged or was interrupted.

use crate::util;

use std::fs::File;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::Duration;

use arrow_array::{Array, BooleanArray, Float64Array, RecordBatchReader, StringArray};
use arrow_schema::DataType;
use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;

fn scratch(tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("cohort-parquet-run-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn run(spec: &Path, out: &Path, format: &str) -> Output {
    Command::new(env!("CARGO_BIN_EXE_cohort"))
        .args(["run", spec.to_str().unwrap(), "--no-figures", "-q", "--format", format, "--out", out.to_str().unwrap()])
        .current_dir(util::root())
        .output()
        .expect("cohort runs")
}

/// A Parquet table read whole: its column names and types, and its cells as text in the CSV
/// files' form (the shortest round-trip `{}` of a number, empty for a null, `1`/`0` for a
/// boolean).
struct Cells {
    header: Vec<String>,
    types: Vec<DataType>,
    rows: Vec<Vec<String>>,
}

fn read_parquet(path: &Path) -> Cells {
    let reader = ParquetRecordBatchReaderBuilder::try_new(File::open(path).expect("the parquet file"))
        .and_then(|b| b.build())
        .unwrap_or_else(|e| panic!("{} opens: {e}", path.display()));
    let schema = reader.schema();
    let header = schema.fields().iter().map(|f| f.name().clone()).collect();
    let types = schema.fields().iter().map(|f| f.data_type().clone()).collect();
    let mut rows = Vec::new();
    for batch in reader {
        let batch = batch.expect("a batch");
        let columns: Vec<Box<dyn Fn(usize) -> String>> = batch
            .columns()
            .iter()
            .map(|c| {
                let c = c.clone();
                Box::new(move |k: usize| {
                    if c.is_null(k) {
                        return String::new();
                    }
                    let any = c.as_any();
                    if let Some(a) = any.downcast_ref::<Float64Array>() {
                        let v = a.value(k);
                        assert!(v.is_finite(), "a number is finite (an absent one is a null)");
                        format!("{v}")
                    } else if let Some(a) = any.downcast_ref::<StringArray>() {
                        a.value(k).to_string()
                    } else if let Some(a) = any.downcast_ref::<BooleanArray>() {
                        if a.value(k) { "1" } else { "0" }.to_string()
                    } else {
                        panic!("an unexpected column type {}", c.data_type())
                    }
                }) as Box<dyn Fn(usize) -> String>
            })
            .collect();
        rows.extend((0..batch.num_rows()).map(|k| columns.iter().map(|c| c(k)).collect::<Vec<_>>()));
    }
    Cells { header, types, rows }
}

fn read_csv(path: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let mut reader = csv::Reader::from_path(path).expect("the csv file");
    let header = reader.headers().unwrap().iter().map(String::from).collect();
    let rows = reader.records().map(|r| r.unwrap().iter().map(String::from).collect()).collect();
    (header, rows)
}

#[test]
fn a_parquet_run_holds_the_csv_runs_columns_and_numbers_to_the_bit() {
    let dir = scratch("same");
    let spec = dir.join("paper_2s.ron");
    std::fs::write(&spec, util::paper_variant(&[("duration: 20.0", "duration: 2.0")])).unwrap();
    for format in ["csv", "parquet"] {
        let out = run(&spec, &dir.join(format), format);
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    }
    assert!(!dir.join("parquet/agents.csv").exists() && !dir.join("csv/agents.parquet").exists());
    for (table, texts) in [("agents", ["agent", "graph"]), ("edges", ["agent", "neighbor"])] {
        let (header, csv_rows) = read_csv(&dir.join(format!("csv/{table}.csv")));
        let parquet = read_parquet(&dir.join(format!("parquet/{table}.parquet")));
        assert_eq!(parquet.header, header, "{table}: the same columns in the same order");
        for (name, ty) in parquet.header.iter().zip(&parquet.types) {
            let expected = if texts.contains(&name.as_str()) {
                DataType::Utf8
            } else if name == "active" {
                DataType::Boolean
            } else {
                DataType::Float64
            };
            assert_eq!(*ty, expected, "{table}.{name}");
        }
        // 201 samples of 5 agents; of 13 observed edges
        assert_eq!(csv_rows.len(), if table == "agents" { 201 * 5 } else { 201 * 13 });
        assert_eq!(parquet.rows, csv_rows, "{table}: every cell, the numbers to the bit");
        // and the cells are the run's, not two equal empty or broken tables: the first sample at
        // t = 0, the last at 2 s, uav1 starting at (−1, 1.5, 7) m (SCENARIO.md); read_parquet
        // asserted every number finite
        assert_eq!((csv_rows[0][0].as_str(), csv_rows.last().unwrap()[0].as_str()), ("0", "2"));
        if table == "agents" {
            let at = |name: &str| header.iter().position(|h| h == name).unwrap();
            let start: Vec<&str> = ["agent", "x", "y", "z"].iter().map(|c| csv_rows[0][at(c)].as_str()).collect();
            assert_eq!(start, ["uav1", "-1", "1.5", "7"]);
        }
    }
    // a run of a spec that is not the folder's writes only its own format's files
    let out = run(&spec, &dir.join("parquet"), "csv");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(!dir.join("parquet/agents.parquet").exists(), "the previous run's Parquet files are removed");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_diverging_parquet_run_keeps_its_samples_in_a_file_that_opens() {
    let dir = scratch("diverge");
    let spec = dir.join("diverging.ron");
    std::fs::write(&spec, util::paper_variant(&[("lambda_1: 3.0, k_3: 20.0", "lambda_1: 3000.0, k_3: 20.0")])).unwrap();
    let out = run(&spec, &dir.join("run"), "parquet");
    assert_eq!(out.status.code(), Some(1), "{}", String::from_utf8_lossy(&out.stderr));
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("run/summary.json")).unwrap()).unwrap();
    assert_eq!(summary["status"], "diverged");
    let agents = read_parquet(&dir.join("run/agents.parquet"));
    assert!(agents.rows.len() >= 5 && agents.rows.len().is_multiple_of(5), "{} rows", agents.rows.len());
    let last: f64 = agents.rows.last().unwrap()[0].parse().unwrap();
    assert_eq!(Some(last), summary["last_sample_t"].as_f64(), "the file ends at the run's last sample");
    read_parquet(&dir.join("run/edges.parquet"));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn an_interrupted_parquet_run_closes_its_files() {
    let dir = scratch("interrupt");
    let out = dir.join("run");
    let child = Command::new(env!("CARGO_BIN_EXE_cohort"))
        .args(["run", "specs/paper_section5.ron", "--no-figures", "-q", "--format", "parquet"])
        .args(["--out", out.to_str().unwrap()])
        .current_dir(util::root())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("cohort starts");
    for _ in 0..600 {
        if out.join("agents.parquet").exists() {
            break;
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    std::thread::sleep(Duration::from_millis(100));
    // SAFETY: sending a signal to our own child process.
    unsafe { libc::kill(child.id() as i32, libc::SIGINT) };
    let output = child.wait_with_output().expect("cohort ends");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let reached = summary["t_reached"].as_f64().unwrap();
    if summary["status"] == "interrupted" {
        assert_eq!(output.status.code(), Some(130));
    }
    for table in ["agents", "edges"] {
        let cells = read_parquet(&out.join(format!("{table}.parquet")));
        let last: f64 = cells.rows.last().expect("rows")[0].parse().unwrap();
        assert!((last - reached).abs() < 1e-9, "{table} ends at {last}, the run at {reached}");
    }
    std::fs::remove_dir_all(&dir).ok();
}
