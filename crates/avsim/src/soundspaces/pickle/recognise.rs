//! Recognising networkx's `Graph` state and numpy's scalars and arrays in unpickled values.

use super::literals::show;
use super::value::{Heap, Obj, Value};
use super::PickledGraph;
use std::borrow::Cow;
use std::collections::HashMap;

/// The modules numpy's pickled multiarray functions come from (numpy 2 renamed `core` to `_core`).
pub(super) const MULTIARRAY: [&str; 2] = ["numpy.core.multiarray", "numpy._core.multiarray"];
pub(super) const NUMERIC: [&str; 2] = ["numpy.core.numeric", "numpy._core.numeric"];

/// A number decoded from numpy bytes.
#[derive(Debug, Clone, Copy)]
pub(super) enum Number {
    Int(i64),
    Float(f64),
}

impl Number {
    pub(super) fn as_f64(self) -> f64 {
        match self {
            Number::Int(i) => i as f64,
            Number::Float(f) => f,
        }
    }
}

/// A numpy dtype of numbers: kind `f`, `i` or `u`, element size in bytes, byte order.
#[derive(Debug, Clone, Copy)]
pub(super) struct Dtype {
    pub(super) kind: u8,
    pub(super) size: usize,
    pub(super) big_endian: bool,
}

impl Dtype {
    /// Decodes one element; `bytes` has exactly `self.size` bytes.
    pub(super) fn decode(self, bytes: &[u8]) -> Result<Number, String> {
        let mut le = [0u8; 8];
        let n = bytes.len().min(8);
        le[..n].copy_from_slice(&bytes[..n]);
        if self.big_endian {
            le[..n].reverse();
        }
        Ok(match (self.kind, self.size) {
            (b'f', 8) => Number::Float(f64::from_le_bytes(le)),
            (b'f', 4) => Number::Float(f32::from_le_bytes([le[0], le[1], le[2], le[3]]).into()),
            (b'i', 1) => Number::Int(i8::from_le_bytes([le[0]]).into()),
            (b'i', 2) => Number::Int(i16::from_le_bytes([le[0], le[1]]).into()),
            (b'i', 4) => Number::Int(i32::from_le_bytes([le[0], le[1], le[2], le[3]]).into()),
            (b'i', 8) => Number::Int(i64::from_le_bytes(le)),
            (b'u', 1 | 2 | 4 | 8) => {
                let value = u64::from_le_bytes(le);
                Number::Int(i64::try_from(value).map_err(|_| format!("numpy uint {value} does not fit in 64 bits"))?)
            }
            _ => return Err(format!("numpy dtype {}{} is not supported", char::from(self.kind), self.size)),
        })
    }
}

