//! `cohort.Table`: a run's `agents` or `edges`, or a sweep's rows, as Arrow record batches that
//! leave through the Arrow PyCapsule stream (`__arrow_c_stream__`): `pyarrow.table(t)` and
//! `polars.DataFrame(t)` take the batches without a copy.

use std::sync::Arc;

use arrow_array::cast::AsArray;
use arrow_array::types::{Float64Type, Int64Type};
use arrow_array::{Array, ArrayRef, RecordBatch, StructArray};
use arrow_schema::{DataType, Field, SchemaRef};
use numpy::PyArray1;
use pyo3::exceptions::{PyKeyError, PyTypeError};
use pyo3::prelude::*;
use pyo3::types::{PyCapsule, PyList};
use pyo3_arrow::ffi::{ArrayIterator, to_schema_pycapsule, to_stream_pycapsule};

/// Rows in Arrow batches, with their schema.
#[pyclass(module = "cohort", frozen)]
pub struct Table {
    schema: SchemaRef,
    batches: Vec<RecordBatch>,
}

impl Table {
    pub fn new(schema: SchemaRef, batches: Vec<RecordBatch>) -> Self {
        Table { schema, batches }
    }

    fn rows(&self) -> usize {
        self.batches.iter().map(RecordBatch::num_rows).sum()
    }

    fn chunks(&self, name: &str) -> PyResult<(DataType, Vec<ArrayRef>)> {
        let Ok(k) = self.schema.index_of(name) else {
            let names: Vec<&str> = self.schema.fields().iter().map(|f| f.name().as_str()).collect();
            return Err(PyKeyError::new_err(format!("no column `{name}`; the columns are {}", names.join(", "))));
        };
        let dt = self.schema.field(k).data_type().clone();
        Ok((dt, self.batches.iter().map(|b| b.column(k).clone()).collect()))
    }
}

#[pymethods]
impl Table {
    /// The column names, in order.
    #[getter]
    fn columns(&self) -> Vec<String> {
        self.schema.fields().iter().map(|f| f.name().clone()).collect()
    }

    /// The number of rows.
    #[getter]
    fn num_rows(&self) -> usize {
        self.rows()
    }

    fn __len__(&self) -> usize {
        self.rows()
    }

    /// The Arrow schema, as a PyCapsule (the Arrow PyCapsule interface).
    fn __arrow_c_schema__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyCapsule>> {
        Ok(to_schema_pycapsule(py, self.schema.as_ref())?)
    }

    /// The rows as an Arrow C stream of record batches, as a PyCapsule (the Arrow PyCapsule
    /// interface); the batches are shared, not copied.
    #[pyo3(signature = (requested_schema=None))]
    fn __arrow_c_stream__<'py>(
        &self,
        py: Python<'py>,
        requested_schema: Option<Bound<'py, PyCapsule>>,
    ) -> PyResult<Bound<'py, PyCapsule>> {
        let arrays = self.batches.clone().into_iter().map(|b| Ok(Arc::new(StructArray::from(b)) as ArrayRef));
        let field =
            Field::new_struct("", self.schema.fields().clone(), false).with_metadata(self.schema.metadata.clone());
        let reader = Box::new(ArrayIterator::new(arrays, Arc::new(field)));
        Ok(to_stream_pycapsule(py, reader, requested_schema)?)
    }

    /// One column as a NumPy array: floats as float64 (an absent value as NaN), integers as
    /// int64 (a column with absent values as float64 with NaN), booleans as bool, text as
    /// objects (str, or None).
    fn column<'py>(&self, py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyAny>> {
        let (dt, chunks) = self.chunks(name)?;
        let n = self.rows();
        let has_nulls = chunks.iter().any(|c| c.null_count() > 0);
        match dt {
            DataType::Float64 => {
                let mut out = Vec::with_capacity(n);
                for c in &chunks {
                    let a = c.as_primitive::<Float64Type>();
                    if a.null_count() == 0 {
                        out.extend_from_slice(a.values());
                    } else {
                        out.extend(a.iter().map(|v| v.unwrap_or(f64::NAN)));
                    }
                }
                Ok(PyArray1::from_vec(py, out).into_any())
            }
            DataType::Int64 if !has_nulls => {
                let mut out = Vec::with_capacity(n);
                for c in &chunks {
                    out.extend_from_slice(c.as_primitive::<Int64Type>().values());
                }
                Ok(PyArray1::from_vec(py, out).into_any())
            }
            DataType::Int64 => {
                let mut out = Vec::with_capacity(n);
                for c in &chunks {
                    out.extend(c.as_primitive::<Int64Type>().iter().map(|v| v.map_or(f64::NAN, |v| v as f64)));
                }
                Ok(PyArray1::from_vec(py, out).into_any())
            }
            DataType::Boolean if !has_nulls => {
                let mut out = Vec::with_capacity(n);
                for c in &chunks {
                    out.extend(c.as_boolean().values().iter());
                }
                Ok(PyArray1::from_vec(py, out).into_any())
            }
            DataType::Utf8 | DataType::Boolean => {
                let list = PyList::empty(py);
                for c in &chunks {
                    if let Some(s) = c.as_string_opt::<i32>() {
                        for v in s.iter() {
                            list.append(v)?;
                        }
                    } else {
                        for v in c.as_boolean().iter() {
                            list.append(v)?;
                        }
                    }
                }
                let numpy = py.import("numpy")?;
                let kwargs = pyo3::types::PyDict::new(py);
                kwargs.set_item("dtype", "object")?;
                numpy.call_method("array", (list,), Some(&kwargs))
            }
            other => {
                Err(PyTypeError::new_err(format!("column `{name}` is of type {other}, which has no NumPy form here")))
            }
        }
    }

    /// The table as a pyarrow.Table (no copy).
    fn to_arrow<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyAny>> {
        slf.py().import("pyarrow")?.call_method1("table", (slf,))
    }

    /// The table as a pandas.DataFrame (through pyarrow).
    fn to_pandas<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyAny>> {
        Self::to_arrow(slf)?.call_method0("to_pandas")
    }

    /// The table as a polars.DataFrame (no copy).
    fn to_polars<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyAny>> {
        slf.py().import("polars")?.call_method1("DataFrame", (slf,))
    }

    fn __repr__(&self) -> String {
        format!("cohort.Table({} rows; {})", self.rows(), self.columns().join(", "))
    }
}
