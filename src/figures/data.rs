//! Reading a run's `agents` and `edges` tables (CSV or Parquet) into series.

use std::collections::BTreeMap;
use std::fs::File;
use std::path::{Path, PathBuf};

use arrow_array::{Array, BooleanArray, Float64Array, Int64Array, RecordBatchReader, StringArray};
use arrow_schema::DataType;
use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;

use super::FigureError;

/// One agent's samples.
#[derive(Debug, Default)]
pub struct AgentSeries {
    pub name: String,
    pub t: Vec<f64>,
    /// Every numeric column by its name (`x`, `phi`, `thrust`, ...); missing cells are NaN.
    pub columns: BTreeMap<String, Vec<f64>>,
}

impl AgentSeries {
    /// A column, if the run has it for this agent.
    pub fn column(&self, name: &str) -> Option<&[f64]> {
        self.columns.get(name).map(Vec::as_slice).filter(|c| c.iter().any(|v| v.is_finite()))
    }
}

/// One observed edge's samples.
#[derive(Debug, Default)]
pub struct EdgeSeries {
    pub agent: String,
    pub neighbor: String,
    pub t: Vec<f64>,
    pub active: Vec<bool>,
    pub range: Vec<f64>,
    pub estimate: Vec<f64>,
}

/// The time histories of a run.
#[derive(Debug, Default)]
pub struct RunData {
    /// Agents in the order of the table.
    pub agents: Vec<AgentSeries>,
    /// Edges with a range estimate.
    pub edges: Vec<EdgeSeries>,
    /// Times at which the active graph changed.
    pub switches: Vec<f64>,
    /// The run's first and last time.
    pub span: (f64, f64),
}

fn data_error(path: &Path, message: impl ToString) -> FigureError {
    FigureError::Data { path: path.to_path_buf(), message: message.to_string() }
}

/// A table read whole: its columns by name, each as numbers or as texts.
struct Table {
    path: PathBuf,
    header: Vec<String>,
    columns: Vec<Column>,
    rows: usize,
}

enum Column {
    Numbers(Vec<f64>),
    Texts(Vec<String>),
}

/// The columns that hold names; every other column holds numbers (`active` as 0 or 1).
const TEXT_COLUMNS: [&str; 3] = ["agent", "graph", "neighbor"];

impl Table {
    /// `STEM.csv` or `STEM.parquet` in `dir`, whichever the run wrote; `None` if neither.
    fn find(dir: &Path, stem: &str) -> Result<Option<Table>, FigureError> {
        let csv = dir.join(format!("{stem}.csv"));
        let parquet = dir.join(format!("{stem}.parquet"));
        if csv.exists() {
            Table::read_csv(csv).map(Some)
        } else if parquet.exists() {
            Table::read_parquet(parquet).map(Some)
        } else {
            Ok(None)
        }
    }

    fn read_csv(path: PathBuf) -> Result<Table, FigureError> {
        let mut reader = csv::Reader::from_path(&path).map_err(|e| data_error(&path, e))?;
        let header: Vec<String> =
            reader.headers().map_err(|e| data_error(&path, e))?.iter().map(String::from).collect();
        let mut columns: Vec<Column> = header
            .iter()
            .map(|h| {
                if TEXT_COLUMNS.contains(&h.as_str()) { Column::Texts(Vec::new()) } else { Column::Numbers(Vec::new()) }
            })
            .collect();
        let mut rows = 0;
        for record in reader.records() {
            let record = record.map_err(|e| data_error(&path, e))?;
            for (column, cell) in columns.iter_mut().zip(record.iter()) {
                match column {
                    Column::Numbers(v) => v.push(cell.parse().unwrap_or(f64::NAN)),
                    Column::Texts(v) => v.push(cell.to_string()),
                }
            }
            rows += 1;
        }
        Ok(Table { path, header, columns, rows })
    }

    fn read_parquet(path: PathBuf) -> Result<Table, FigureError> {
        let file = File::open(&path).map_err(|e| data_error(&path, e))?;
        let reader = ParquetRecordBatchReaderBuilder::try_new(file)
            .and_then(|b| b.build())
            .map_err(|e| data_error(&path, format!("is not a readable Parquet file: {e}")))?;
        let header: Vec<String> = reader.schema().fields().iter().map(|f| f.name().clone()).collect();
        let mut columns: Vec<Column> = reader
            .schema()
            .fields()
            .iter()
            .map(|f| match f.data_type() {
                DataType::Utf8 => Ok(Column::Texts(Vec::new())),
                DataType::Float64 | DataType::Int64 | DataType::Boolean => Ok(Column::Numbers(Vec::new())),
                other => {
                    Err(data_error(&path, format!("column `{}` has type {other}, not a number or a text", f.name())))
                }
            })
            .collect::<Result<_, _>>()?;
        let mut rows = 0;
        for batch in reader {
            let batch = batch.map_err(|e| data_error(&path, e))?;
            for (column, array) in columns.iter_mut().zip(batch.columns()) {
                let any = array.as_any();
                let valid = |k: usize| array.is_valid(k);
                match column {
                    Column::Texts(v) => {
                        let a = any
                            .downcast_ref::<StringArray>()
                            .ok_or_else(|| data_error(&path, "a text column is not UTF-8"))?;
                        v.extend((0..a.len()).map(|k| if valid(k) { a.value(k).to_string() } else { String::new() }));
                    }
                    Column::Numbers(v) => {
                        let n = array.len();
                        let value: Box<dyn Fn(usize) -> f64> = if let Some(a) = any.downcast_ref::<Float64Array>() {
                            Box::new(move |k| a.value(k))
                        } else if let Some(a) = any.downcast_ref::<Int64Array>() {
                            Box::new(move |k| a.value(k) as f64)
                        } else if let Some(a) = any.downcast_ref::<BooleanArray>() {
                            Box::new(move |k| if a.value(k) { 1.0 } else { 0.0 })
                        } else {
                            return Err(data_error(&path, "a number column has another type in a later row group"));
                        };
                        v.extend((0..n).map(|k| if valid(k) { value(k) } else { f64::NAN }));
                    }
                }
            }
            rows += batch.num_rows();
        }
        Ok(Table { path, header, columns, rows })
    }

