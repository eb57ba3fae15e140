//! Numbers as users pass them: the one conversion of every point, size, direction, per-band value
//! and waveform that crosses the binding.
//!
//! [`floats`] takes a tuple, a list (nested for 2-D), a numpy array of any real dtype and any
//! memory layout (strided, Fortran order, reversed), or a scalar, and returns its shape and its
//! values as float32 in C order, every one finite. The shaped helpers below check the shape and
//! name the argument in every error: `ValueError` for a wrong length or a non-finite value,
//! `TypeError` for something that is not numbers at all (a string, `None`, a dict).

use avsim::Vec3;
use numpy::ndarray::{ArrayViewD, Ix1, Ix2};
use numpy::{PyReadonlyArrayDyn, PyUntypedArrayMethods};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::{IntoPyDict, PyBool, PyBytes, PyDict, PyString};

/// An n-dimensional block of finite float32 values, C order.
pub struct Floats {
    /// numpy's shape: `[]` for a scalar, `[n]` for a vector, `[rows, cols]` for a matrix.
    pub shape: Vec<usize>,
    /// The values, row-major.
    pub values: Vec<f32>,
}

fn type_error(name: &str, obj: &Bound<'_, PyAny>, expected: &str) -> PyErr {
    let type_name = obj.get_type().name().map(|n| n.to_string()).unwrap_or_else(|_| "?".into());
    PyTypeError::new_err(format!("invalid {name}: expected {expected}, got {type_name}"))
}

/// `obj` as float32 values with its shape; `expected` says in errors what the caller wants
/// ("3 numbers (x, y, z) in metres").
pub fn floats(obj: &Bound<'_, PyAny>, name: &str, expected: &str) -> PyResult<Floats> {
    let py = obj.py();
    // The fast path: a float32 array, read in place whatever its strides.
    let (shape, values): (Vec<usize>, Vec<f32>) = if let Ok(a) = obj.extract::<PyReadonlyArrayDyn<'_, f32>>() {
        (a.shape().to_vec(), row_major(a.as_array(), |v| v))
    } else {
        if obj.is_none() || obj.is_instance_of::<PyString>() || obj.is_instance_of::<PyBytes>() {
            return Err(type_error(name, obj, expected));
        }
        if obj.is_instance_of::<PyDict>() || obj.is_instance_of::<PyBool>() {
            return Err(type_error(name, obj, expected));
        }
        // Everything else through numpy: lists, tuples, numpy scalars, other dtypes and byte orders.
        static ASARRAY: PyOnceLock<Py<PyAny>> = PyOnceLock::new();
        let asarray = ASARRAY.import(py, "numpy", "asarray")?;
        let array = asarray.call1((obj,)).map_err(|e| {
            PyValueError::new_err(format!("invalid {name}: expected {expected}; numpy cannot read it: {e}"))
        })?;
        let kind: String = array.getattr("dtype")?.getattr("kind")?.extract()?;
        if !matches!(kind.as_str(), "f" | "i" | "u") {
            let dtype = array.getattr("dtype")?.str()?.to_string();
            let what = if kind == "b" { "booleans".to_string() } else { format!("dtype {dtype}") };
            return Err(PyTypeError::new_err(format!("invalid {name}: expected {expected}, got {what}")));
        }
        let copy = [("copy", false)].into_py_dict(py)?;
        let array = array.call_method("astype", ("float64",), Some(&copy))?;
        let a = array.extract::<PyReadonlyArrayDyn<'_, f64>>()?;
        (a.shape().to_vec(), row_major(a.as_array(), |v| v as f32))
    };
    if let Some(bad) = values.iter().find(|v| !v.is_finite()) {
        return Err(PyValueError::new_err(format!(
            "invalid {name} = {}: every value must be a finite number (found {bad}); expected {expected}",
            preview(&shape, &values)
        )));
    }
    Ok(Floats { shape, values })
}

