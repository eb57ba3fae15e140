//! Placeholder until the restricted pickle reader lands (branch `ss-pickle`).

/// A networkx graph as read from a pickle.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct PickledGraph {
    /// Node ids in the pickle's node order.
    pub nodes: Vec<i64>,
    /// `point` attribute of each node (same order), metres, if the node has one.
    pub points: Vec<Option<[f64; 3]>>,
    /// Every undirected edge once, as (a, b) node ids with a < b, sorted.
    pub edges: Vec<(i64, i64)>,
}

/// Reads `graph.pkl`.
pub fn read_graph(path: &std::path::Path) -> crate::Result<PickledGraph> {
    Err(crate::Error::format("graph pickle", path, "not implemented yet"))
}

/// Writes `graph.pkl`.
pub fn write_graph(_graph: &PickledGraph, path: &std::path::Path) -> crate::Result<()> {
    Err(crate::Error::format("graph pickle", path, "not implemented yet"))
}

/// Parses the bytes of a `graph.pkl`.
pub fn parse_graph(_bytes: &[u8], path: &std::path::Path) -> crate::Result<PickledGraph> {
    Err(crate::Error::format("graph pickle", path, "not implemented yet"))
}
