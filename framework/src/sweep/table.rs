//! The results table of a sweep: typed columns, one row per run, as CSV and Parquet.

use std::path::Path;
use std::sync::Arc;

use arrow_array::{ArrayRef, BooleanArray, Float64Array, Int64Array, RecordBatch, StringArray};
use arrow_schema::{DataType, Field, Schema};
use serde::{Deserialize, Serialize};

use super::value::{Cell, ColumnKind};

/// A column: its name and type.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Column {
    /// The name (a path for a varied value, a metric's name).
    pub name: String,
    /// The type.
    pub kind: ColumnKind,
}

/// Rows of typed cells.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Table {
    /// The columns.
    pub columns: Vec<Column>,
    /// The rows, each with one cell per column.
    pub rows: Vec<Vec<Cell>>,
}

/// Writing or reading a table failed.
#[derive(Debug, thiserror::Error)]
#[error("{}: {message}", path.display())]
pub struct TableError {
    /// The file.
    pub path: std::path::PathBuf,
    /// What went wrong.
    pub message: String,
}

fn table_error(path: &Path, message: impl std::fmt::Display) -> TableError {
    TableError { path: path.to_path_buf(), message: message.to_string() }
}

/// A cell as CSV text: floats in the shortest form that reads back exactly, null empty.
pub fn cell_text(cell: &Cell) -> String {
    match cell {
        Cell::Null => String::new(),
        Cell::Int(v) => v.to_string(),
        Cell::Float(v) => {
            if v.is_nan() {
                "NaN".into()
            } else {
                v.to_string()
            }
        }
        Cell::Bool(v) => v.to_string(),
        Cell::Text(v) => v.clone(),
    }
}

fn parse_cell(text: &str, kind: ColumnKind) -> Option<Cell> {
    // an empty cell is a null (a table never holds an empty text: it writes a null instead)
    if text.is_empty() {
        return Some(Cell::Null);
    }
    Some(match kind {
        ColumnKind::Int => Cell::Int(text.parse().ok()?),
        ColumnKind::Float => Cell::Float(text.parse().ok()?),
        ColumnKind::Bool => Cell::Bool(text.parse().ok()?),
        ColumnKind::Text => Cell::Text(text.to_string()),
    })
}

impl Table {
    /// The index of a column.
    pub fn column(&self, name: &str) -> Option<usize> {
        self.columns.iter().position(|c| c.name == name)
    }

    /// Writes the table as CSV (a header, then one line per row).
    pub fn write_csv(&self, path: &Path) -> Result<(), TableError> {
        let mut w = csv::Writer::from_path(path).map_err(|e| table_error(path, e))?;
        w.write_record(self.columns.iter().map(|c| c.name.as_str())).map_err(|e| table_error(path, e))?;
        for row in &self.rows {
            w.write_record(row.iter().map(cell_text)).map_err(|e| table_error(path, e))?;
        }
        w.flush().map_err(|e| table_error(path, e))
    }

    /// Reads a CSV file that [`write_csv`](Table::write_csv) wrote with these columns.
    pub fn read_csv(path: &Path, columns: &[Column]) -> Result<Table, TableError> {
        let mut r = csv::Reader::from_path(path).map_err(|e| table_error(path, e))?;
        let header: Vec<String> = r.headers().map_err(|e| table_error(path, e))?.iter().map(String::from).collect();
        let names: Vec<&str> = columns.iter().map(|c| c.name.as_str()).collect();
        if header != names {
            return Err(table_error(path, format!("has the columns {header:?}, expected {names:?}")));
        }
        let mut rows = Vec::new();
        for (line, record) in r.records().enumerate() {
            let record = record.map_err(|e| table_error(path, e))?;
            let row: Option<Vec<Cell>> = record.iter().zip(columns).map(|(t, c)| parse_cell(t, c.kind)).collect();
            rows.push(row.ok_or_else(|| table_error(path, format!("row {} has a cell of the wrong type", line + 1)))?);
        }
        Ok(Table { columns: columns.to_vec(), rows })
    }

    /// Writes the table as Parquet, each column with its type (nullable).
    pub fn write_parquet(&self, path: &Path) -> Result<(), TableError> {
        let batch = self.to_record_batch().map_err(|e| table_error(path, e))?;
        let file = std::fs::File::create(path).map_err(|e| table_error(path, e))?;
        let mut w =
            parquet::arrow::ArrowWriter::try_new(file, batch.schema(), None).map_err(|e| table_error(path, e))?;
        w.write(&batch).map_err(|e| table_error(path, e))?;
        w.close().map_err(|e| table_error(path, e))?;
        Ok(())
    }

    /// The table as one Arrow record batch, each column with its type (nullable): what
    /// [`write_parquet`](Table::write_parquet) writes.
    pub fn to_record_batch(&self) -> Result<RecordBatch, arrow_schema::ArrowError> {
        let mut fields = Vec::new();
        let mut arrays: Vec<ArrayRef> = Vec::new();
        for (k, c) in self.columns.iter().enumerate() {
            let cells = self.rows.iter().map(|r| &r[k]);
            let (dt, array): (DataType, ArrayRef) = match c.kind {
                ColumnKind::Int => (
                    DataType::Int64,
                    Arc::new(cells.map(|x| if let Cell::Int(v) = x { Some(*v) } else { None }).collect::<Int64Array>()),
                ),
                ColumnKind::Float => (DataType::Float64, Arc::new(cells.map(|x| x.as_f64()).collect::<Float64Array>())),
                ColumnKind::Bool => (
                    DataType::Boolean,
                    Arc::new(
                        cells.map(|x| if let Cell::Bool(v) = x { Some(*v) } else { None }).collect::<BooleanArray>(),
                    ),
                ),
                ColumnKind::Text => (
                    DataType::Utf8,
                    Arc::new(
                        cells
                            .map(|x| match x {
                                Cell::Null => None,
                                Cell::Text(t) if t.is_empty() => None,
                                other => Some(cell_text(other)),
                            })
                            .collect::<StringArray>(),
                    ),
                ),
            };
            fields.push(Field::new(&c.name, dt, true));
            arrays.push(array);
        }
        RecordBatch::try_new(Arc::new(Schema::new(fields)), arrays)
    }
}
