//! The benchmark scene sets (`avsim::task::benchmark`): their homes, fixed episodes and split
//! statistics as Python values; the files are written by `python -m avsim.export benchmark`.

use crate::errors::IntoPyResult;
use avsim::split::Split;
use avsim::task::{Benchmark, EnvConfig, World};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

fn json<'py>(py: Python<'py>, value: &impl serde::Serialize) -> PyResult<Bound<'py, PyAny>> {
    let value = serde_json::to_value(value).map_err(|e| PyValueError::new_err(e.to_string()))?;
    crate::value::to_python(py, &value)
}

/// The homes of each split of benchmark ``"replica"`` or ``"mp3d"``: ``{split: [{name,
/// nav_nodes, floor_area_m2, mean_geodesic_m}, ...]}``, in a fixed order.
#[pyfunction]
fn benchmark_homes<'py>(py: Python<'py>, benchmark: &str) -> PyResult<Bound<'py, PyDict>> {
    let benchmark = Benchmark::parse(benchmark).py()?;
    let homes = crate::pool::detach(py, || benchmark.homes()).py()?;
    let out = PyDict::new(py);
    for split in Split::ALL {
        out.set_item(split.as_str(), json(py, &homes.split(split))?)?;
    }
    Ok(out)
}

/// Per split of benchmark ``"replica"`` or ``"mp3d"``: homes, nav nodes, mean floor area (m²),
/// and the mean and quartiles of the start–goal geodesic distance (m) and of the
/// geodesic/Euclidean ratio over 1,000 episodes (the fixed ones of val and test).
#[pyfunction]
fn benchmark_statistics<'py>(py: Python<'py>, benchmark: &str) -> PyResult<Bound<'py, PyAny>> {
    let benchmark = Benchmark::parse(benchmark).py()?;
    let stats = crate::pool::detach(py, || avsim::task::benchmark::statistics::statistics(benchmark)).py()?;
    json(py, &stats)
}

/// The episodes an env made with ``config`` (the keyword arguments of ``avsim/AudioGoal-v0``)
/// replays, as dicts: a benchmark's fixed val/test episodes, a ``dataset`` file's, SoundSpaces'
/// split; None when it generates its episodes.
#[pyfunction]
fn replayed_episodes<'py>(py: Python<'py>, config: &Bound<'py, PyDict>) -> PyResult<Bound<'py, PyAny>> {
    let config = crate::value::from_python(config.as_any(), "")?;
    let world = crate::pool::detach(py, || EnvConfig::deserialize_validated(config).and_then(World::new)).py()?;
    match world.replayed_episodes() {
        Some(episodes) => json(py, &episodes),
        None => Ok(py.None().into_bound(py)),
    }
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(benchmark_homes, m)?)?;
    m.add_function(wrap_pyfunction!(benchmark_statistics, m)?)?;
    m.add_function(wrap_pyfunction!(replayed_episodes, m)?)?;
    m.add("TEST_EPISODE_COUNT", avsim::task::TEST_EPISODE_COUNT)?;
    m.add("BENCHMARKS", Benchmark::ALL.map(Benchmark::name).to_vec())?;
    Ok(())
}
