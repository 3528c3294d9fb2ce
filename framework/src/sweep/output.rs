//! The files of a sweep folder, and the merge of shards into one table.
//!
//! | file | what |
//! |---|---|
//! | `runs.csv`, `runs.parquet` | one row per run (`shard-K-of-N.csv`, `.parquet` for a shard) |
//! | `timing.csv` | index, status, wall time of each run and of its simulation alone (`shard-K-of-N.timing.csv`) |
//! | `sweep.json` | the sweep: its file, base, seed, runs, columns, kept runs (`shard-K-of-N.json`) |
//! | `runs/k/` | the full outputs of a kept run: `agents.csv`, `edges.csv`, `summary.json`, `spec.ron` |

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::execute::{RunRow, Shard};
use super::table::{Column, Table, TableError};
use super::value::Cell;

/// What `sweep.json` (or a shard's json) records.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct SweepRecord {
    /// The sweep's name.
    pub name: String,
    /// The sweep file.
    pub sweep_file: String,
    /// The base spec.
    pub base: String,
    /// The sweep's seed.
    pub seed: u64,
    /// Runs in the whole sweep.
    pub runs: usize,
    /// The shard this file is of, if any (K, N), K counted from 1.
    pub shard: Option<(usize, usize)>,
    /// The columns of the table.
    pub columns: Vec<Column>,
    /// The varied columns (a subset of `columns`).
    pub varied: Vec<String>,
    /// Runs whose full outputs are under `runs/`.
    pub kept: Vec<usize>,
    /// The metric that chose kept runs, if `keep` is `Worst`.
    pub worst_metric: Option<String>,
    /// How many worst runs to keep.
    pub worst_count: usize,
    /// Runs that did not end `ok`.
    pub not_ok: usize,
    /// Threads used.
    pub threads: usize,
    /// Wall time of the whole sweep (or shard), s.
    pub wall_time_s: f64,
    /// Whether the sweep was interrupted (its table then lacks the runs not started).
    #[serde(default)]
    pub interrupted: bool,
}

/// A sweep folder could not be written or merged.
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    /// A table.
    #[error(transparent)]
    Table(#[from] TableError),
    /// Another file.
    #[error("{}: {message}", path.display())]
    File {
        /// The file.
        path: PathBuf,
        /// What went wrong.
        message: String,
    },
}

fn file_error(path: &Path, e: impl std::fmt::Display) -> OutputError {
    OutputError::File { path: path.to_path_buf(), message: e.to_string() }
}

/// The stem of a sweep's (`runs`) or a shard's (`shard-K-of-N`) files.
pub fn stem(shard: Option<Shard>) -> String {
    shard.map(Shard::stem).unwrap_or_else(|| "runs".into())
}

/// Writes the table, the timing and the record of a sweep or shard.
pub fn write(
    dir: &Path,
    shard: Option<Shard>,
    table: &Table,
    rows: &[RunRow],
    record: &SweepRecord,
) -> Result<(), OutputError> {
    std::fs::create_dir_all(dir).map_err(|e| file_error(dir, e))?;
    let stem = stem(shard);
    table.write_csv(&dir.join(format!("{stem}.csv")))?;
    table.write_parquet(&dir.join(format!("{stem}.parquet")))?;
    let timing = Table {
        columns: vec![
            Column { name: "index".into(), kind: super::value::ColumnKind::Int },
            Column { name: "status".into(), kind: super::value::ColumnKind::Text },
            Column { name: "wall_time_s".into(), kind: super::value::ColumnKind::Float },
            Column { name: "simulate_s".into(), kind: super::value::ColumnKind::Float },
        ],
        rows: rows
            .iter()
            .map(|r| {
                vec![
                    Cell::Int(r.index as i64),
                    Cell::Text(r.status.as_str().into()),
                    Cell::Float(r.wall_time),
                    Cell::Float(r.simulate_time),
                ]
            })
            .collect(),
    };
    let timing_name = if shard.is_some() { format!("{stem}.timing.csv") } else { "timing.csv".into() };
    timing.write_csv(&dir.join(timing_name))?;
    let json_name = if shard.is_some() { format!("{stem}.json") } else { "sweep.json".into() };
    let path = dir.join(json_name);
    std::fs::write(&path, serde_json::to_string_pretty(record).unwrap_or_default()).map_err(|e| file_error(&path, e))
}

/// Reads a sweep folder's record (`sweep.json`).
pub fn read_record(dir: &Path) -> Result<SweepRecord, OutputError> {
    let path = dir.join("sweep.json");
    let text = std::fs::read_to_string(&path).map_err(|e| file_error(&path, e))?;
    serde_json::from_str(&text).map_err(|e| file_error(&path, e))
}

/// Reads a sweep folder's table (`runs.csv`, typed by `sweep.json`).
pub fn read_table(dir: &Path) -> Result<(SweepRecord, Table), OutputError> {
    let record = read_record(dir)?;
    let table = Table::read_csv(&dir.join("runs.csv"), &record.columns)?;
    Ok((record, table))
}

