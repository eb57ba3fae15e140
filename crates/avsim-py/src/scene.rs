//! `avsim.Scene`: scene construction, export, rendering and the navigation graph.

use crate::errors::IntoPyResult;
use numpy::{PyArray1, PyArray2, PyArrayMethods};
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
    /// broadband absorption coefficient or one per octave band (125 Hz … 8 kHz). `size` and
    /// `absorption` may be tuples, lists or numpy arrays; `absorption` may be a single number.
    #[staticmethod]
    fn shoebox(py: Python<'_>, size: &Bound<'_, PyAny>, absorption: &Bound<'_, PyAny>) -> PyResult<Self> {
        let size = crate::args::point(size, "size")?.to_array();
        let absorption = crate::args::per_band(absorption, "absorption", "one absorption coefficient or one per band")?;
        let scene = crate::pool::detach(py, || avsim::scene::Scene::shoebox(size, &absorption)).py()?;
        Ok(PyScene { inner: Arc::new(scene) })
    }

    /// Loads a scene from a mesh file (.obj, .ply, .gltf, .glb); `up_axis` is "y" or "z" (z-up
    /// files such as Replica's mesh.ply are rotated so that +z becomes +y).
    /// Raises OSError for an unreadable file, ValueError for malformed content or an unknown up_axis.
    #[staticmethod]
    #[pyo3(signature = (path, up_axis = "y"))]
    fn from_file(py: Python<'_>, path: std::path::PathBuf, up_axis: &str) -> PyResult<Self> {
        let up_axis: avsim::geometry::UpAxis = up_axis.parse().py()?;
        let scene = crate::pool::detach(py, || avsim::scene::Scene::from_file(&path, up_axis)).py()?;
        Ok(PyScene { inner: Arc::new(scene) })
    }

    /// Writes the scene mesh to `path`: .obj (with an .mtl beside it) or binary .ply, keeping
    /// material names and colours.
    fn export(&self, py: Python<'_>, path: std::path::PathBuf) -> PyResult<()> {
        let scene = Arc::clone(&self.inner);
        crate::pool::detach(py, move || scene.export(&path)).py()
    }

    /// A procedural home for `seed` and `preset` ("replica": 1–6 rooms, 10–150 m²; "mp3d":
    /// 4–30 rooms, 50–1500 m²). Deterministic: the same arguments give the same mesh.
    #[staticmethod]
    #[pyo3(signature = (seed, preset = "replica"))]
    fn procedural(py: Python<'_>, seed: u64, preset: &str) -> PyResult<Self> {
        let preset: avsim::scene::Preset = preset.parse().py()?;
        let scene = crate::pool::detach(py, move || avsim::scene::Scene::procedural(seed, preset)).py()?;
        Ok(PyScene { inner: Arc::new(scene) })
    }

    /// The navigation grid graph with nodes every `spacing` metres (default: the preset's spacing
    /// for procedural scenes, 0.5 otherwise), for an agent of radius 0.2 m and height 1.5 m.
    #[pyo3(signature = (spacing = None))]
    fn nav_graph(&self, py: Python<'_>, spacing: Option<f32>) -> PyResult<crate::nav::PyNavGraph> {
        use avsim::nav::NavConfig;
        let config = match (spacing, &self.inner.source) {
            (Some(spacing), _) => NavConfig::with_spacing(spacing),
            (None, avsim::scene::SceneSource::Procedural { preset, .. }) => NavConfig::for_preset(*preset),
            (None, _) => NavConfig::default(),
        };
        let scene = self.inner.clone();
        let graph = crate::pool::detach(py, move || avsim::nav::NavGraph::build(&scene, &config)).py()?;
        Ok(crate::nav::PyNavGraph { inner: Arc::new(graph) })
    }

    /// Rooms of the floor plan: a list of dicts with `kind`, `min_xz`, `max_xz` (metres, the free
    /// floor inside the walls), `floor_y` and `ceiling_height` (metres).
    #[getter]
    fn rooms<'py>(&self, py: Python<'py>) -> PyResult<Vec<Bound<'py, pyo3::types::PyDict>>> {
        use pyo3::types::PyDictMethods;
        self.inner
            .rooms
            .iter()
            .map(|r| {
                let d = pyo3::types::PyDict::new(py);
                d.set_item("kind", r.kind.name())?;
                d.set_item("min_xz", (r.min_xz[0], r.min_xz[1]))?;
                d.set_item("max_xz", (r.max_xz[0], r.max_xz[1]))?;
                d.set_item("floor_y", r.floor_y)?;
                d.set_item("ceiling_height", r.ceiling_height_m)?;
                Ok(d)
            })
            .collect()
    }

    /// The mesh as arrays: vertices (V, 3) float32 metres, faces (F, 3) int64, and the material
    /// index of each face (F,) int64 into `material_names`.
    #[allow(clippy::type_complexity)]
    fn triangles<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<(Bound<'py, PyArray2<f32>>, Bound<'py, PyArray2<i64>>, Bound<'py, PyArray1<i64>>)> {
        let mesh = &self.inner.mesh;
        let v: Vec<f32> = mesh.positions.iter().flat_map(|p| p.to_array()).collect();
        let f: Vec<i64> = mesh.triangles.iter().flatten().map(|&i| i as i64).collect();
        let m: Vec<i64> = mesh.triangle_materials.iter().map(|&i| i as i64).collect();
        Ok((
            PyArray1::from_vec(py, v).reshape([mesh.positions.len(), 3])?,
            PyArray1::from_vec(py, f).reshape([mesh.triangles.len(), 3])?,
            PyArray1::from_vec(py, m),
        ))
    }

    /// Names of the mesh's materials (`"carpet"`, `"tile"`, …), indexed by `triangles()[2]`.
    #[getter]
    fn material_names(&self) -> Vec<String> {
        self.inner.mesh.materials.iter().map(|m| m.name.clone()).collect()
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
    /// "rgb": (H, W, 3) uint8}`. `position` is 3 numbers (a tuple, list or numpy array). Rendered
    /// with the GIL released.
    #[pyo3(signature = (position, yaw, width=128, height=128, hfov=90.0))]
    fn render<'py>(
        &self,
        py: Python<'py>,
        position: &Bound<'py, PyAny>,
        yaw: f32,
        width: i64,
        height: i64,
        hfov: f64,
    ) -> PyResult<Bound<'py, pyo3::types::PyDict>> {
        let position = crate::args::point(position, "position")?;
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