impl Heap {
    /// Extracts networkx's Graph state from the top value of the pickle.
    ///
    /// Every container is visited once (a node's attribute dict is parsed once however many nodes
    /// share it, and nodes may not share a neighbour dict), so the work and the graph's size stay
    /// linear in the pickle's size even when it reuses memoized containers.
    pub(super) fn graph(&self, top: Value) -> Result<PickledGraph, String> {
        let not_a_graph = |what: String| {
            format!("the pickle is {what}, not a networkx Graph (expected an object with '_node' and '_adj')")
        };
        let Some(Obj::Object { callable, args, state }) = self.get(top) else {
            return Err(not_a_graph(self.describe(top)));
        };
        // Protocols 0 and 1 build an instance with copyreg._reconstructor(cls, object, None).
        let class = match self.global(*callable) {
            Some(("copyreg" | "copy_reg", "_reconstructor")) => self.items(*args).and_then(|a| a.first().copied()),
            _ => Some(*callable),
        };
        if !class.and_then(|c| self.global(c)).is_some_and(|(_, name)| name.ends_with("Graph")) {
            return Err(not_a_graph(self.describe(top)));
        }
        // A class with __slots__ has the state (dict, slots).
        let state = state.map(|s| match self.tuple(s) {
            Some([dict, _slots]) => *dict,
            _ => s,
        });
        let Some(state) = state.and_then(|s| self.dict(s)) else {
            return Err(format!("the Graph ({}) has no state dict (no BUILD with a dict)", self.describe(top)));
        };
        // networkx 1.x named them `node` and `adj`.
        let field = |names: [&str; 2]| names.iter().find_map(|name| self.lookup(state, name));
        let (Some(node_dict), Some(adj_dict)) = (field(["_node", "node"]), field(["_adj", "adj"])) else {
            return Err(format!("the Graph's state has no '_node' or no '_adj' ({})", self.describe(top)));
        };
        let node_pairs =
            self.dict(node_dict).ok_or_else(|| format!("'_node' is {}, not a dict", self.describe(node_dict)))?;
        let adj_pairs =
            self.dict(adj_dict).ok_or_else(|| format!("'_adj' is {}, not a dict", self.describe(adj_dict)))?;

        let mut graph = PickledGraph::default();
        let mut slot_of: HashMap<i64, usize> = HashMap::new();
        // Keyed by heap index: the point of each attribute dict already parsed.
        let mut point_of_attrs: HashMap<usize, Option<[f64; 3]>> = HashMap::new();
        for &(key, attrs) in node_pairs {
            let id = self.node_id(key).map_err(|e| format!("a key of '_node' {e}"))?;
            let cached = match attrs {
                Value::Ref(index) => point_of_attrs.get(&index).copied(),
                _ => None,
            };
            let point = match cached {
                Some(point) => point,
                None => {
                    let point = self.node_point(attrs).map_err(|e| format!("node {id}: {e}"))?;
                    if let Value::Ref(index) = attrs {
                        point_of_attrs.insert(index, point);
                    }
                    point
                }
            };
            // A repeated key keeps its first place and takes the last value, as a Python dict does.
            match slot_of.get(&id) {
                Some(&slot) => graph.points[slot] = point,
                None => {
                    slot_of.insert(id, graph.nodes.len());
                    graph.nodes.push(id);
                    graph.points.push(point);
                }
            }
        }

        // Keyed by heap index: the node whose neighbour dict it is.
        let mut owner_of_neighbours: HashMap<usize, i64> = HashMap::new();
        for &(key, neighbours) in adj_pairs {
            let a = self.node_id(key).map_err(|e| format!("a key of '_adj' {e}"))?;
            if !slot_of.contains_key(&a) {
                return Err(format!("'_adj' has node {a}, which is not in '_node'"));
            }
            let Some(neighbour_pairs) = self.dict(neighbours) else {
                return Err(format!("'_adj' of node {a} is {}, not a dict", self.describe(neighbours)));
            };
            // networkx gives each node its own neighbour dict; sharing one would let a small
            // pickle describe a huge graph.
            if let Value::Ref(index) = neighbours {
                if let Some(owner) = owner_of_neighbours.insert(index, a) {
                    if owner != a {
                        return Err(format!("nodes {owner} and {a} share one neighbour dict in '_adj'"));
                    }
                    // The same node listed twice with the same dict: its edges are in already.
                    continue;
                }
            }
            for &(key, _data) in neighbour_pairs {
                let b = self.node_id(key).map_err(|e| format!("a neighbour of node {a} {e}"))?;
                if !slot_of.contains_key(&b) {
                    return Err(format!("edge ({a}, {b}) goes to node {b}, which is not in '_node'"));
                }
                if a != b {
                    graph.edges.push((a.min(b), a.max(b)));
                }
            }
        }
        graph.edges.sort_unstable();
        graph.edges.dedup();
        Ok(graph)
    }

    /// The `point` in a node's attribute dict, if it has one.
    pub(super) fn node_point(&self, attrs: Value) -> Result<Option<[f64; 3]>, String> {
        let Some(attrs) = self.dict(attrs) else {
            return Err(format!("the attributes are {}, not a dict", self.describe(attrs)));
        };
        match self.lookup(attrs, "point") {
            Some(point) => self.point(point).map(Some).map_err(|e| format!("'point' {e}")),
            None => Ok(None),
        }
    }

    /// A node id: a Python int, or a numpy integer scalar.
    pub(super) fn node_id(&self, value: Value) -> Result<i64, String> {
        match value {
            Value::Int(id) => Ok(id),
            _ => match self.numpy_scalar(value) {
                Some(Ok(Number::Int(id))) => Ok(id),
                Some(Err(e)) => Err(format!("is a bad numpy scalar: {e}")),
                _ => Err(format!("is {}, not an int node id", self.describe(value))),
            },
        }
    }

