//! Reading a run's `agents.csv` and `edges.csv` into columns.

use std::collections::BTreeMap;
use std::path::Path;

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
    /// Agents in the order of the CSV.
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

impl RunData {
    /// Reads `agents.csv` (and `edges.csv`, if present) from a run folder.
    pub fn read(dir: &Path) -> Result<RunData, FigureError> {
        let path = dir.join("agents.csv");
        let mut reader = csv::Reader::from_path(&path).map_err(|e| data_error(&path, e))?;
        let header: Vec<String> =
            reader.headers().map_err(|e| data_error(&path, e))?.iter().map(String::from).collect();
        let col = |name: &str| header.iter().position(|h| h == name);
        let (Some(t_col), Some(agent_col)) = (col("t"), col("agent")) else {
            return Err(data_error(&path, "has no `t` and `agent` columns: is it a cohort run?"));
        };
        let graph_col = col("graph");
        let mut data = RunData { span: (f64::INFINITY, f64::NEG_INFINITY), ..Default::default() };
        let mut index: BTreeMap<String, usize> = BTreeMap::new();
        let mut last_graph: Option<String> = None;
        for record in reader.records() {
            let record = record.map_err(|e| data_error(&path, e))?;
            let t: f64 =
                record[t_col].parse().map_err(|_| data_error(&path, format!("bad time `{}`", &record[t_col])))?;
            let name = record[agent_col].to_string();
            let k = *index.entry(name.clone()).or_insert_with(|| {
                data.agents.push(AgentSeries { name, ..Default::default() });
                data.agents.len() - 1
            });
            if k == 0
                && let Some(g) = graph_col.map(|c| record[c].to_string())
            {
                if last_graph.as_ref().is_some_and(|l| *l != g) {
                    data.switches.push(t);
                }
                last_graph = Some(g);
            }
            data.span = (data.span.0.min(t), data.span.1.max(t));
            let a = &mut data.agents[k];
            a.t.push(t);
            for (c, h) in header.iter().enumerate() {
                if c == t_col || c == agent_col || Some(c) == graph_col {
                    continue;
                }
                let v = record[c].parse().unwrap_or(f64::NAN);
                a.columns.entry(h.clone()).or_default().push(v);
            }
        }
        if data.agents.is_empty() {
            return Err(data_error(&path, "has no samples"));
        }
        let path = dir.join("edges.csv");
        if path.exists() {
            data.edges = read_edges(&path)?;
        }
        Ok(data)
    }

    /// The colour index of an agent (its place in the CSV).
    pub fn agent_index(&self, name: &str) -> usize {
        self.agents.iter().position(|a| a.name == name).unwrap_or(0)
    }
}

fn read_edges(path: &Path) -> Result<Vec<EdgeSeries>, FigureError> {
    let mut reader = csv::Reader::from_path(path).map_err(|e| data_error(path, e))?;
    let header: Vec<String> = reader.headers().map_err(|e| data_error(path, e))?.iter().map(String::from).collect();
    let col = |name: &str| header.iter().position(|h| h == name);
    let (Some(t), Some(a), Some(n), Some(act), Some(r), Some(est)) =
        (col("t"), col("agent"), col("neighbor"), col("active"), col("range"), col("range_estimate"))
    else {
        return Ok(Vec::new());
    };
    let mut edges: Vec<EdgeSeries> = Vec::new();
    let mut index: BTreeMap<(String, String), usize> = BTreeMap::new();
    for record in reader.records() {
        let record = record.map_err(|e| data_error(path, e))?;
        let key = (record[a].to_string(), record[n].to_string());
        let k = *index.entry(key.clone()).or_insert_with(|| {
            edges.push(EdgeSeries { agent: key.0, neighbor: key.1, ..Default::default() });
            edges.len() - 1
        });
        let e = &mut edges[k];
        let num = |c: usize| record[c].parse::<f64>().unwrap_or(f64::NAN);
        e.t.push(num(t));
        e.active.push(&record[act] == "1");
        e.range.push(num(r));
        e.estimate.push(num(est));
    }
    Ok(edges)
}