/// Joins the shards in a folder into `runs.csv`, `runs.parquet`, `timing.csv` and
/// `sweep.json`, the same table a single run of the sweep writes; keeps, of the shards' kept
/// runs, those the whole sweep keeps. Returns the merged record.
pub fn merge(dir: &Path) -> Result<SweepRecord, OutputError> {
    let mut shards: Vec<(PathBuf, SweepRecord)> = Vec::new();
    let entries = std::fs::read_dir(dir).map_err(|e| file_error(dir, e))?;
    for entry in entries.flatten() {
        let name = entry.file_name().to_string_lossy().into_owned();
        if name.starts_with("shard-") && name.ends_with(".json") {
            let text = std::fs::read_to_string(entry.path()).map_err(|e| file_error(&entry.path(), e))?;
            let record: SweepRecord = serde_json::from_str(&text).map_err(|e| file_error(&entry.path(), e))?;
            shards.push((entry.path(), record));
        }
    }
    let Some((_, first)) = shards.first().cloned() else {
        return Err(file_error(dir, "holds no shard (shard-K-of-N.json)"));
    };
    let n = first.shard.map(|s| s.1).unwrap_or(1);
    for (path, r) in &shards {
        if r.shard.map(|s| s.1) != Some(n) || r.columns != first.columns || r.runs != first.runs || r.seed != first.seed
        {
            return Err(file_error(path, format!("is not a shard of the same sweep as the others (N = {n})")));
        }
    }
    if let Some((path, _)) = shards.iter().find(|(_, r)| r.shard.is_some_and(|s| s.0 == 0)) {
        return Err(file_error(
            path,
            "is shard 0, written by a cohort that counted shards from 0; shards now count from 1 (`--shard 1/N` is the first): run the shards again",
        ));
    }
    let mut have: Vec<usize> = shards.iter().filter_map(|(_, r)| r.shard.map(|s| s.0)).collect();
    have.sort_unstable();
    have.dedup();
    let missing: Vec<String> = (1..=n).filter(|k| !have.contains(k)).map(|k| k.to_string()).collect();
    if !missing.is_empty() {
        return Err(file_error(dir, format!("lacks shard(s) {} of {n}", missing.join(", "))));
    }
    let mut rows: Vec<Vec<Cell>> = Vec::new();
    let mut timing: Vec<Vec<Cell>> = Vec::new();
    let timing_columns = vec![
        Column { name: "index".into(), kind: super::value::ColumnKind::Int },
        Column { name: "status".into(), kind: super::value::ColumnKind::Text },
        Column { name: "wall_time_s".into(), kind: super::value::ColumnKind::Float },
        Column { name: "simulate_s".into(), kind: super::value::ColumnKind::Float },
    ];
    let mut kept = Vec::new();
    let mut wall: f64 = 0.0;
    for k in 1..=n {
        let stem = Shard { number: k, count: n }.stem();
        rows.extend(Table::read_csv(&dir.join(format!("{stem}.csv")), &first.columns)?.rows);
        timing.extend(Table::read_csv(&dir.join(format!("{stem}.timing.csv")), &timing_columns)?.rows);
        let r = &shards.iter().find(|(_, r)| r.shard == Some((k, n))).expect("every shard is present").1;
        kept.extend(r.kept.iter().copied());
        wall = wall.max(r.wall_time_s);
    }
    let index_of = |r: &Vec<Cell>| if let Some(Cell::Int(i)) = r.first() { *i } else { i64::MAX };
    rows.sort_by_key(index_of);
    timing.sort_by_key(index_of);
    if rows.len() != first.runs {
        return Err(file_error(dir, format!("the shards hold {} rows; the sweep has {} runs", rows.len(), first.runs)));
    }
    let table = Table { columns: first.columns.clone(), rows };
    // of the shards' worst runs, the sweep's worst
    if let Some(metric) = &first.worst_metric
        && let Some(col) = table.column(metric)
    {
        let mut scored: Vec<(f64, usize)> = table
            .rows
            .iter()
            .map(|r| (r[col].as_f64().filter(|v| !v.is_nan()).unwrap_or(f64::INFINITY), index_of(r) as usize))
            .collect();
        scored.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)));
        let worst: Vec<usize> = scored.into_iter().take(first.worst_count).map(|(_, i)| i).collect();
        for k in kept.iter().filter(|k| !worst.contains(k)) {
            let _ = std::fs::remove_dir_all(dir.join("runs").join(k.to_string()));
        }
        kept = worst;
    }
    kept.sort_unstable();
    let status = table.column("status");
    let not_ok = table.rows.iter().filter(|r| status.is_some_and(|c| r[c] != Cell::Text("ok".into()))).count();
    table.write_csv(&dir.join("runs.csv"))?;
    table.write_parquet(&dir.join("runs.parquet"))?;
    Table { columns: timing_columns, rows: timing }.write_csv(&dir.join("timing.csv"))?;
    let record = SweepRecord { shard: None, kept, not_ok, wall_time_s: wall, ..first };
    let path = dir.join("sweep.json");
    std::fs::write(&path, serde_json::to_string_pretty(&record).unwrap_or_default())
        .map_err(|e| file_error(&path, e))?;
    Ok(record)
}
