//! Python objects ↔ JSON-like values ([`serde_json::Value`]), so that the core's serde types cross
//! the binding as data: the config dict is read as it is (no JSON string in between, and no
//! lenient coercion: `True` is not `1`, `"no"` is not a bool), and episodes come back as dicts.

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
use serde_json::{Map, Number, Value};

/// The value of `obj`: None, bool, int, float, str, os.PathLike (as its path string), list or
/// tuple, dict with str keys. `path` names `obj` in errors (`sensors[1]`).
pub fn from_python(obj: &Bound<'_, PyAny>, path: &str) -> PyResult<Value> {
    let bad = |what: String| PyValueError::new_err(format!("invalid config key = '{path}': {what}"));
    if obj.is_none() {
        return Ok(Value::Null);
    }
    if let Ok(b) = obj.cast::<PyBool>() {
        return Ok(Value::Bool(b.is_true()));
    }
    if obj.is_instance_of::<PyInt>() {
        if let Ok(i) = obj.extract::<i64>() {
            return Ok(Value::from(i));
        }
        return obj.extract::<u64>().map(Value::from).map_err(|_| bad("integer out of range".into()));
    }
    if obj.is_instance_of::<PyFloat>() {
        let x: f64 = obj.extract()?;
        return Number::from_f64(x).map(Value::Number).ok_or_else(|| bad(format!("{x} is not a finite number")));
    }
    if let Ok(s) = obj.cast::<PyString>() {
        return Ok(Value::String(s.to_cow()?.into_owned()));
    }
    if obj.is_instance_of::<PyList>() || obj.is_instance_of::<PyTuple>() {
        let items = obj.try_iter()?.enumerate().map(|(i, item)| from_python(&item?, &format!("{path}[{i}]")));
        return items.collect::<PyResult<Vec<_>>>().map(Value::Array);
    }
    if let Ok(dict) = obj.cast::<PyDict>() {
        let mut map = Map::new();
        for (key, value) in dict.iter() {
            let key: String = key.extract().map_err(|_| bad(format!("keys must be strings, got {key}")))?;
            let inner = if path.is_empty() { key.clone() } else { format!("{path}.{key}") };
            map.insert(key, from_python(&value, &inner)?);
        }
        return Ok(Value::Object(map));
    }
    if obj.hasattr("__fspath__")? {
        let path_str: String = obj.call_method0("__fspath__")?.extract()?;
        return Ok(Value::String(path_str));
    }
    let type_name = obj.get_type().name().map(|n| n.to_string()).unwrap_or_else(|_| "?".into());
    Err(bad(format!("unsupported type {type_name}: expected None, bool, int, float, str, a path, a list or a dict")))
}

/// `value` as Python objects: None, bool, int, float, str, list, dict.
pub fn to_python<'py>(py: Python<'py>, value: &Value) -> PyResult<Bound<'py, PyAny>> {
    Ok(match value {
        Value::Null => py.None().into_bound(py),
        Value::Bool(b) => PyBool::new(py, *b).to_owned().into_any(),
        Value::Number(n) => match (n.as_i64(), n.as_u64(), n.as_f64()) {
            (Some(i), _, _) => i.into_pyobject(py)?.into_any(),
            (_, Some(u), _) => u.into_pyobject(py)?.into_any(),
            (_, _, x) => x.unwrap_or(f64::NAN).into_pyobject(py)?.into_any(),
        },
        Value::String(s) => PyString::new(py, s).into_any(),
        Value::Array(items) => {
            PyList::new(py, items.iter().map(|v| to_python(py, v)).collect::<PyResult<Vec<_>>>()?)?.into_any()
        }
        Value::Object(map) => {
            let dict = PyDict::new(py);
            for (k, v) in map {
                dict.set_item(k, to_python(py, v)?)?;
            }
            dict.into_any()
        }
    })
}
