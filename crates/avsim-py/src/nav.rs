//! `avsim.NavGraph`: the navigation grid graph of a scene (thin wrapper over `avsim::nav`).

use crate::errors::IntoPyResult;
use avsim::nav::{Heading, NavGraph};
use numpy::{PyArray1, PyArray2, PyArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use std::sync::Arc;

/// The 4-connected navigation grid of a scene: nodes on walkable floor (metres), edges where the
/// agent's body can pass. Headings: 0 faces −z, 1 faces −x, 2 faces +z, 3 faces +x.
#[pyclass(name = "NavGraph", module = "avsim._native", frozen)]
pub struct PyNavGraph {
    pub inner: Arc<NavGraph>,
}

/// A node index from Python, checked against the graph.
fn node_arg(graph: &NavGraph, name: &'static str, node: i64) -> PyResult<u32> {
    match u32::try_from(node) {
        Ok(n) if (n as usize) < graph.num_nodes() => Ok(n),
        _ => Err(PyValueError::new_err(format!("invalid {name} = {node}: the graph has {} nodes", graph.num_nodes()))),
    }
}

fn heading_arg(heading: i64) -> PyResult<Heading> {
    u8::try_from(heading)
        .map_err(|_| avsim::Error::invalid("heading", heading, "expected 0, 1, 2 or 3"))
        .and_then(Heading::new)
        .py()
}

#[pymethods]
impl PyNavGraph {
    /// Number of nodes.
    #[getter]
    fn num_nodes(&self) -> usize {
        self.inner.num_nodes()
    }

    /// Node spacing in metres.
    #[getter]
    fn spacing(&self) -> f32 {
        self.inner.spacing_m()
    }

    /// Floor points of the nodes, (N, 3) float32 metres.
    #[getter]
    fn positions<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f32>>> {
        let flat: Vec<f32> = self.inner.positions().iter().flat_map(|p| p.to_array()).collect();
        PyArray1::from_vec(py, flat).reshape([self.inner.num_nodes(), 3])
    }

    /// Every edge once, (E, 2) int64 node indices, `a < b`.
    #[getter]
    fn edges<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<i64>>> {
        let edges = self.inner.edges();
        let flat: Vec<i64> = edges.iter().flat_map(|e| [e[0] as i64, e[1] as i64]).collect();
        PyArray1::from_vec(py, flat).reshape([edges.len(), 2])
    }

    /// Lattice coordinates (i, j) of the nodes, (N, 2) int32: x = i·spacing, z = j·spacing.
    #[getter]
    fn grid<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<i32>>> {
        let flat: Vec<i32> = self.inner.grid().iter().flatten().copied().collect();
        PyArray1::from_vec(py, flat).reshape([self.inner.num_nodes(), 2])
    }

    /// Shortest-path distance in metres from every node to `goal_node`, (N,) float32, inf where
    /// unreachable.
    fn geodesic_distances<'py>(&self, py: Python<'py>, goal_node: i64) -> PyResult<Bound<'py, PyArray1<f32>>> {
        let goal = node_arg(&self.inner, "goal_node", goal_node)?;
        let graph = self.inner.clone();
        let d = crate::pool::detach(py, move || graph.geodesic_distances(goal)).py()?;
        Ok(PyArray1::from_vec(py, d))
    }

    /// Minimal number of actions (turns, forwards and the final STOP) from `node` facing
    /// `heading` (0..3) to `goal`; None if unreachable.
    fn oracle_action_count(&self, py: Python<'_>, node: i64, heading: i64, goal: i64) -> PyResult<Option<u32>> {
        let node = node_arg(&self.inner, "node", node)?;
        let goal = node_arg(&self.inner, "goal", goal)?;
        let heading = heading_arg(heading)?;
        let graph = self.inner.clone();
        crate::pool::detach(py, move || graph.oracle_action_count(node, heading, goal)).py()
    }

    /// The neighbour of `node` in `heading` (0..3), or None.
    fn neighbor(&self, node: i64, heading: i64) -> PyResult<Option<u32>> {
        let node = node_arg(&self.inner, "node", node)?;
        Ok(self.inner.neighbor(node, heading_arg(heading)?))
    }

    /// The node nearest to `point` (x, y, z) metres: 3 numbers (a tuple, list or numpy array).
    /// ValueError for a wrong length or a non-finite coordinate.
    fn nearest_node(&self, point: &Bound<'_, PyAny>) -> PyResult<Option<u32>> {
        Ok(self.inner.nearest_node(crate::args::point(point, "point")?))
    }

    fn __len__(&self) -> usize {
        self.inner.num_nodes()
    }

    fn __repr__(&self) -> String {
        format!(
            "NavGraph(num_nodes={}, num_edges={}, spacing={})",
            self.inner.num_nodes(),
            self.inner.edges().len(),
            self.inner.spacing_m()
        )
    }
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyNavGraph>()?;
    Ok(())
}
