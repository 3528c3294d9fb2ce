//! `cohort.merge_shards`: the tables of a sweep's shards (`cohort.sweep(..., shard=(k, n))`
//! for k = 1..n, in any order, as `cohort.Table`s or anything with `__arrow_c_stream__`) joined
//! into the table of the whole sweep, the rows of `runs.parquet`: the same columns, the rows
//! ordered by run index. The indices must be those of a whole sweep, 0 to R − 1 each once, so
//! that a shard given twice or left out is an error, not a table with rows missing (but for
//! the last shards of a sweep with fewer runs than shards, whose absence leaves no gap).

use std::collections::BTreeMap;
use std::sync::Arc;

use arrow_array::cast::AsArray;
use arrow_array::types::{Float64Type, Int64Type};
use arrow_array::{Array, ArrayRef, BooleanArray, Float64Array, Int64Array, RecordBatch, StringArray};
use arrow_schema::{DataType, Field, Schema, SchemaRef};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3_arrow::PyTable;

use crate::table::Table;

/// The type a merged column has: a sweep's (`Int64`, `Float64`, `Boolean`, `Utf8`), text of
/// any Arrow form (as polars writes it) as `Utf8`; None for another type.
fn merged_type(dt: &DataType) -> Option<DataType> {
    match dt {
        DataType::Int64 | DataType::Float64 | DataType::Boolean => Some(dt.clone()),
        DataType::Utf8 | DataType::LargeUtf8 | DataType::Utf8View => Some(DataType::Utf8),
        _ => None,
    }
}

/// The schema of the merged table: the first table's, text as `Utf8`; every other table must
/// have the same column names and types.
fn merged_schema(schemas: &[SchemaRef]) -> PyResult<SchemaRef> {
    let first = &schemas[0];
    let mut fields = Vec::new();
    for f in first.fields() {
        let Some(dt) = merged_type(f.data_type()) else {
            return Err(PyValueError::new_err(format!(
                "table 0: column `{}` is of type {}; a sweep's columns are integers, floats, booleans and text",
                f.name(),
                f.data_type()
            )));
        };
        fields.push(Field::new(f.name(), dt, f.is_nullable()).with_metadata(f.metadata().clone()));
    }
    let names = |s: &Schema| -> Vec<String> { s.fields().iter().map(|f| f.name().clone()).collect() };
    for (t, s) in schemas.iter().enumerate().skip(1) {
        if names(s) != names(first) {
            return Err(PyValueError::new_err(format!(
                "table {t} has the columns {:?}, table 0 {:?}: they are not shards of one sweep",
                names(s),
                names(first)
            )));
        }
        for (f, m) in s.fields().iter().zip(&fields) {
            if merged_type(f.data_type()).as_ref() != Some(m.data_type()) {
                return Err(PyValueError::new_err(format!(
                    "table {t}: column `{}` is of type {}, in table 0 of type {}",
                    f.name(),
                    f.data_type(),
                    m.data_type()
                )));
            }
        }
    }
    Ok(Arc::new(Schema::new_with_metadata(fields, first.metadata().clone())))
}

/// Where each run's row is, (batch, row), by run index; the indices must be 0 to R − 1.
fn places(batches: &[(usize, RecordBatch)], index: usize) -> PyResult<Vec<(usize, usize)>> {
    let mut at: BTreeMap<i64, (usize, usize)> = BTreeMap::new();
    for (b, (t, batch)) in batches.iter().enumerate() {
        let Some(ix) = batch.column(index).as_primitive_opt::<Int64Type>() else {
            return Err(PyValueError::new_err(format!("table {t}: column `index` is not of integers")));
        };
        for (r, k) in ix.iter().enumerate() {
            let Some(k) = k else {
                return Err(PyValueError::new_err(format!("table {t}: row {r} has no index")));
            };
            if let Some(&(other, _)) = at.get(&k) {
                let first = batches[other].0;
                return Err(PyValueError::new_err(format!(
                    "run {k} is in table {first} and in table {t}: is a shard given twice?"
                )));
            }
            at.insert(k, (b, r));
        }
    }
    let (lowest, highest) = (at.keys().next().copied(), at.keys().next_back().copied());
    if lowest.is_some_and(|k| k < 0) || highest.is_some_and(|k| k >= at.len() as i64) {
        let top = highest.unwrap_or(0).max(0);
        let missing: Vec<String> = (0..=top).filter(|k| !at.contains_key(k)).map(|k| k.to_string()).collect();
        let shown = if missing.len() > 10 { format!("{}, ...", missing[..10].join(", ")) } else { missing.join(", ") };
        return Err(PyValueError::new_err(format!(
            "the tables hold {} runs, with indices up to {top}: run(s) {shown} are missing (is a shard left out?)",
            at.len()
        )));
    }
    Ok(at.into_values().collect())
}