    /// A `point`: 3 numbers in a tuple, list or numpy array.
    pub(super) fn point(&self, value: Value) -> Result<[f64; 3], String> {
        if let Some(items) = self.items(value) {
            let [x, y, z] = items else {
                return Err(format!("is not 3 numbers (it is {})", self.describe(value)));
            };
            let mut point = [0.0; 3];
            for (i, (slot, &item)) in point.iter_mut().zip([x, y, z]).enumerate() {
                *slot = self.number(item).map_err(|e| format!("is not 3 numbers (element {i} {e})"))?;
            }
            return Ok(point);
        }
        match self.numpy_array(value, 3) {
            Some(Ok(numbers)) => match numbers[..] {
                [x, y, z] => Ok([x, y, z].map(Number::as_f64)),
                _ => Err(format!("is not 3 numbers (it is a numpy array of {})", numbers.len())),
            },
            Some(Err(e)) => Err(format!("is not 3 numbers (it is a numpy array: {e})")),
            None => Err(format!("is not 3 numbers (it is {})", self.describe(value))),
        }
    }

    /// A Python int or float, or a numpy scalar, as f64.
    pub(super) fn number(&self, value: Value) -> Result<f64, String> {
        match value {
            Value::Int(i) => Ok(i as f64),
            Value::Float(f) => Ok(f),
            _ => match self.numpy_scalar(value) {
                Some(Ok(number)) => Ok(number.as_f64()),
                Some(Err(e)) => Err(format!("is a bad numpy scalar: {e}")),
                None => Err(format!("is {}, not a number", self.describe(value))),
            },
        }
    }

    /// `numpy.core.multiarray.scalar(dtype, raw_bytes)`, as numpy pickles a scalar such as
    /// `numpy.float64`; `None` if `value` is not one.
    pub(super) fn numpy_scalar(&self, value: Value) -> Option<Result<Number, String>> {
        let (args, _) = self.call_of(value, &MULTIARRAY.map(|module| (module, "scalar")))?;
        let decode = || {
            let Some(&[dtype, raw]) = self.items(args) else {
                return Err(format!("the arguments are {}, not (dtype, bytes)", self.describe(args)));
            };
            let dtype = self.dtype(dtype)?;
            let raw = self.bytes_like(raw, dtype.size)?;
            if raw.len() != dtype.size {
                return Err(format!("{} bytes for a {}-byte dtype", raw.len(), dtype.size));
            }
            dtype.decode(&raw)
        };
        Some(decode())
    }

    /// The elements, in storage order, of a numpy array of at most `max_elements` as pickled by
    /// `ndarray.__reduce__` (`_reconstruct` and a `BUILD` state) or, in protocol 5, by
    /// `_frombuffer`; `None` if `value` is not one. A larger array is an error before anything is
    /// decoded, so one shared by many nodes costs little.
    pub(super) fn numpy_array(&self, value: Value, max_elements: usize) -> Option<Result<Vec<Number>, String>> {
        let (shape, dtype, data) =
            if let Some((_, state)) = self.call_of(value, &MULTIARRAY.map(|module| (module, "_reconstruct"))) {
                // The state is (version, shape, dtype, is_fortran, data), or the same without version.
                match state.and_then(|s| self.tuple(s)) {
                    Some(&[_, shape, dtype, _, data] | &[shape, dtype, _, data]) => (shape, dtype, data),
                    _ => return Some(Err("no (version, shape, dtype, is_fortran, data) state".into())),
                }
            } else {
                let (args, _) = self.call_of(value, &NUMERIC.map(|module| (module, "_frombuffer")))?;
                match self.items(args) {
                    Some(&[data, dtype, shape, _order]) => (shape, dtype, data),
                    _ => return Some(Err(format!("_frombuffer's arguments are {}", self.describe(args)))),
                }
            };
        let decode = || {
            // numpy allows at most 64 dimensions.
            let dims = self.items(shape).filter(|d| d.len() <= 64);
            let dims = dims.ok_or_else(|| format!("the shape is {}", self.describe(shape)))?;
            let mut count: usize = 1;
            for &dim in dims {
                let dim = match dim {
                    Value::Int(d) => usize::try_from(d).ok(),
                    _ => None,
                };
                count = dim.and_then(|d| count.checked_mul(d)).ok_or("the shape is not of sizes")?;
            }
            if count > max_elements {
                return Err(format!("{count} elements"));
            }
            let dtype = self.dtype(dtype)?;
            let raw = self.bytes_like(data, count * dtype.size)?;
            if raw.len() != count * dtype.size {
                return Err(format!("{} bytes for {count} elements of {} bytes", raw.len(), dtype.size));
            }
            raw.chunks_exact(dtype.size).map(|element| dtype.decode(element)).collect()
        };
        Some(decode())
    }

