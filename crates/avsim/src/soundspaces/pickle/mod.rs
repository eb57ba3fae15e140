//! SoundSpaces' navigation graphs (`data/metadata/<dataset>/<scene>/graph.pkl`): a pickled
//! `networkx.Graph` whose nodes are indices into `points.txt` and carry a `point` attribute, the
//! node's position in metres in the habitat frame.
//!
//! Reading is done by a restricted unpickler: a small virtual machine for the opcodes of pickle
//! protocols 0–5 that builds plain values only (None, bools, ints, floats, strings, bytes, lists,
//! tuples, dicts, sets). A global (a class or a function) becomes an opaque name, and calling one
//! (`REDUCE`, `NEWOBJ`, `BUILD`, …) only records the callable, its arguments and its state as an
//! opaque object: nothing is ever imported or called, so a hostile pickle cannot run code. Every
//! length is checked against the bytes that remain and every operation is O(its input), so memory
//! and time stay linear in the file size on any input. A second step, [`parse_graph`], then
//! recognises networkx's `Graph` state (`_node` and `_adj`) in those values, and the few numpy
//! constructions that SoundSpaces' points use: `numpy.float64` scalars
//! (`numpy.core.multiarray.scalar(dtype, bytes)`) and small arrays (`_reconstruct` or, in
//! protocol 5, `_frombuffer`), decoded from their raw bytes, never by calling numpy.
//!
//! Writing ([`write_graph`]) emits protocol 2, which every Python 3 (and 2.7) reads, with the
//! `__dict__` of a networkx 3 `Graph`, so Python's `pickle.load` returns a working
//! `networkx.Graph` with plain-float `point` tuples.
//!
//! Submodules: `op` the opcodes, `value` the values and their heap, `vm` the virtual machine's
//! state and primitives, `exec` what each opcode does, `literals` the text protocol's literals,
//! `recognise` networkx's and numpy's constructions in its values, `write` the writer.
//!
//! Not supported (each is a clear error): integers beyond 64 bits, out-of-band buffers
//! (`NEXT_BUFFER`, `READONLY_BUFFER`), persistent ids and the extension registry (`EXT1`…), none
//! of which a networkx graph uses.

use crate::{Error, Result};
use std::collections::HashMap;
use std::path::Path;

/// The format name in error messages.
const FORMAT: &str = "graph pickle";

/// A navigation graph as SoundSpaces stores it: nodes with positions, undirected edges.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct PickledGraph {
    /// Node ids (indices into the scene's `points.txt`) in the pickle's node order.
    pub nodes: Vec<i64>,
    /// The `point` attribute of each node (same order as `nodes`): its position in metres, in the
    /// habitat frame (y up), or `None` if the node has no `point`.
    pub points: Vec<Option<[f64; 3]>>,
    /// Every undirected edge once, as `(a, b)` node ids with `a < b`, sorted.
    pub edges: Vec<(i64, i64)>,
}

/// Reads a `graph.pkl` file; see [`parse_graph`].
///
/// # Errors
/// [`Error::Io`] if the file cannot be read, otherwise those of [`parse_graph`].
pub fn read_graph(path: &Path) -> Result<PickledGraph> {
    let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
    parse_graph(&bytes, path)
}

/// Parses the bytes of a pickled networkx graph (any protocol, 0–5) without executing anything.
///
/// The top object must be an instance of a class whose name ends in `Graph` (networkx's `Graph`,
/// also `DiGraph` or `MultiGraph`, whose `_adj` has the same keys) with a state dict holding
/// `_node` (node → attribute dict) and `_adj` (node → neighbour → edge data); networkx 1.x's `node`
/// and `adj` are accepted too. Node ids must be ints (Python or numpy); a `point` must be 3 numbers
/// (a tuple or list of ints, floats or numpy scalars, or a numpy array of 3 elements). Edges are
/// read from `_adj`, direction and self-loops dropped.
///
/// # Errors
/// [`Error::Format`] (format `"graph pickle"`, with `path` only for the message) naming the byte
/// offset and opcode of a malformed pickle, or what in the decoded value is not a graph.
pub fn parse_graph(bytes: &[u8], path: &Path) -> Result<PickledGraph> {
    let fail = |message: String| Error::format(FORMAT, path, message);
    let (heap, top) = Unpickler::new(bytes).run().map_err(fail)?;
    heap.graph(top).map_err(fail)
}

/// Writes `graph` as a pickle (protocol 2) that Python's `pickle.load` turns into a
/// `networkx.Graph`; see [`encode_graph`].
///
/// # Errors
/// [`Error::Io`] if the file cannot be written.
pub fn write_graph(graph: &PickledGraph, path: &Path) -> Result<()> {
    std::fs::write(path, encode_graph(graph)).map_err(|e| Error::io(path, e))
}

