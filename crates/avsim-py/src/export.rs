//! `avsim.SoundSpacesExport`: procedural scenes written as SoundSpaces data (thin wrapper over
//! `avsim::task::export`; the CLI with its progress bar is `python -m avsim.export`).

use crate::errors::IntoPyResult;
use avsim::soundspaces::Dataset;
use avsim::split::Split;
use avsim::task::export::{ExportSpec, SoundSpacesExport};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;

/// An export of procedural scenes to SoundSpaces 1.0's `data/` layout: ``scenes()`` lists the
/// (split, index) pairs, ``export_scene(split, index)`` writes one (mesh, graph, RIRs of its
/// goals) and returns what it wrote, ``finish()`` writes the episodes and sounds.
#[pyclass(name = "SoundSpacesExport", module = "avsim._native")]
pub struct PySoundSpacesExport {
    inner: Option<SoundSpacesExport>,
}

fn dataset_arg(preset: &str) -> avsim::Result<Dataset> {
    match preset {
        "replica" => Ok(Dataset::Replica),
        "mp3d" => Ok(Dataset::Mp3d),
        other => Err(avsim::Error::invalid("preset", format!("'{other}'"), "expected 'replica' or 'mp3d'")),
    }
}

impl PySoundSpacesExport {
    fn export(&mut self) -> PyResult<&mut SoundSpacesExport> {
        self.inner.as_mut().ok_or_else(|| pyo3::exceptions::PyRuntimeError::new_err("the export is finished"))
    }
}

#[pymethods]
impl PySoundSpacesExport {
    #[new]
    #[pyo3(signature = (out, preset = "replica", scenes = 2, episodes = 20, sources = 2, seed = 0,
                        acoustic_quality = "fast", rir_floor_db = -80.0, splits = None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        out: PathBuf,
        preset: &str,
        scenes: u32,
        episodes: u32,
        sources: u32,
        seed: u64,
        acoustic_quality: &str,
        rir_floor_db: f32,
        splits: Option<Vec<String>>,
    ) -> PyResult<Self> {
        let splits = match splits {
            Some(names) => names.iter().map(|s| s.parse()).collect::<avsim::Result<Vec<Split>>>().py()?,
            None => Split::ALL.to_vec(),
        };
        let spec = ExportSpec {
            dataset: dataset_arg(preset).py()?,
            splits,
            scenes_per_split: scenes,
            episodes_per_scene: episodes,
            sources_per_scene: sources,
            seed,
            acoustic_quality: acoustic_quality.to_string(),
            rir_floor_db,
        };
        let inner = crate::pool::detach(py, move || SoundSpacesExport::new(out, spec)).py()?;
        Ok(PySoundSpacesExport { inner: Some(inner) })
    }

    /// The scenes to write, as ``(split, index)`` pairs.
    fn scenes(&mut self) -> PyResult<Vec<(String, u32)>> {
        Ok(self.export()?.scenes().into_iter().map(|(s, k)| (s.as_str().to_string(), k)).collect())
    }

    /// Writes scene ``index`` of ``split``; returns its name, node count, RIR files and bytes.
    fn export_scene<'py>(&mut self, py: Python<'py>, split: &str, index: u32) -> PyResult<Bound<'py, PyDict>> {
        let split: Split = split.parse().py()?;
        let export = self.export()?;
        let scene = crate::pool::detach(py, || export.export_scene(split, index)).py()?;
        let out = PyDict::new(py);
        out.set_item("split", scene.split.as_str())?;
        out.set_item("name", scene.name)?;
        out.set_item("nodes", scene.nodes)?;
        out.set_item("rirs", scene.rirs)?;
        out.set_item("rir_bytes", scene.rir_bytes)?;
        Ok(out)
    }

    /// Writes the episodes and sounds; returns the data folder.
    fn finish(&mut self, py: Python<'_>) -> PyResult<PathBuf> {
        let export =
            self.inner.take().ok_or_else(|| pyo3::exceptions::PyRuntimeError::new_err("the export is finished"))?;
        crate::pool::detach(py, move || export.finish()).py()
    }
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PySoundSpacesExport>()?;
    Ok(())
}
