//! `avsim.Scene`: scene construction, export, rendering and the navigation graph.

use crate::errors::IntoPyResult;
use pyo3::prelude::*;
use std::sync::Arc;

/// A point as Python sees it: a 3-tuple of metres.
type Point3 = (f32, f32, f32);

/// A 3D indoor scene (metres, y up).
#[pyclass(name = "Scene", module = "avsim._native", frozen)]
pub struct PyScene {
    pub inner: Arc<avsim::scene::Scene>,
}

#[pymethods]
impl PyScene {
    /// An empty room spanning [0,x]×[0,y]×[0,z] for size = (x, y, z) metres, y the height, with one
    /// broadband absorption coefficient or one per octave band (125 Hz … 8 kHz).
    #[staticmethod]
    fn shoebox(py: Python<'_>, size: [f32; 3], absorption: Vec<f32>) -> PyResult<Self> {
        let scene = py.detach(|| avsim::scene::Scene::shoebox(size, &absorption)).py()?;
        Ok(PyScene { inner: Arc::new(scene) })
    }

    /// Loads a scene from a mesh file (.obj, .ply, .gltf, .glb); `up_axis` is "y" or "z" (z-up
    /// files such as Replica's mesh.ply are rotated so that +z becomes +y).
    /// Raises OSError for an unreadable file, ValueError for malformed content or an unknown up_axis.
    #[staticmethod]
    #[pyo3(signature = (path, up_axis = "y"))]
    fn from_file(py: Python<'_>, path: std::path::PathBuf, up_axis: &str) -> PyResult<Self> {
        let up_axis: avsim::geometry::UpAxis = up_axis.parse().py()?;
        let scene = py.detach(|| avsim::scene::Scene::from_file(&path, up_axis)).py()?;
        Ok(PyScene { inner: Arc::new(scene) })
    }

    /// Writes the scene mesh to `path`: .obj (with an .mtl beside it) or binary .ply, keeping
    /// material names and colours.
    fn export(&self, py: Python<'_>, path: std::path::PathBuf) -> PyResult<()> {
        let scene = Arc::clone(&self.inner);
        py.detach(move || scene.export(&path)).py()
    }

    /// Number of triangles of the scene mesh.
    #[getter]
    fn num_triangles(&self) -> usize {
        self.inner.num_triangles()
    }

    /// Stable short name (`replica-17`, `shoebox`, or the file stem).
    #[getter]
    fn name(&self) -> String {
        self.inner.name()
    }

    /// Bounding box as ((min_x, min_y, min_z), (max_x, max_y, max_z)) in metres.
    #[getter]
    fn bounds(&self) -> (Point3, Point3) {
        let b = self.inner.bounds;
        ((b.min.x, b.min.y, b.min.z), (b.max.x, b.max.y, b.max.z))
    }

    /// Depth and RGB seen from `position` (metres, the eye) facing `yaw` (degrees, 0 faces −z,
    /// +90 faces −x): `{"depth": (H, W) float32 z-depth in metres (0 where nothing is hit),
    /// "rgb": (H, W, 3) uint8}`. Rendered with the GIL released.
    #[pyo3(signature = (position, yaw, width=128, height=128, hfov=90.0))]
    fn render<'py>(
        &self,
        py: Python<'py>,
        position: Point3,
        yaw: f32,
        width: i64,
        height: i64,
        hfov: f64,
    ) -> PyResult<Bound<'py, pyo3::types::PyDict>> {
        crate::render::scene_render(py, &self.inner, position, yaw, width, height, hfov)
    }

    fn __repr__(&self) -> String {
        format!("Scene(name='{}', num_triangles={})", self.inner.name(), self.inner.num_triangles())
    }
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyScene>()?;
    Ok(())
}