/// Encodes `graph` as a protocol-2 pickle of a `networkx.classes.graph.Graph`, as networkx 3 pickles
/// one: its `__dict__` is `{'graph': {}, '_node': {id: {'point': (x, y, z)}}, '_adj': {id: {nbr:
/// {}}}, '__networkx_cache__': {}}`, the two directions of an edge sharing one edge-data dict.
///
/// The graph is the one networkx builds by `add_node(id, point=p)` for each node in order (with no
/// `point` where it is `None` or missing) and then `add_edge(a, b)` for each edge: a node listed
/// twice appears once, at its first place; an edge endpoint that is not a node is added as a node
/// without a point; an edge listed twice, in either direction, appears once; a self-loop is kept
/// (as networkx keeps it; [`parse_graph`] drops it). So for a graph as
/// [`parse_graph`] returns it, `parse_graph(&encode_graph(g))` is `g`.
pub fn encode_graph(graph: &PickledGraph) -> Vec<u8> {
    let mut nx = NetworkxGraph::default();
    for (i, &id) in graph.nodes.iter().enumerate() {
        let slot = nx.slot(id);
        // networkx's add_node updates the attribute dict: a later point replaces an earlier one.
        if let Some(Some(point)) = graph.points.get(i) {
            nx.points[slot] = Some(*point);
        }
    }
    let mut edge_numbers: HashMap<(i64, i64), usize> = HashMap::new();
    for &(a, b) in &graph.edges {
        let (slot_a, slot_b) = (nx.slot(a), nx.slot(b));
        let next = edge_numbers.len();
        let number = *edge_numbers.entry((a.min(b), a.max(b))).or_insert(next);
        if number != next {
            continue;
        }
        nx.neighbours[slot_a].push((b, number));
        if a != b {
            nx.neighbours[slot_b].push((a, number));
        }
    }
    let NetworkxGraph { ids, points, neighbours, .. } = nx;

    let mut w = Writer { out: Vec::new(), next_memo: 0 };
    w.out.extend_from_slice(&[op::PROTO, 2]);
    w.out.push(op::GLOBAL);
    w.out.extend_from_slice(b"networkx.classes.graph\nGraph\n");
    w.out.extend_from_slice(&[op::EMPTY_TUPLE, op::NEWOBJ, op::EMPTY_DICT, op::MARK]);
    w.str("graph");
    w.out.push(op::EMPTY_DICT);

    w.str("_node");
    w.out.extend_from_slice(&[op::EMPTY_DICT, op::MARK]);
    for (&id, point) in ids.iter().zip(&points) {
        w.int(id);
        w.out.push(op::EMPTY_DICT);
        if let Some([x, y, z]) = point {
            w.str("point");
            for c in [x, y, z] {
                w.out.push(op::BINFLOAT);
                w.out.extend_from_slice(&c.to_be_bytes());
            }
            w.out.extend_from_slice(&[op::TUPLE3, op::SETITEM]);
        }
    }
    w.out.push(op::SETITEMS);

    w.str("_adj");
    w.out.extend_from_slice(&[op::EMPTY_DICT, op::MARK]);
    let mut edge_memo: Vec<Option<u32>> = vec![None; edge_numbers.len()];
    for (&id, nbrs) in ids.iter().zip(&neighbours) {
        w.int(id);
        w.out.extend_from_slice(&[op::EMPTY_DICT, op::MARK]);
        for &(nbr, number) in nbrs {
            w.int(nbr);
            match edge_memo.get(number).copied().flatten() {
                Some(index) => w.get(index),
                None => {
                    w.out.push(op::EMPTY_DICT);
                    if let (Some(index), Some(entry)) = (w.put(), edge_memo.get_mut(number)) {
                        *entry = Some(index);
                    }
                }
            }
        }
        w.out.push(op::SETITEMS);
    }
    w.out.push(op::SETITEMS);

    // networkx ≥ 3.3 keeps its dispatch cache in `__dict__`; older versions ignore the extra key.
    w.str("__networkx_cache__");
    w.out.push(op::EMPTY_DICT);
    w.out.extend_from_slice(&[op::SETITEMS, op::BUILD, op::STOP]);
    w.out
}

/// The graph networkx holds after `add_node`s and `add_edge`s, in its insertion orders.
#[derive(Default)]
struct NetworkxGraph {
    slot_of: HashMap<i64, usize>,
    ids: Vec<i64>,
    points: Vec<Option<[f64; 3]>>,
    /// Each node's neighbours in insertion order, with the number of the edge, so that both
    /// directions of an edge can share one edge-data dict.
    neighbours: Vec<Vec<(i64, usize)>>,
}

impl NetworkxGraph {
    /// The index of node `id`, added without a point if new.
    fn slot(&mut self, id: i64) -> usize {
        *self.slot_of.entry(id).or_insert_with(|| {
            self.ids.push(id);
            self.points.push(None);
            self.neighbours.push(Vec::new());
            self.ids.len() - 1
        })
    }
}

mod exec;
mod literals;
mod op;
mod recognise;
mod value;
mod vm;
mod write;

use vm::Unpickler;
use write::Writer;

#[cfg(test)]
mod tests;
