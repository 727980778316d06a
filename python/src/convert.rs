//! Conversions between Rust values and Python ones: NumPy arrays (through `numpy.frombuffer` and
//! `numpy.asarray`, so that the bindings need no array crate of their own), and serde values as Python dicts and lists (through JSON).

use pyo3::prelude::*;

/// A number NumPy arrays of clamber hold: its dtype and its bytes.
pub trait Element: Copy {
    /// The NumPy dtype.
    const DTYPE: &'static str;
    /// The native-endian bytes.
    fn ne_bytes(self) -> [u8; 8];
}

impl Element for f64 {
    const DTYPE: &'static str = "float64";
    fn ne_bytes(self) -> [u8; 8] {
        self.to_ne_bytes()
    }
}

impl Element for i64 {
    const DTYPE: &'static str = "int64";
    fn ne_bytes(self) -> [u8; 8] {
        self.to_ne_bytes()
    }
}

/// A NumPy array of `shape` holding `values` (row-major), made from their bytes: one copy into a writable
/// array, no Python object per number (as lists of lists, a 12 m plan's 22,700 configurations took 75 ms).
pub fn array<T: Element>(py: Python<'_>, values: &[T], shape: &[usize]) -> PyResult<Py<PyAny>> {
    let mut bytes = Vec::with_capacity(8 * values.len());
    for v in values {
        bytes.extend_from_slice(&v.ne_bytes());
    }
    let flat = py.import("numpy")?.call_method1("frombuffer", (pyo3::types::PyBytes::new(py, &bytes), T::DTYPE))?;
    Ok(flat.call_method1("reshape", (shape.to_vec(),))?.call_method0("copy")?.unbind())
}

/// The rows of a 2-D array-like of floats (a NumPy array, a list of lists); `name` names it in errors.
pub fn rows_f64(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Vec<Vec<f64>>> {
    let py = obj.py();
    let np = py.import("numpy")?;
    let a = np
        .call_method1("asarray", (obj, "float64"))
        .map_err(|e| crate::errors::argument(name, format!("not an array of numbers ({e})")))?;
    let ndim: usize = a.getattr("ndim")?.extract()?;
    if ndim != 2 {
        return Err(crate::errors::argument(name, format!("must be a 2-D array, got {ndim} dimensions")));
    }
    a.call_method0("tolist")?.extract()
}

/// A serde value as the Python value its JSON reads as (dicts, lists, numbers, strings, None).
pub fn to_py<T: serde::Serialize>(py: Python<'_>, value: &T) -> PyResult<Py<PyAny>> {
    let text = serde_json::to_string(value).map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(e.to_string()))?;
    Ok(py.import("json")?.call_method1("loads", (text,))?.unbind())
}

/// A Python value (dicts, lists, numbers, strings, None) as JSON; `name` names it in errors.
pub fn to_json(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<serde_json::Value> {
    let text: String = obj
        .py()
        .import("json")?
        .call_method1("dumps", (obj,))
        .map_err(|e| crate::errors::argument(name, format!("not JSON-like ({e})")))?
        .extract()?;
    serde_json::from_str(&text).map_err(|e| crate::errors::argument(name, e))
}

/// `base` (a serde record) with the keys of `changes` replaced, checked by `T`'s own deserializer: an
/// unknown key or a value of the wrong type is an error that names it (`prefix.key`, or the key alone for
/// an empty prefix; `name` for the whole when the deserializer refuses it).
pub fn merged<T: serde::Serialize + serde::de::DeserializeOwned>(
    base: &T,
    changes: &Bound<'_, PyAny>,
    prefix: &str,
    name: &str,
) -> PyResult<T> {
    let mut value = serde_json::to_value(base).map_err(|e| crate::errors::argument(name, e))?;
    let serde_json::Value::Object(changes) = to_json(changes, name)? else {
        return Err(crate::errors::argument(name, "must be a dict"));
    };
    merge_into(&mut value, changes, prefix)?;
    serde_json::from_value(value).map_err(|e| crate::errors::argument(name, e))
}

fn merge_into(
    value: &mut serde_json::Value,
    changes: serde_json::Map<String, serde_json::Value>,
    path: &str,
) -> PyResult<()> {
    let serde_json::Value::Object(fields) = value else { return Ok(()) };
    for (k, v) in changes {
        let here = if path.is_empty() { k.clone() } else { format!("{path}.{k}") };
        match fields.get_mut(&k) {
            None => {
                let known: Vec<&str> = fields.keys().map(String::as_str).collect();
                return Err(crate::errors::argument(&here, format!("unknown key (known: {})", known.join(", "))));
            }
            Some(slot @ serde_json::Value::Object(_)) => match v {
                serde_json::Value::Object(inner) => merge_into(slot, inner, &here)?,
                other => *slot = other,
            },
            Some(slot) => *slot = v,
        }
    }
    Ok(())
}

/// A duration argument in seconds: positive and finite, or absent.
pub fn seconds(name: &str, s: Option<f64>) -> PyResult<Option<f64>> {
    match s {
        Some(t) if !(t.is_finite() && t > 0.0) => {
            Err(crate::errors::argument(name, format!("must be a positive number of seconds, got {t}")))
        }
        s => Ok(s),
    }
}
