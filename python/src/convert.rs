//! Values across the boundary: JSON values to Python objects, Python dicts to TOML tables, CSV
//! text to numpy columns, and errors to Python exceptions.

use numpy::{PyArray1, PyArrayMethods};
use pyo3::exceptions::{PyOSError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};

/// A JSON value as a Python object (`null` is `None`; NaN, which JSON cannot hold, was
/// written as `null` by serde).
pub fn json_to_py(py: Python<'_>, v: &serde_json::Value) -> PyResult<Py<PyAny>> {
    use serde_json::Value;
    Ok(match v {
        Value::Null => py.None(),
        Value::Bool(b) => PyBool::new(py, *b).to_owned().into_any().unbind(),
        Value::Number(n) => match (n.as_i64(), n.as_u64()) {
            (Some(i), _) => i.into_pyobject(py)?.into_any().unbind(),
            (None, Some(u)) => u.into_pyobject(py)?.into_any().unbind(),
            _ => n
                .as_f64()
                .unwrap_or(f64::NAN)
                .into_pyobject(py)?
                .into_any()
                .unbind(),
        },
        Value::String(s) => s.into_pyobject(py)?.into_any().unbind(),
        Value::Array(a) => {
            let items = a
                .iter()
                .map(|x| json_to_py(py, x))
                .collect::<PyResult<Vec<_>>>()?;
            PyList::new(py, items)?.into_any().unbind()
        }
        Value::Object(o) => {
            let d = PyDict::new(py);
            for (k, x) in o {
                d.set_item(k, json_to_py(py, x)?)?;
            }
            d.into_any().unbind()
        }
    })
}

/// Any serializable value as a Python object.
pub fn to_py<T: serde::Serialize>(py: Python<'_>, value: &T) -> PyResult<Py<PyAny>> {
    let v = serde_json::to_value(value).map_err(|e| PyValueError::new_err(e.to_string()))?;
    json_to_py(py, &v)
}

/// A Python value in a scenario's shape as a TOML value; `path` names it in errors.
pub fn py_to_toml(obj: &Bound<'_, PyAny>, path: &str) -> PyResult<toml::Value> {
    if obj.is_instance_of::<PyBool>() {
        return Ok(toml::Value::Boolean(obj.extract()?));
    }
    if obj.is_instance_of::<PyInt>() {
        return obj.extract::<i64>().map(toml::Value::Integer).map_err(|_| {
            PyValueError::new_err(format!("{path}: the integer does not fit 64 bits"))
        });
    }
    if obj.is_instance_of::<PyFloat>() {
        return Ok(toml::Value::Float(obj.extract()?));
    }
    if obj.is_instance_of::<PyString>() {
        return Ok(toml::Value::String(obj.extract()?));
    }
    if let Ok(d) = obj.cast::<PyDict>() {
        return Ok(toml::Value::Table(dict_to_table(d, path)?));
    }
    if obj.is_instance_of::<PyList>() || obj.is_instance_of::<PyTuple>() {
        let mut items = Vec::new();
        for (i, x) in obj.try_iter()?.enumerate() {
            items.push(py_to_toml(&x?, &format!("{path}[{i}]"))?);
        }
        return Ok(toml::Value::Array(items));
    }
    // numpy scalars and arrays: their Python equivalents.
    if obj.hasattr("tolist")? {
        return py_to_toml(&obj.call_method0("tolist")?, path);
    }
    Err(PyValueError::new_err(format!(
        "{path}: a {} is not a scenario value: allowed bool, int, float, str, list or dict",
        obj.get_type().name()?
    )))
}

/// A Python dict as a TOML table (string keys only).
pub fn dict_to_table(d: &Bound<'_, PyDict>, path: &str) -> PyResult<toml::Table> {
    let mut t = toml::Table::new();
    for (k, v) in d.iter() {
        let key: String = k
            .extract()
            .map_err(|_| PyValueError::new_err(format!("{path}: keys must be strings, not {k}")))?;
        let here = if path.is_empty() {
            key.clone()
        } else {
            format!("{path}.{key}")
        };
        t.insert(key, py_to_toml(&v, &here)?);
    }
    Ok(t)
}

/// A CSV text with a header as a dict of columns: a column whose cells all read as numbers is
/// a float64 array, one of `true`/`false` a bool array, any other a list of strings (an empty
/// cell of a number column is NaN).
pub fn csv_columns<'py>(py: Python<'py>, text: &str) -> PyResult<Bound<'py, PyDict>> {
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(true)
        .from_reader(text.as_bytes());
    let header: Vec<String> = reader
        .headers()
        .map_err(|e| PyOSError::new_err(e.to_string()))?
        .iter()
        .map(String::from)
        .collect();
    let mut cells: Vec<Vec<String>> = vec![Vec::new(); header.len()];
    for record in reader.records() {
        let r = record.map_err(|e| PyOSError::new_err(e.to_string()))?;
        for (i, c) in r.iter().enumerate().take(header.len()) {
            cells[i].push(c.to_string());
        }
    }
    let d = PyDict::new(py);
    for (name, col) in header.iter().zip(cells) {
        let nonempty = || col.iter().filter(|c| !c.is_empty());
        if nonempty().all(|c| c == "true" || c == "false") && nonempty().count() > 0 {
            let v: Vec<bool> = col.iter().map(|c| c == "true").collect();
            d.set_item(name, PyArray1::from_vec(py, v))?;
        } else if nonempty().all(|c| c.parse::<f64>().is_ok()) && nonempty().count() > 0 {
            let v: Vec<f64> = col.iter().map(|c| c.parse().unwrap_or(f64::NAN)).collect();
            d.set_item(name, PyArray1::from_vec(py, v))?;
        } else {
            d.set_item(name, PyList::new(py, col)?)?;
        }
    }
    Ok(d)
}

/// Rows of `n` entries each as an `(len, n)` float64 array.
pub fn matrix<'py>(py: Python<'py>, rows: usize, n: usize, flat: Vec<f64>) -> PyResult<Py<PyAny>> {
    Ok(PyArray1::from_vec(py, flat)
        .reshape([rows, n])?
        .into_any()
        .unbind())
}

/// A loader's error: `ValueError` with its one line.
pub fn bad_input(e: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// A planner's error: the package's `PlanError` with its one line.
pub fn plan_error(e: impl std::fmt::Display) -> PyErr {
    crate::PlanError::new_err(e.to_string())
}