/// Column k of the merged table, its rows taken at `places`.
fn gather(batches: &[(usize, RecordBatch)], k: usize, dt: &DataType, places: &[(usize, usize)]) -> ArrayRef {
    let col = |b: usize| batches[b].1.column(k);
    let text = |b: usize, r: usize| -> Option<String> {
        let c = col(b);
        if c.is_null(r) {
            return None;
        }
        Some(match c.data_type() {
            DataType::LargeUtf8 => c.as_string::<i64>().value(r).to_string(),
            DataType::Utf8View => c.as_string_view().value(r).to_string(),
            _ => c.as_string::<i32>().value(r).to_string(),
        })
    };
    let valid = |b: usize, r: usize| col(b).is_valid(r);
    match dt {
        DataType::Int64 => Arc::new(
            places
                .iter()
                .map(|&(b, r)| valid(b, r).then(|| col(b).as_primitive::<Int64Type>().value(r)))
                .collect::<Int64Array>(),
        ),
        DataType::Float64 => Arc::new(
            places
                .iter()
                .map(|&(b, r)| valid(b, r).then(|| col(b).as_primitive::<Float64Type>().value(r)))
                .collect::<Float64Array>(),
        ),
        DataType::Boolean => Arc::new(
            places.iter().map(|&(b, r)| valid(b, r).then(|| col(b).as_boolean().value(r))).collect::<BooleanArray>(),
        ),
        _ => Arc::new(places.iter().map(|&(b, r)| text(b, r)).collect::<StringArray>()),
    }
}

/// Joins the tables of a sweep's shards into the table of the whole sweep (that of
/// `cohort.sweep` without `shard`, and of `runs.parquet`): the same columns, one row per run,
/// ordered by run index. The tables (`cohort.Table`s, pyarrow tables, or anything with
/// `__arrow_c_stream__`) may come in any order; they must have the same columns, and together
/// hold runs 0 to R − 1 once each (a shard given twice or left out is a ValueError).
#[pyfunction]
pub fn merge_shards(tables: &Bound<'_, PyAny>) -> PyResult<Table> {
    let mut schemas = Vec::new();
    let mut batches = Vec::new();
    for (t, item) in tables.try_iter()?.enumerate() {
        let (bs, schema) = item?.extract::<PyTable>()?.into_inner();
        batches.extend(bs.into_iter().map(|b| (t, b)));
        schemas.push(schema);
    }
    if schemas.is_empty() {
        return Err(PyValueError::new_err("no table to merge: give the tables of every shard of the sweep"));
    }
    let schema = merged_schema(&schemas)?;
    let Ok(index) = schema.index_of("index") else {
        return Err(PyValueError::new_err("the tables have no column `index`: they are not a sweep's rows"));
    };
    let places = places(&batches, index)?;
    let columns: Vec<ArrayRef> =
        schema.fields().iter().enumerate().map(|(k, f)| gather(&batches, k, f.data_type(), &places)).collect();
    let batch = RecordBatch::try_new(schema.clone(), columns).map_err(|e| PyValueError::new_err(e.to_string()))?;
    Ok(Table::new(schema, vec![batch]))
}