    /// `numpy.dtype(code, align, copy)` with its `BUILD` state `(version, byte_order, …)`.
    pub(super) fn dtype(&self, value: Value) -> Result<Dtype, String> {
        let Some((args, state)) = self.call_of(value, &[("numpy", "dtype")]) else {
            return Err(format!("the dtype is {}, not a numpy dtype", self.describe(value)));
        };
        let code = self.items(args).and_then(|a| a.first()).and_then(|&c| self.text(c));
        let Some(code) = code else {
            return Err(format!("the dtype's arguments are {}", self.describe(args)));
        };
        let shown = show(code);
        // The code may carry its own byte order ('<f8'); the state's order wins, as in numpy.
        let (mut order, body) = match code {
            [o @ (b'<' | b'>' | b'=' | b'|'), rest @ ..] => (*o, rest),
            rest => (b'=', rest),
        };
        let state_order = state.and_then(|s| self.tuple(s)).and_then(|s| s.get(1)).and_then(|&o| self.text(o));
        if let Some(&[o]) = state_order {
            order = o;
        }
        let dtype = match body {
            [kind @ (b'f' | b'i' | b'u'), size @ (b'1' | b'2' | b'4' | b'8')] => {
                Dtype { kind: *kind, size: usize::from(size - b'0'), big_endian: false }
            }
            _ => return Err(format!("numpy dtype {shown} is not a supported number type")),
        };
        // '=' (native) is taken as little-endian: numpy pickles native order as an explicit '<' or
        // '>', and every machine SoundSpaces ran on is little-endian.
        match order {
            b'<' | b'=' | b'|' => Ok(dtype),
            b'>' => Ok(Dtype { big_endian: true, ..dtype }),
            _ => Err(format!("numpy dtype {shown} has byte order '{}'", char::from(order))),
        }
    }

    /// `bytes`, or Python 3's protocol ≤ 2 spelling of bytes, `_codecs.encode(str, 'latin1')`,
    /// which is decoded only if it can be at most `max_len` bytes long.
    pub(super) fn bytes_like(&self, value: Value, max_len: usize) -> Result<Cow<'_, [u8]>, String> {
        if let Some(Obj::Bytes(bytes)) = self.get(value) {
            return Ok(Cow::Borrowed(bytes));
        }
        let not_bytes = || format!("the data is {}, not bytes", self.describe(value));
        let (args, _) = self.call_of(value, &[("_codecs", "encode")]).ok_or_else(not_bytes)?;
        let Some(&[text, encoding]) = self.items(args) else { return Err(not_bytes()) };
        let (Some(Obj::Str(text)), Some(encoding)) = (self.get(text), self.text(encoding)) else {
            return Err(not_bytes());
        };
        if !matches!(encoding, b"latin1" | b"latin-1" | b"iso-8859-1" | b"iso8859-1") {
            return Err(format!("the data is encoded as {}, not latin1", show(encoding)));
        }
        // A Latin-1 character takes at most 2 bytes of UTF-8.
        if text.len() > max_len.saturating_mul(2) {
            return Err(format!("the data is longer than {max_len} bytes"));
        }
        let latin1: Option<Vec<u8>> = text.chars().map(|c| u8::try_from(u32::from(c)).ok()).collect();
        latin1.map(Cow::Owned).ok_or_else(|| "the data has a character beyond latin1".into())
    }
}
