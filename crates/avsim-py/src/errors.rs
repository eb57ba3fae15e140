//! Maps avsim errors to Python exceptions: OS problems to `OSError`, bad values to `ValueError`,
//! misuse of an object's state to `RuntimeError`. The message always comes from avsim and names
//! the bad value.

use pyo3::exceptions::{PyOSError, PyRuntimeError, PyValueError};
use pyo3::{PyErr, PyResult};

/// Converts an avsim error into the matching Python exception.
pub fn to_py(err: avsim::Error) -> PyErr {
    use avsim::Error as E;
    let message = err.to_string();
    match err {
        E::Io { .. } => PyOSError::new_err(message),
        E::State(_) => PyRuntimeError::new_err(message),
        E::Format { .. } | E::InvalidMesh(_) | E::InvalidArgument { .. } | E::NoWalkableFloor(_) => {
            PyValueError::new_err(message)
        }
    }
}

/// `Result<T, avsim::Error>` → `PyResult<T>`.
pub trait IntoPyResult<T> {
    /// Maps the error with [`to_py`].
    fn py(self) -> pyo3::PyResult<T>;
}

impl<T> IntoPyResult<T> for avsim::Result<T> {
    fn py(self) -> pyo3::PyResult<T> {
        self.map_err(to_py)
    }
}

/// A rate in Hz from Python: any integer that fits `u32`. Only the conversion is checked here;
/// the supported range is the core's one check (`avsim::audio::check_sample_rate`).
pub fn rate_hz(name: &str, value: i64) -> PyResult<u32> {
    u32::try_from(value)
        .map_err(|_| PyValueError::new_err(format!("invalid {name} = {value}: must be a positive rate in Hz")))
}