    fn column(&self, name: &str) -> Option<usize> {
        self.header.iter().position(|h| h == name)
    }

    fn number(&self, c: usize, r: usize) -> f64 {
        match &self.columns[c] {
            Column::Numbers(v) => v[r],
            Column::Texts(_) => f64::NAN,
        }
    }

    fn text(&self, c: usize, r: usize) -> &str {
        match &self.columns[c] {
            Column::Texts(v) => &v[r],
            Column::Numbers(_) => "",
        }
    }
}

impl RunData {
    /// Reads `agents.csv` or `agents.parquet` (and the edges table, if present) from a run
    /// folder.
    pub fn read(dir: &Path) -> Result<RunData, FigureError> {
        let Some(agents) = Table::find(dir, "agents")? else {
            return Err(data_error(
                &dir.join("agents.csv"),
                "does not exist (nor agents.parquet): is it a cohort run folder?",
            ));
        };
        let path = &agents.path;
        let (Some(t_col), Some(agent_col)) = (agents.column("t"), agents.column("agent")) else {
            return Err(data_error(path, "has no `t` and `agent` columns: is it a cohort run?"));
        };
        let graph_col = agents.column("graph");
        let mut data = RunData { span: (f64::INFINITY, f64::NEG_INFINITY), ..Default::default() };
        let mut index: BTreeMap<String, usize> = BTreeMap::new();
        let mut last_graph: Option<&str> = None;
        for r in 0..agents.rows {
            let t = agents.number(t_col, r);
            if !t.is_finite() {
                return Err(data_error(path, format!("row {} has no time", r + 1)));
            }
            let name = agents.text(agent_col, r);
            let k = match index.get(name) {
                Some(&k) => k,
                None => {
                    data.agents.push(AgentSeries { name: name.to_string(), ..Default::default() });
                    index.insert(name.to_string(), data.agents.len() - 1);
                    data.agents.len() - 1
                }
            };
            if k == 0
                && let Some(g) = graph_col.map(|c| agents.text(c, r))
            {
                if last_graph.is_some_and(|l| l != g) {
                    data.switches.push(t);
                }
                last_graph = Some(g);
            }
            data.span = (data.span.0.min(t), data.span.1.max(t));
            let a = &mut data.agents[k];
            a.t.push(t);
            for (c, h) in agents.header.iter().enumerate() {
                if c == t_col || c == agent_col || Some(c) == graph_col {
                    continue;
                }
                a.columns.entry(h.clone()).or_default().push(agents.number(c, r));
            }
        }
        if data.agents.is_empty() {
            return Err(data_error(path, "has no samples"));
        }
        if let Some(edges) = Table::find(dir, "edges")? {
            data.edges = read_edges(&edges);
        }
        Ok(data)
    }

    /// The colour index of an agent (its place in the table).
    pub fn agent_index(&self, name: &str) -> usize {
        self.agents.iter().position(|a| a.name == name).unwrap_or(0)
    }
}

fn read_edges(table: &Table) -> Vec<EdgeSeries> {
    let col = |name: &str| table.column(name);
    let (Some(t), Some(a), Some(n), Some(act), Some(r), Some(est)) =
        (col("t"), col("agent"), col("neighbor"), col("active"), col("range"), col("range_estimate"))
    else {
        return Vec::new();
    };
    let mut edges: Vec<EdgeSeries> = Vec::new();
    let mut index: BTreeMap<(String, String), usize> = BTreeMap::new();
    for row in 0..table.rows {
        let key = (table.text(a, row).to_string(), table.text(n, row).to_string());
        let k = *index.entry(key.clone()).or_insert_with(|| {
            edges.push(EdgeSeries { agent: key.0, neighbor: key.1, ..Default::default() });
            edges.len() - 1
        });
        let e = &mut edges[k];
        e.t.push(table.number(t, row));
        e.active.push(table.number(act, row) == 1.0);
        e.range.push(table.number(r, row));
        e.estimate.push(table.number(est, row));
    }
    edges
}
