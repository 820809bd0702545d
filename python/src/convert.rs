//! Conversions between Python objects and the library's data: TOML tables (scenarios),
//! JSON values (reports, analyses, summaries, all `serde::Serialize` in the library) and
//! NumPy arrays (state). Every array is a fresh copy: see `simulation.rs`.

use numpy::ndarray::Array2;
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyList, PyString, PyTuple};
use pyo3::IntoPyObjectExt;

/// A JSON value as Python: objects become dicts, arrays lists, null None.
pub fn json_to_py<'py>(py: Python<'py>, v: &serde_json::Value) -> PyResult<Bound<'py, PyAny>> {
    use serde_json::Value;
    match v {
        Value::Null => Ok(py.None().into_bound(py)),
        Value::Bool(b) => b.into_bound_py_any(py),
        Value::Number(n) => match (n.as_i64(), n.as_u64()) {
            (Some(i), _) => i.into_bound_py_any(py),
            (None, Some(u)) => u.into_bound_py_any(py),
            _ => n.as_f64().unwrap_or(f64::NAN).into_bound_py_any(py),
        },
        Value::String(s) => s.into_bound_py_any(py),
        Value::Array(a) => {
            let items = a.iter().map(|x| json_to_py(py, x)).collect::<PyResult<Vec<_>>>()?;
            Ok(PyList::new(py, items)?.into_any())
        }
        Value::Object(o) => {
            let d = PyDict::new(py);
            for (k, x) in o {
                d.set_item(k, json_to_py(py, x)?)?;
            }
            Ok(d.into_any())
        }
    }
}

/// Anything the library serialises, as Python (through its JSON form, as in summary.json).
pub fn to_py<'py, T: serde::Serialize>(py: Python<'py>, value: &T) -> PyResult<Bound<'py, PyAny>> {
    let v = serde_json::to_value(value)
        .map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(format!("cannot serialise: {e}")))?;
    json_to_py(py, &v)
}

/// A TOML value as Python: tables become dicts, arrays lists.
pub fn toml_to_py<'py>(py: Python<'py>, v: &toml::Value) -> PyResult<Bound<'py, PyAny>> {
    use toml::Value;
    match v {
        Value::String(s) => s.into_bound_py_any(py),
        Value::Integer(i) => i.into_bound_py_any(py),
        Value::Float(f) => f.into_bound_py_any(py),
        Value::Boolean(b) => b.into_bound_py_any(py),
        Value::Datetime(d) => d.to_string().into_bound_py_any(py),
        Value::Array(a) => {
            let items = a.iter().map(|x| toml_to_py(py, x)).collect::<PyResult<Vec<_>>>()?;
            Ok(PyList::new(py, items)?.into_any())
        }
        Value::Table(t) => table_to_py(py, t).map(Bound::into_any),
    }
}

pub fn table_to_py<'py>(py: Python<'py>, t: &toml::Table) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for (k, x) in t {
        d.set_item(k, toml_to_py(py, x)?)?;
    }
    Ok(d)
}

/// A Python value as TOML, for a scenario given as a dict. `Err((field, message))` names the
/// dotted field at fault. `None` values are left out (the key takes its default).
pub fn py_to_toml(v: &Bound<'_, PyAny>, field: &str) -> Result<Option<toml::Value>, (String, String)> {
    use toml::Value;
    let bad = |what: &str| (field.to_string(), what.to_string());
    if v.is_none() {
        return Ok(None);
    }
    if let Ok(b) = v.cast::<PyBool>() {
        return Ok(Some(Value::Boolean(b.is_true())));
    }
    if let Ok(s) = v.cast::<PyString>() {
        return Ok(Some(Value::String(s.to_string())));
    }
    if let Ok(d) = v.cast::<PyDict>() {
        return py_to_table(d, field).map(|t| Some(Value::Table(t)));
    }
    if v.is_instance_of::<PyList>() || v.is_instance_of::<PyTuple>() {
        let mut items = Vec::new();
        for (i, x) in v.try_iter().map_err(|_| bad("not iterable"))?.enumerate() {
            let x = x.map_err(|e| bad(&e.to_string()))?;
            if let Some(value) = py_to_toml(&x, &format!("{field}[{i}]"))? {
                items.push(value);
            }
        }
        return Ok(Some(Value::Array(items)));
    }
    if v.is_instance_of::<PyFloat>() {
        return v.extract::<f64>().map(|f| Some(Value::Float(f))).map_err(|e| bad(&e.to_string()));
    }
    if let Ok(i) = v.extract::<i64>() {
        return Ok(Some(Value::Integer(i)));
    }
    if let Ok(f) = v.extract::<f64>() {
        return Ok(Some(Value::Float(f)));
    }
    let type_name = v.get_type().name().map(|n| n.to_string()).unwrap_or_else(|_| "?".into());
    Err(bad(&format!(
        "a {type_name} is not a scenario value (expected a number, a string, a bool, a list or a dict)"
    )))
}

/// A Python dict as a TOML table (keys must be strings).
pub fn py_to_table(d: &Bound<'_, PyDict>, prefix: &str) -> Result<toml::Table, (String, String)> {
    let mut t = toml::Table::new();
    for (k, v) in d.iter() {
        let key: String = k.extract().map_err(|_| {
            (
                prefix.to_string(),
                format!("keys must be strings, got {}", k.repr().map_or("?".into(), |r| r.to_string())),
            )
        })?;
        let field = if prefix.is_empty() { key.clone() } else { format!("{prefix}.{key}") };
        if let Some(value) = py_to_toml(&v, &field)? {
            t.insert(key, value);
        }
    }
    Ok(t)
}

/// An (n, 2) float64 array of 2-vectors, copied.
pub fn xy_array<'py>(py: Python<'py>, points: impl Iterator<Item = [f64; 2]>) -> Bound<'py, PyArray2<f64>> {
    let flat: Vec<f64> = points.flatten().collect();
    let n = flat.len() / 2;
    let a = Array2::from_shape_vec((n, 2), flat).expect("n rows of 2");
    PyArray2::from_owned_array(py, a)
}

/// A float64 array, copied.
pub fn f64_array<'py>(py: Python<'py>, values: impl IntoIterator<Item = f64>) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_vec(py, values.into_iter().collect())
}

/// An (n, K) float64 array of K-vectors (3D points, quaternions), copied.
pub fn rows_array<'py, const K: usize>(
    py: Python<'py>,
    rows: impl Iterator<Item = [f64; K]>,
) -> Bound<'py, PyArray2<f64>> {
    let flat: Vec<f64> = rows.flatten().collect();
    let n = flat.len() / K;
    let a = Array2::from_shape_vec((n, K), flat).expect("n rows of K");
    PyArray2::from_owned_array(py, a)
}