/// The values of `a` in row-major order through `f`: one pass over the slice of a C-ordered array,
/// a walk over fixed-rank strides otherwise. (Walking a dynamic-rank view costs ~25 ns per value,
/// 80 % of a million-ray cast through `_testing.cast_rays`; a fixed-rank walk ~1 ns.)
fn row_major<T: Copy>(a: ArrayViewD<'_, T>, f: impl Fn(T) -> f32) -> Vec<f32> {
    if let Some(contiguous) = a.as_slice() {
        return contiguous.iter().map(|&v| f(v)).collect();
    }
    if let Ok(v) = a.view().into_dimensionality::<Ix1>() {
        return v.iter().map(|&x| f(x)).collect();
    }
    if let Ok(v) = a.view().into_dimensionality::<Ix2>() {
        return v.iter().map(|&x| f(x)).collect();
    }
    a.iter().map(|&x| f(x)).collect()
}

/// A short rendering of a value for an error message.
fn preview(shape: &[usize], values: &[f32]) -> String {
    match shape {
        [] => values.first().map_or_else(String::new, |v| v.to_string()),
        [n] if *n <= 8 => format!("{values:?}"),
        _ => format!("an array of shape {shape:?}"),
    }
}

fn wrong_shape(name: &str, f: &Floats, expected: &str) -> PyErr {
    let got = match f.shape.as_slice() {
        [] => format!("the scalar {}", preview(&f.shape, &f.values)),
        [n] => format!("{n} values {}", preview(&f.shape, &f.values)),
        shape => format!("an array of shape {shape:?}"),
    };
    PyValueError::new_err(format!("invalid {name} = {got}: expected {expected}"))
}

/// Exactly `N` numbers (a 1-D sequence of length `N`).
pub fn fixed<const N: usize>(obj: &Bound<'_, PyAny>, name: &str, expected: &str) -> PyResult<[f32; N]> {
    let f = floats(obj, name, expected)?;
    match (f.shape.as_slice(), <[f32; N]>::try_from(f.values.as_slice())) {
        ([n], Ok(values)) if *n == N => Ok(values),
        _ => Err(wrong_shape(name, &f, expected)),
    }
}

/// A point (or a size) in metres: 3 numbers x, y, z.
pub fn point(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Vec3> {
    fixed::<3>(obj, name, "3 numbers (x, y, z) in metres").map(Vec3::from_array)
}

/// Rows of `N` numbers: an (M, N) array or a list of M sequences of `N`; an empty list is no rows.
pub fn rows<const N: usize>(obj: &Bound<'_, PyAny>, name: &str, expected: &str) -> PyResult<Vec<[f32; N]>> {
    let f = floats(obj, name, expected)?;
    match f.shape.as_slice() {
        [0] => Ok(Vec::new()),
        [_, n] if *n == N => Ok(f.values.chunks_exact(N).map(|c| c.try_into().expect("chunks of N")).collect()),
        _ => Err(wrong_shape(name, &f, expected)),
    }
}

/// Points in metres: an (M, 3) array or a list of M points.
pub fn points(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Vec<Vec3>> {
    let rows = rows::<3>(obj, name, "points as an (M, 3) array or a list of (x, y, z) in metres")?;
    Ok(rows.into_iter().map(Vec3::from_array).collect())
}

/// One value or one per band: a scalar or a 1-D sequence (the core checks the count).
pub fn per_band(obj: &Bound<'_, PyAny>, name: &str, expected: &str) -> PyResult<Vec<f32>> {
    let f = floats(obj, name, expected)?;
    match f.shape.as_slice() {
        [] | [_] => Ok(f.values),
        _ => Err(wrong_shape(name, &f, expected)),
    }
}

/// A mono signal: a 1-D sequence of samples.
pub fn mono(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Vec<f32>> {
    let f = floats(obj, name, "a 1-D array of samples")?;
    match f.shape.as_slice() {
        [_] => Ok(f.values),
        _ => Err(wrong_shape(name, &f, "a 1-D array of samples")),
    }
}

/// A binaural signal: a (2, N) array, N ≥ 1, split into its left and right channels.
pub fn two_channels(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<(Vec<f32>, Vec<f32>)> {
    const EXPECTED: &str = "a (2, N) array with N ≥ 1 (left, right)";
    let f = floats(obj, name, EXPECTED)?;
    match f.shape.as_slice() {
        [2, n] if *n > 0 => {
            let n = *n;
            let mut left = f.values;
            let right = left.split_off(n);
            Ok((left, right))
        }
        _ => Err(wrong_shape(name, &f, EXPECTED)),
    }
}
