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
//! Not supported (each is a clear error): integers beyond 64 bits, out-of-band buffers
//! (`NEXT_BUFFER`, `READONLY_BUFFER`), persistent ids and the extension registry (`EXT1`…), none
//! of which a networkx graph uses.

use crate::{Error, Result};
use std::borrow::Cow;
use std::collections::HashMap;
use std::path::Path;
use std::rc::Rc;

/// The format name in error messages.
const FORMAT: &str = "graph pickle";

/// The highest pickle protocol this reader knows (Python 3.8+ writes up to 5).
const HIGHEST_PROTOCOL: u8 = 5;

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

/// Pickle opcodes (CPython's `Lib/pickle.py` names).
mod op {
    pub const MARK: u8 = b'(';
    pub const STOP: u8 = b'.';
    pub const POP: u8 = b'0';
    pub const POP_MARK: u8 = b'1';
    pub const DUP: u8 = b'2';
    pub const FLOAT: u8 = b'F';
    pub const INT: u8 = b'I';
    pub const BININT: u8 = b'J';
    pub const BININT1: u8 = b'K';
    pub const LONG: u8 = b'L';
    pub const BININT2: u8 = b'M';
    pub const NONE: u8 = b'N';
    pub const PERSID: u8 = b'P';
    pub const BINPERSID: u8 = b'Q';
    pub const REDUCE: u8 = b'R';
    pub const STRING: u8 = b'S';
    pub const BINSTRING: u8 = b'T';
    pub const SHORT_BINSTRING: u8 = b'U';
    pub const UNICODE: u8 = b'V';
    pub const BINUNICODE: u8 = b'X';
    pub const APPEND: u8 = b'a';
    pub const BUILD: u8 = b'b';
    pub const GLOBAL: u8 = b'c';
    pub const DICT: u8 = b'd';
    pub const EMPTY_DICT: u8 = b'}';
    pub const APPENDS: u8 = b'e';
    pub const GET: u8 = b'g';
    pub const BINGET: u8 = b'h';
    pub const INST: u8 = b'i';
    pub const LONG_BINGET: u8 = b'j';
    pub const LIST: u8 = b'l';
    pub const EMPTY_LIST: u8 = b']';
    pub const OBJ: u8 = b'o';
    pub const PUT: u8 = b'p';
    pub const BINPUT: u8 = b'q';
    pub const LONG_BINPUT: u8 = b'r';
    pub const SETITEM: u8 = b's';
    pub const TUPLE: u8 = b't';
    pub const EMPTY_TUPLE: u8 = b')';
    pub const SETITEMS: u8 = b'u';
    pub const BINFLOAT: u8 = b'G';
    pub const PROTO: u8 = 0x80;
    pub const NEWOBJ: u8 = 0x81;
    pub const EXT1: u8 = 0x82;
    pub const EXT2: u8 = 0x83;
    pub const EXT4: u8 = 0x84;
    pub const TUPLE1: u8 = 0x85;
    pub const TUPLE2: u8 = 0x86;
    pub const TUPLE3: u8 = 0x87;
    pub const NEWTRUE: u8 = 0x88;
    pub const NEWFALSE: u8 = 0x89;
    pub const LONG1: u8 = 0x8a;
    pub const LONG4: u8 = 0x8b;
    pub const BINBYTES: u8 = b'B';
    pub const SHORT_BINBYTES: u8 = b'C';
    pub const SHORT_BINUNICODE: u8 = 0x8c;
    pub const BINUNICODE8: u8 = 0x8d;
    pub const BINBYTES8: u8 = 0x8e;
    pub const EMPTY_SET: u8 = 0x8f;
    pub const ADDITEMS: u8 = 0x90;
    pub const FROZENSET: u8 = 0x91;
    pub const NEWOBJ_EX: u8 = 0x92;
    pub const STACK_GLOBAL: u8 = 0x93;
    pub const MEMOIZE: u8 = 0x94;
    pub const FRAME: u8 = 0x95;
    pub const BYTEARRAY8: u8 = 0x96;
    pub const NEXT_BUFFER: u8 = 0x97;
    pub const READONLY_BUFFER: u8 = 0x98;

    /// The opcode's name, for error messages; `None` for a byte that is no opcode.
    pub fn name(code: u8) -> Option<&'static str> {
        Some(match code {
            MARK => "MARK",
            STOP => "STOP",
            POP => "POP",
            POP_MARK => "POP_MARK",
            DUP => "DUP",
            FLOAT => "FLOAT",
            INT => "INT",
            BININT => "BININT",
            BININT1 => "BININT1",
            LONG => "LONG",
            BININT2 => "BININT2",
            NONE => "NONE",
            PERSID => "PERSID",
            BINPERSID => "BINPERSID",
            REDUCE => "REDUCE",
            STRING => "STRING",
            BINSTRING => "BINSTRING",
            SHORT_BINSTRING => "SHORT_BINSTRING",
            UNICODE => "UNICODE",
            BINUNICODE => "BINUNICODE",
            APPEND => "APPEND",
            BUILD => "BUILD",
            GLOBAL => "GLOBAL",
            DICT => "DICT",
            EMPTY_DICT => "EMPTY_DICT",
            APPENDS => "APPENDS",
            GET => "GET",
            BINGET => "BINGET",
            INST => "INST",
            LONG_BINGET => "LONG_BINGET",
            LIST => "LIST",
            EMPTY_LIST => "EMPTY_LIST",
            OBJ => "OBJ",
            PUT => "PUT",
            BINPUT => "BINPUT",
            LONG_BINPUT => "LONG_BINPUT",
            SETITEM => "SETITEM",
            TUPLE => "TUPLE",
            EMPTY_TUPLE => "EMPTY_TUPLE",
            SETITEMS => "SETITEMS",
            BINFLOAT => "BINFLOAT",
            PROTO => "PROTO",
            NEWOBJ => "NEWOBJ",
            EXT1 => "EXT1",
            EXT2 => "EXT2",
            EXT4 => "EXT4",
            TUPLE1 => "TUPLE1",
            TUPLE2 => "TUPLE2",
            TUPLE3 => "TUPLE3",
            NEWTRUE => "NEWTRUE",
            NEWFALSE => "NEWFALSE",
            LONG1 => "LONG1",
            LONG4 => "LONG4",
            BINBYTES => "BINBYTES",
            SHORT_BINBYTES => "SHORT_BINBYTES",
            SHORT_BINUNICODE => "SHORT_BINUNICODE",
            BINUNICODE8 => "BINUNICODE8",
            BINBYTES8 => "BINBYTES8",
            EMPTY_SET => "EMPTY_SET",
            ADDITEMS => "ADDITEMS",
            FROZENSET => "FROZENSET",
            NEWOBJ_EX => "NEWOBJ_EX",
            STACK_GLOBAL => "STACK_GLOBAL",
            MEMOIZE => "MEMOIZE",
            FRAME => "FRAME",
            BYTEARRAY8 => "BYTEARRAY8",
            NEXT_BUFFER => "NEXT_BUFFER",
            READONLY_BUFFER => "READONLY_BUFFER",
            _ => return None,
        })
    }
}

// ---------------------------------------------------------------------------------------------
// Values

/// A value on the unpickler's stack. Containers live in the [`Heap`] and are referred to by index,
/// so a container reached twice (through the memo, as networkx's `_adj` shares each edge-data
/// dict between both directions) is one container, and a later mutation (`SETITEMS`, `BUILD`) is
/// seen through every reference. Indices also make reference cycles harmless: the heap is freed
/// at once, nothing is reference-counted.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Value {
    None,
    Bool(bool),
    Int(i64),
    Float(f64),
    Ref(usize),
}

/// What a [`Value::Ref`] points to.
#[derive(Debug)]
enum Obj {
    /// Shared, so `STACK_GLOBAL` on memoized strings copies nothing.
    Str(Rc<str>),
    /// `bytes`, `bytearray`, and Python 2 `str` (`STRING`, `BINSTRING`): raw bytes.
    Bytes(Vec<u8>),
    List(Vec<Value>),
    Tuple(Vec<Value>),
    /// Insertion-ordered pairs, as Python appended them; a repeated key is resolved by the reader
    /// of the dict (the last value wins, as in Python).
    Dict(Vec<(Value, Value)>),
    /// `set` or `frozenset`.
    Set(Vec<Value>),
    /// A class or function, by name; never imported.
    Global {
        module: Rc<str>,
        name: Rc<str>,
    },
    /// The result of calling `callable` with `args` (`REDUCE`, `NEWOBJ`, `INST`, `OBJ`), never
    /// actually called, with the state a `BUILD` gave it.
    Object {
        callable: Value,
        args: Value,
        state: Option<Value>,
    },
}

/// Every container the pickle built, indexed by [`Value::Ref`].
#[derive(Debug, Default)]
struct Heap {
    objs: Vec<Obj>,
}

impl Heap {
    fn alloc(&mut self, obj: Obj) -> Value {
        self.objs.push(obj);
        Value::Ref(self.objs.len() - 1)
    }

    fn get(&self, value: Value) -> Option<&Obj> {
        match value {
            Value::Ref(index) => self.objs.get(index),
            _ => None,
        }
    }

    fn get_mut(&mut self, value: Value) -> Option<&mut Obj> {
        match value {
            Value::Ref(index) => self.objs.get_mut(index),
            _ => None,
        }
    }

    /// The bytes of a `str` (UTF-8) or of a Python 2 `str`, which Python 3 decodes to the same
    /// text when it is ASCII, as every name this reader compares is. O(1): nothing is validated, so
    /// a long string shared through the memo costs nothing per use.
    fn text(&self, value: Value) -> Option<&[u8]> {
        match self.get(value)? {
            Obj::Str(s) => Some(s.as_bytes()),
            Obj::Bytes(b) => Some(b),
            _ => None,
        }
    }

    /// The items of a tuple or list.
    fn items(&self, value: Value) -> Option<&[Value]> {
        match self.get(value)? {
            Obj::Tuple(items) | Obj::List(items) => Some(items),
            _ => None,
        }
    }

    fn tuple(&self, value: Value) -> Option<&[Value]> {
        match self.get(value)? {
            Obj::Tuple(items) => Some(items),
            _ => None,
        }
    }

    fn dict(&self, value: Value) -> Option<&[(Value, Value)]> {
        match self.get(value)? {
            Obj::Dict(pairs) => Some(pairs),
            _ => None,
        }
    }

    fn global(&self, value: Value) -> Option<(&str, &str)> {
        match self.get(value)? {
            Obj::Global { module, name } => Some((&**module, &**name)),
            _ => None,
        }
    }

    /// The value of the string key `key` in `dict` (the last one, if repeated).
    fn lookup(&self, dict: &[(Value, Value)], key: &str) -> Option<Value> {
        dict.iter().rev().find(|(k, _)| self.text(*k) == Some(key.as_bytes())).map(|(_, v)| *v)
    }

    /// An object whose callable is one of the globals `(module, name)` in `callables`: its
    /// arguments and state.
    fn call_of(&self, value: Value, callables: &[(&str, &str)]) -> Option<(Value, Option<Value>)> {
        match self.get(value)? {
            Obj::Object { callable, args, state } => {
                let global = self.global(*callable)?;
                callables.contains(&global).then_some((*args, *state))
            }
            _ => None,
        }
    }

    /// A short description of a value for error messages ("a dict", "an object made by os.system").
    /// Not recursive, so it is cheap and bounded on any input.
    fn describe(&self, value: Value) -> String {
        let obj = match value {
            Value::None => return "None".into(),
            Value::Bool(_) => return "a bool".into(),
            Value::Int(i) => return format!("the int {i}"),
            Value::Float(f) => return format!("the float {f}"),
            Value::Ref(_) => match self.get(value) {
                Some(obj) => obj,
                None => return "an invalid reference".into(),
            },
        };
        match obj {
            Obj::Str(_) => "a str".into(),
            Obj::Bytes(_) => "bytes".into(),
            Obj::List(items) => format!("a list of {}", items.len()),
            Obj::Tuple(items) => format!("a tuple of {}", items.len()),
            Obj::Dict(_) => "a dict".into(),
            Obj::Set(_) => "a set".into(),
            Obj::Global { module, name } => format!("the global {}.{}", cut(module), cut(name)),
            Obj::Object { callable, .. } => match self.global(*callable) {
                Some((module, name)) => format!("an object made by {}.{}", cut(module), cut(name)),
                None => "an object made by a computed callable".into(),
            },
        }
    }
}

// ---------------------------------------------------------------------------------------------
// The virtual machine

/// The restricted unpickler: CPython's `pickle._Unpickler` with every import and call replaced by
/// an opaque [`Obj::Global`] / [`Obj::Object`].
struct Unpickler<'a> {
    data: &'a [u8],
    pos: usize,
    /// Offset and name of the opcode being run, for error messages.
    op_start: usize,
    op_name: &'static str,
    stack: Vec<Value>,
    /// Stack lengths at each open `MARK`. As in CPython, values below the top mark cannot be popped
    /// until it is closed.
    marks: Vec<usize>,
    /// Keyed by the pickle's index (a map, not a vector, so a huge `LONG_BINPUT` index costs
    /// nothing).
    memo: HashMap<u64, Value>,
    heap: Heap,
}

type VmResult<T> = std::result::Result<T, String>;

impl<'a> Unpickler<'a> {
    fn new(data: &'a [u8]) -> Self {
        Unpickler {
            data,
            pos: 0,
            op_start: 0,
            op_name: "",
            stack: Vec::new(),
            marks: Vec::new(),
            memo: HashMap::new(),
            heap: Heap::default(),
        }
    }

    fn error(&self, message: impl std::fmt::Display) -> String {
        format!("byte {}: {}: {message}", self.op_start, self.op_name)
    }

    fn truncated(&self) -> String {
        format!("truncated at byte {} in {} (opcode at byte {})", self.data.len(), self.op_name, self.op_start)
    }

    fn take(&mut self, len: usize) -> VmResult<&'a [u8]> {
        let data = self.data;
        if len > data.len() - self.pos {
            return Err(self.truncated());
        }
        let bytes = &data[self.pos..self.pos + len];
        self.pos += len;
        Ok(bytes)
    }

    fn array<const N: usize>(&mut self) -> VmResult<[u8; N]> {
        let bytes = self.take(N)?;
        let mut out = [0; N];
        out.copy_from_slice(bytes);
        Ok(out)
    }

    fn u8(&mut self) -> VmResult<u8> {
        Ok(self.array::<1>()?[0])
    }

    fn u32(&mut self) -> VmResult<u32> {
        Ok(u32::from_le_bytes(self.array()?))
    }

    fn i32(&mut self) -> VmResult<i32> {
        Ok(i32::from_le_bytes(self.array()?))
    }

    fn u64(&mut self) -> VmResult<u64> {
        Ok(u64::from_le_bytes(self.array()?))
    }

    /// Bytes of a length read from the pickle, refused before allocating if longer than the rest.
    fn counted(&mut self, len: u64) -> VmResult<&'a [u8]> {
        let len = usize::try_from(len).map_err(|_| self.truncated())?;
        self.take(len)
    }

    /// A signed 32-bit length (`BINSTRING`, `LONG4`); CPython refuses a negative one.
    fn signed_len(&mut self) -> VmResult<u64> {
        let len = self.i32()?;
        u64::try_from(len).map_err(|_| self.error(format!("negative length {len}")))
    }

    /// The text-protocol argument up to the next newline (not included).
    fn line(&mut self) -> VmResult<&'a [u8]> {
        let data = self.data;
        let rest = &data[self.pos..];
        let Some(end) = rest.iter().position(|&b| b == b'\n') else {
            return Err(self.truncated());
        };
        self.pos += end + 1;
        Ok(&rest[..end])
    }

    /// A decimal line (`INT`, `LONG`, `PUT`, `GET`), trimmed as Python's `int()` does.
    fn decimal_line(&mut self) -> VmResult<&'a str> {
        let line = self.line()?;
        std::str::from_utf8(line)
            .map(str::trim)
            .map_err(|_| self.error(format!("not a decimal number: {}", show(line))))
    }

    fn push(&mut self, value: Value) {
        self.stack.push(value);
    }

    fn alloc(&mut self, obj: Obj) {
        let value = self.heap.alloc(obj);
        self.push(value);
    }

    /// The stack length below which the current mark hides values.
    fn floor(&self) -> usize {
        self.marks.last().copied().unwrap_or(0)
    }

    fn pop(&mut self) -> VmResult<Value> {
        if self.stack.len() <= self.floor() {
            return Err(self.error("stack underflow"));
        }
        self.stack.pop().ok_or_else(|| self.error("stack underflow"))
    }

    fn top(&self) -> VmResult<Value> {
        if self.stack.len() <= self.floor() {
            return Err(self.error("stack underflow"));
        }
        self.stack.last().copied().ok_or_else(|| self.error("stack underflow"))
    }

    /// The values pushed since the last `MARK`, which is closed.
    fn pop_mark(&mut self) -> VmResult<Vec<Value>> {
        let Some(mark) = self.marks.pop() else {
            return Err(self.error("no MARK to close"));
        };
        // Every mark is at most the stack length when it is pushed, and pops never go below it.
        Ok(self.stack.split_off(mark.min(self.stack.len())))
    }

    fn pop_n<const N: usize>(&mut self) -> VmResult<[Value; N]> {
        let mut out = [Value::None; N];
        for slot in out.iter_mut().rev() {
            *slot = self.pop()?;
        }
        Ok(out)
    }

    fn pairs(&self, items: Vec<Value>) -> VmResult<Vec<(Value, Value)>> {
        if items.len() % 2 != 0 {
            return Err(self.error(format!("{} values since MARK, not key-value pairs", items.len())));
        }
        Ok(items.chunks_exact(2).map(|pair| (pair[0], pair[1])).collect())
    }

    fn extend_list(&mut self, items: Vec<Value>) -> VmResult<()> {
        let target = self.top()?;
        match self.heap.get_mut(target) {
            Some(Obj::List(list)) => {
                list.extend(items);
                Ok(())
            }
            _ => Err(self.error(format!("the target is {}, not a list", self.heap.describe(target)))),
        }
    }

    fn extend_dict(&mut self, pairs: Vec<(Value, Value)>) -> VmResult<()> {
        let target = self.top()?;
        match self.heap.get_mut(target) {
            Some(Obj::Dict(dict)) => {
                dict.extend(pairs);
                Ok(())
            }
            _ => Err(self.error(format!("the target is {}, not a dict", self.heap.describe(target)))),
        }
    }

    fn memo_put(&mut self, index: u64) -> VmResult<()> {
        let value = self.top()?;
        self.memo.insert(index, value);
        Ok(())
    }

    fn memo_get(&mut self, index: u64) -> VmResult<()> {
        let value = *self.memo.get(&index).ok_or_else(|| self.error(format!("memo entry {index} is not defined")))?;
        self.push(value);
        Ok(())
    }

    fn global(&mut self, module: &[u8], name: &[u8]) {
        let (module, name) = (utf8(module), utf8(name));
        self.alloc(Obj::Global { module, name });
    }

    /// Runs the pickle to its `STOP`: the heap and the top value.
    fn run(mut self) -> VmResult<(Heap, Value)> {
        loop {
            self.op_start = self.pos;
            self.op_name = "";
            let Some(&code) = self.data.get(self.pos) else {
                return Err(format!("truncated at byte {}: the pickle ends without a STOP opcode", self.data.len()));
            };
            self.pos += 1;
            let Some(name) = op::name(code) else {
                return Err(format!("byte {}: unknown opcode 0x{code:02x}", self.op_start));
            };
            self.op_name = name;
            if code == op::STOP {
                let top = self.pop()?;
                return Ok((self.heap, top));
            }
            self.step(code)?;
        }
    }

    /// Runs one opcode (after its code byte).
    fn step(&mut self, code: u8) -> VmResult<()> {
        match code {
            op::PROTO => {
                let version = self.u8()?;
                if version > HIGHEST_PROTOCOL {
                    return Err(self.error(format!("unsupported pickle protocol {version}")));
                }
            }
            op::FRAME => {
                // Frames only group opcodes for buffered reading; a frame must fit in the data.
                let len = self.u64()?;
                let remaining = self.data.len() - self.pos;
                if !usize::try_from(len).is_ok_and(|len| len <= remaining) {
                    return Err(self.truncated());
                }
            }
            op::MARK => self.marks.push(self.stack.len()),
            op::POP => {
                // CPython: POP on an empty (marked) stack discards the mark instead.
                if self.stack.len() > self.floor() {
                    self.pop()?;
                } else {
                    self.pop_mark()?;
                }
            }
            op::POP_MARK => {
                self.pop_mark()?;
            }
            op::DUP => {
                let value = self.top()?;
                self.push(value);
            }

            op::NONE => self.push(Value::None),
            op::NEWTRUE => self.push(Value::Bool(true)),
            op::NEWFALSE => self.push(Value::Bool(false)),
            op::INT => {
                let text = self.decimal_line()?;
                // Protocol 0 writes bools as INT "01" / "00".
                let value = match text {
                    "01" => Value::Bool(true),
                    "00" => Value::Bool(false),
                    _ => Value::Int(self.parse_int(text)?),
                };
                self.push(value);
            }
            op::BININT => {
                let value = self.i32()?;
                self.push(Value::Int(value.into()));
            }
            op::BININT1 => {
                let value = self.u8()?;
                self.push(Value::Int(value.into()));
            }
            op::BININT2 => {
                let value = u16::from_le_bytes(self.array()?);
                self.push(Value::Int(value.into()));
            }
            op::LONG => {
                let text = self.decimal_line()?;
                let text = text.strip_suffix('L').unwrap_or(text);
                let value = self.parse_int(text)?;
                self.push(Value::Int(value));
            }
            op::LONG1 => {
                let len = self.u8()?;
                let bytes = self.counted(len.into())?;
                let value = self.decode_long(bytes)?;
                self.push(Value::Int(value));
            }
            op::LONG4 => {
                let len = self.signed_len()?;
                let bytes = self.counted(len)?;
                let value = self.decode_long(bytes)?;
                self.push(Value::Int(value));
            }
            op::FLOAT => {
                let text = self.decimal_line()?;
                let value = text.parse::<f64>().map_err(|_| self.error(format!("not a float: {}", show(text))))?;
                self.push(Value::Float(value));
            }
            op::BINFLOAT => {
                let value = f64::from_be_bytes(self.array()?);
                self.push(Value::Float(value));
            }

            op::STRING => {
                let line = self.line()?;
                let bytes = self.python_string_literal(line)?;
                self.alloc(Obj::Bytes(bytes));
            }
            op::BINSTRING => {
                let len = self.signed_len()?;
                let bytes = self.counted(len)?.to_vec();
                self.alloc(Obj::Bytes(bytes));
            }
            op::SHORT_BINSTRING | op::SHORT_BINBYTES => {
                let len = self.u8()?;
                let bytes = self.counted(len.into())?.to_vec();
                self.alloc(Obj::Bytes(bytes));
            }
            op::BINBYTES => {
                let len = self.u32()?;
                let bytes = self.counted(len.into())?.to_vec();
                self.alloc(Obj::Bytes(bytes));
            }
            op::BINBYTES8 | op::BYTEARRAY8 => {
                let len = self.u64()?;
                let bytes = self.counted(len)?.to_vec();
                self.alloc(Obj::Bytes(bytes));
            }
            op::UNICODE => {
                let line = self.line()?;
                let text = self.raw_unicode_escape(line)?;
                self.alloc(Obj::Str(text.into()));
            }
            op::BINUNICODE => {
                let len = self.u32()?;
                let bytes = self.counted(len.into())?;
                self.alloc(Obj::Str(utf8(bytes)));
            }
            op::SHORT_BINUNICODE => {
                let len = self.u8()?;
                let bytes = self.counted(len.into())?;
                self.alloc(Obj::Str(utf8(bytes)));
            }
            op::BINUNICODE8 => {
                let len = self.u64()?;
                let bytes = self.counted(len)?;
                self.alloc(Obj::Str(utf8(bytes)));
            }

            op::EMPTY_LIST => self.alloc(Obj::List(Vec::new())),
            op::EMPTY_TUPLE => self.alloc(Obj::Tuple(Vec::new())),
            op::EMPTY_DICT => self.alloc(Obj::Dict(Vec::new())),
            op::EMPTY_SET => self.alloc(Obj::Set(Vec::new())),
            op::LIST => {
                let items = self.pop_mark()?;
                self.alloc(Obj::List(items));
            }
            op::TUPLE => {
                let items = self.pop_mark()?;
                self.alloc(Obj::Tuple(items));
            }
            op::TUPLE1 => {
                let items = self.pop_n::<1>()?;
                self.alloc(Obj::Tuple(items.to_vec()));
            }
            op::TUPLE2 => {
                let items = self.pop_n::<2>()?;
                self.alloc(Obj::Tuple(items.to_vec()));
            }
            op::TUPLE3 => {
                let items = self.pop_n::<3>()?;
                self.alloc(Obj::Tuple(items.to_vec()));
            }
            op::DICT => {
                let items = self.pop_mark()?;
                let pairs = self.pairs(items)?;
                self.alloc(Obj::Dict(pairs));
            }
            op::FROZENSET => {
                let items = self.pop_mark()?;
                self.alloc(Obj::Set(items));
            }
            op::APPEND => {
                let value = self.pop()?;
                self.extend_list(vec![value])?;
            }
            op::APPENDS => {
                let items = self.pop_mark()?;
                self.extend_list(items)?;
            }
            op::SETITEM => {
                let [key, value] = self.pop_n::<2>()?;
                self.extend_dict(vec![(key, value)])?;
            }
            op::SETITEMS => {
                let items = self.pop_mark()?;
                let pairs = self.pairs(items)?;
                self.extend_dict(pairs)?;
            }
            op::ADDITEMS => {
                let items = self.pop_mark()?;
                let target = self.top()?;
                match self.heap.get_mut(target) {
                    Some(Obj::Set(set)) => set.extend(items),
                    _ => return Err(self.error(format!("the target is {}, not a set", self.heap.describe(target)))),
                }
            }

            op::GLOBAL => {
                let module = self.line()?;
                let name = self.line()?;
                self.global(module, name);
            }
            op::STACK_GLOBAL => {
                let [module, name] = self.pop_n::<2>()?;
                let (Some(Obj::Str(module)), Some(Obj::Str(name))) = (self.heap.get(module), self.heap.get(name))
                else {
                    return Err(self.error("the module and name are not both str"));
                };
                let (module, name) = (Rc::clone(module), Rc::clone(name));
                self.alloc(Obj::Global { module, name });
            }
            op::REDUCE | op::NEWOBJ => {
                let [callable, args] = self.pop_n::<2>()?;
                self.alloc(Obj::Object { callable, args, state: None });
            }
            op::NEWOBJ_EX => {
                // The keyword arguments only matter to a real constructor.
                let [callable, args, _kwargs] = self.pop_n::<3>()?;
                self.alloc(Obj::Object { callable, args, state: None });
            }
            op::INST => {
                let module = self.line()?;
                let name = self.line()?;
                let args = self.pop_mark()?;
                self.global(module, name);
                let callable = self.pop()?;
                let args = self.heap.alloc(Obj::Tuple(args));
                self.alloc(Obj::Object { callable, args, state: None });
            }
            op::OBJ => {
                let mut items = self.pop_mark()?;
                if items.is_empty() {
                    return Err(self.error("no class after MARK"));
                }
                let callable = items.remove(0);
                let args = self.heap.alloc(Obj::Tuple(items));
                self.alloc(Obj::Object { callable, args, state: None });
            }
            op::BUILD => {
                let new_state = self.pop()?;
                let target = self.top()?;
                match self.heap.get_mut(target) {
                    Some(Obj::Object { state, .. }) => *state = Some(new_state),
                    _ => return Err(self.error(format!("the target is {}, not an object", self.heap.describe(target)))),
                }
            }

            op::PUT => {
                let text = self.decimal_line()?;
                let index = text.parse::<u64>().map_err(|_| self.error(format!("bad memo index {}", show(text))))?;
                self.memo_put(index)?;
            }
            op::BINPUT => {
                let index = self.u8()?;
                self.memo_put(index.into())?;
            }
            op::LONG_BINPUT => {
                let index = self.u32()?;
                self.memo_put(index.into())?;
            }
            op::MEMOIZE => {
                let index = self.memo.len() as u64;
                self.memo_put(index)?;
            }
            op::GET => {
                let text = self.decimal_line()?;
                let index = text.parse::<u64>().map_err(|_| self.error(format!("bad memo index {}", show(text))))?;
                self.memo_get(index)?;
            }
            op::BINGET => {
                let index = self.u8()?;
                self.memo_get(index.into())?;
            }
            op::LONG_BINGET => {
                let index = self.u32()?;
                self.memo_get(index.into())?;
            }

            op::PERSID | op::BINPERSID => return Err(self.error("persistent ids are not supported")),
            op::EXT1 | op::EXT2 | op::EXT4 => return Err(self.error("the extension registry is not supported")),
            op::NEXT_BUFFER | op::READONLY_BUFFER => {
                return Err(self.error("out-of-band buffers are not supported"));
            }
            _ => return Err(format!("byte {}: unknown opcode 0x{code:02x}", self.op_start)),
        }
        Ok(())
    }

    fn parse_int(&self, text: &str) -> VmResult<i64> {
        text.parse::<i64>().map_err(|e| match e.kind() {
            std::num::IntErrorKind::PosOverflow | std::num::IntErrorKind::NegOverflow => {
                self.error(format!("integer {} does not fit in 64 bits", show(text)))
            }
            _ => self.error(format!("not an integer: {}", show(text))),
        })
    }

    /// A little-endian two's-complement integer (`LONG1`, `LONG4`), which must fit in 64 bits.
    fn decode_long(&self, bytes: &[u8]) -> VmResult<i64> {
        let Some(&last) = bytes.last() else { return Ok(0) };
        let fill = if last & 0x80 != 0 { 0xff } else { 0 };
        let mut le = [fill; 8];
        let (low, high) = bytes.split_at(bytes.len().min(8));
        le[..low.len()].copy_from_slice(low);
        let value = i64::from_le_bytes(le);
        // The bytes above the 8th must be the sign extension of the 64-bit value.
        let sign = if value < 0 { 0xff } else { 0 };
        if high.iter().any(|&b| b != sign) {
            return Err(self.error(format!("a {}-byte integer does not fit in 64 bits", bytes.len())));
        }
        Ok(value)
    }

    /// A protocol-0 `STRING` argument: a Python `repr` of bytes, quoted, with backslash escapes.
    fn python_string_literal(&self, line: &[u8]) -> VmResult<Vec<u8>> {
        let body = match line {
            [q, body @ .., last] if (*q == b'\'' || *q == b'"') && last == q => body,
            _ => return Err(self.error(format!("not a quoted string: {}", show(line)))),
        };
        let mut out = Vec::with_capacity(body.len());
        let mut i = 0;
        while let Some(&b) = body.get(i) {
            i += 1;
            if b != b'\\' {
                out.push(b);
                continue;
            }
            let Some(&e) = body.get(i) else {
                return Err(self.error("string ends in a lone backslash"));
            };
            i += 1;
            match e {
                b'\n' => {}
                b'\\' | b'\'' | b'"' => out.push(e),
                b'a' => out.push(7),
                b'b' => out.push(8),
                b'f' => out.push(12),
                b'n' => out.push(b'\n'),
                b'r' => out.push(b'\r'),
                b't' => out.push(b'\t'),
                b'v' => out.push(11),
                b'x' => {
                    let value = body.get(i..i + 2).and_then(hex_value);
                    let Some(value) = value else {
                        return Err(self.error("invalid \\x escape in a string"));
                    };
                    // Two hex digits are at most 0xff.
                    out.push(value as u8);
                    i += 2;
                }
                b'0'..=b'7' => {
                    // Up to three octal digits; Python keeps the low 8 bits.
                    let mut value = u32::from(e - b'0');
                    for _ in 0..2 {
                        match body.get(i) {
                            Some(&d @ b'0'..=b'7') => {
                                value = value * 8 + u32::from(d - b'0');
                                i += 1;
                            }
                            _ => break,
                        }
                    }
                    out.push((value & 0xff) as u8);
                }
                // An unknown escape stays as written, as in Python.
                _ => out.extend_from_slice(&[b'\\', e]),
            }
        }
        Ok(out)
    }

    /// A protocol-0 `UNICODE` argument, in Python's `raw-unicode-escape`: bytes are Latin-1 code
    /// points, except `\uXXXX` and `\UXXXXXXXX` after an odd number of backslashes.
    fn raw_unicode_escape(&self, line: &[u8]) -> VmResult<String> {
        let mut out = String::with_capacity(line.len());
        let mut i = 0;
        while let Some(&b) = line.get(i) {
            if b != b'\\' {
                out.push(char::from(b));
                i += 1;
                continue;
            }
            let run = line[i..].iter().take_while(|&&c| c == b'\\').count();
            i += run;
            let digits = match line.get(i) {
                Some(b'u') if run % 2 == 1 => 4,
                Some(b'U') if run % 2 == 1 => 8,
                _ => {
                    out.extend(std::iter::repeat_n('\\', run));
                    continue;
                }
            };
            out.extend(std::iter::repeat_n('\\', run - 1));
            let value = line.get(i + 1..i + 1 + digits).and_then(hex_value);
            let Some(value) = value else {
                return Err(self.error("truncated \\uXXXX escape in a string"));
            };
            // A lone surrogate (which Python allows in a str) becomes U+FFFD.
            out.push(char::from_u32(value).unwrap_or(char::REPLACEMENT_CHARACTER));
            i += 1 + digits;
        }
        Ok(out)
    }
}

/// The value of ASCII hex digits (at most 8 of them).
fn hex_value(digits: &[u8]) -> Option<u32> {
    let text = std::str::from_utf8(digits).ok()?;
    if text.is_empty() || !text.bytes().all(|b| b.is_ascii_hexdigit()) {
        return None;
    }
    u32::from_str_radix(text, 16).ok()
}

/// Pickled UTF-8; invalid sequences (CPython writes lone surrogates with `surrogatepass`) become
/// U+FFFD rather than an error, as no name this reader looks for contains one.
fn utf8(bytes: &[u8]) -> Rc<str> {
    String::from_utf8_lossy(bytes).into()
}

/// A name from the pickle for an error message, cut short.
fn cut(text: &str) -> Cow<'_, str> {
    const MAX: usize = 60;
    match text.char_indices().nth(MAX) {
        Some((end, _)) => format!("{}…", &text[..end]).into(),
        None => text.into(),
    }
}

/// Bytes of the pickle for an error message, escaped and cut short.
fn show(bytes: impl AsRef<[u8]>) -> String {
    const MAX: usize = 40;
    let bytes = bytes.as_ref();
    let mut text: String =
        bytes.iter().take(MAX).flat_map(|&b| std::ascii::escape_default(b)).map(char::from).collect();
    if bytes.len() > MAX {
        text.push('…');
    }
    format!("'{text}'")
}

// ---------------------------------------------------------------------------------------------
// Recognising networkx and numpy values

/// The modules numpy's pickled multiarray functions come from (numpy 2 renamed `core` to `_core`).
const MULTIARRAY: [&str; 2] = ["numpy.core.multiarray", "numpy._core.multiarray"];
const NUMERIC: [&str; 2] = ["numpy.core.numeric", "numpy._core.numeric"];

/// A number decoded from numpy bytes.
#[derive(Debug, Clone, Copy)]
enum Number {
    Int(i64),
    Float(f64),
}

impl Number {
    fn as_f64(self) -> f64 {
        match self {
            Number::Int(i) => i as f64,
            Number::Float(f) => f,
        }
    }
}

/// A numpy dtype of numbers: kind `f`, `i` or `u`, element size in bytes, byte order.
#[derive(Debug, Clone, Copy)]
struct Dtype {
    kind: u8,
    size: usize,
    big_endian: bool,
}

impl Dtype {
    /// Decodes one element; `bytes` has exactly `self.size` bytes.
    fn decode(self, bytes: &[u8]) -> Result<Number, String> {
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
    fn graph(&self, top: Value) -> Result<PickledGraph, String> {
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
    fn node_point(&self, attrs: Value) -> Result<Option<[f64; 3]>, String> {
        let Some(attrs) = self.dict(attrs) else {
            return Err(format!("the attributes are {}, not a dict", self.describe(attrs)));
        };
        match self.lookup(attrs, "point") {
            Some(point) => self.point(point).map(Some).map_err(|e| format!("'point' {e}")),
            None => Ok(None),
        }
    }

    /// A node id: a Python int, or a numpy integer scalar.
    fn node_id(&self, value: Value) -> Result<i64, String> {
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
    fn point(&self, value: Value) -> Result<[f64; 3], String> {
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
    fn number(&self, value: Value) -> Result<f64, String> {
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
    fn numpy_scalar(&self, value: Value) -> Option<Result<Number, String>> {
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
    fn numpy_array(&self, value: Value, max_elements: usize) -> Option<Result<Vec<Number>, String>> {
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
    fn dtype(&self, value: Value) -> Result<Dtype, String> {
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
    fn bytes_like(&self, value: Value, max_len: usize) -> Result<Cow<'_, [u8]>, String> {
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

// ---------------------------------------------------------------------------------------------
// The writer

/// Appends protocol-2 opcodes.
struct Writer {
    out: Vec<u8>,
    /// The next memo index; once the 32-bit indices run out, nothing more is memoized (shared).
    next_memo: u32,
}

impl Writer {
    fn int(&mut self, value: i64) {
        if let Ok(small) = u8::try_from(value) {
            self.out.extend_from_slice(&[op::BININT1, small]);
        } else if let Ok(medium) = u16::try_from(value) {
            self.out.push(op::BININT2);
            self.out.extend_from_slice(&medium.to_le_bytes());
        } else if let Ok(large) = i32::try_from(value) {
            self.out.push(op::BININT);
            self.out.extend_from_slice(&large.to_le_bytes());
        } else {
            self.out.extend_from_slice(&[op::LONG1, 8]);
            self.out.extend_from_slice(&value.to_le_bytes());
        }
    }

    fn str(&mut self, text: &str) {
        self.out.push(op::BINUNICODE);
        // The strings written here are short constants.
        self.out.extend_from_slice(&(text.len() as u32).to_le_bytes());
        self.out.extend_from_slice(text.as_bytes());
    }

    /// Memoizes the top of the stack: its index, or `None` when the indices ran out.
    fn put(&mut self) -> Option<u32> {
        let index = self.next_memo;
        self.next_memo = index.checked_add(1)?;
        if let Ok(short) = u8::try_from(index) {
            self.out.extend_from_slice(&[op::BINPUT, short]);
        } else {
            self.out.push(op::LONG_BINPUT);
            self.out.extend_from_slice(&index.to_le_bytes());
        }
        Some(index)
    }

    fn get(&mut self, index: u32) {
        if let Ok(short) = u8::try_from(index) {
            self.out.extend_from_slice(&[op::BINGET, short]);
        } else {
            self.out.push(op::LONG_BINGET);
            self.out.extend_from_slice(&index.to_le_bytes());
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(bytes: &[u8]) -> Result<PickledGraph> {
        parse_graph(bytes, Path::new("test.pkl"))
    }

    fn message(bytes: &[u8]) -> String {
        match parse(bytes) {
            Ok(graph) => panic!("expected an error, got {graph:?}"),
            Err(e) => e.to_string(),
        }
    }

    /// Runs the VM alone.
    fn value(bytes: &[u8]) -> (Heap, Value) {
        Unpickler::new(bytes).run().expect("a valid pickle")
    }

    #[test]
    fn long_integers_decode_with_sign_and_refuse_more_than_64_bits() {
        let u = Unpickler::new(b"");
        assert_eq!(u.decode_long(&[]).unwrap(), 0);
        assert_eq!(u.decode_long(&[0xff]).unwrap(), -1);
        assert_eq!(u.decode_long(&[0x00, 0x80]).unwrap(), -32768);
        assert_eq!(u.decode_long(&[0xff, 0x00]).unwrap(), 255);
        assert_eq!(u.decode_long(&[0, 0, 0, 0, 0, 0, 0, 0x80, 0xff]).unwrap(), i64::MIN);
        assert_eq!(u.decode_long(&[0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0x7f, 0x00]).unwrap(), i64::MAX);
        assert!(u.decode_long(&[0, 0, 0, 0, 0, 0, 0, 0x80, 0x00]).unwrap_err().contains("64 bits"));
    }

    #[test]
    fn text_opcodes_decode_as_python_does() {
        // pickle.dumps([True, 12, -7, 2.5, b'a\x00\xff\'"', 'a\\b\n€😀', 2**62], 0)
        let bytes = b"(lp0\nI01\naI12\naI-7\naF2.5\nac_codecs\nencode\np1\n(Va\\u0000\xff'\"\np2\nVlatin1\np3\ntp4\nRp5\naVa\\u005cb\\u000a\\u20ac\\U0001f600\np6\naL4611686018427387904L\na.";
        let (heap, top) = value(bytes);
        let items = heap.items(top).unwrap();
        assert_eq!(items[..4], [Value::Bool(true), Value::Int(12), Value::Int(-7), Value::Float(2.5)]);
        assert_eq!(heap.bytes_like(items[4], 5).unwrap().as_ref(), b"a\x00\xff'\"");
        assert!(heap.bytes_like(items[4], 2).unwrap_err().contains("longer than 2 bytes"));
        assert_eq!(heap.text(items[5]), Some("a\\b\n€😀".as_bytes()));
        assert_eq!(items[6], Value::Int(1 << 62));
    }

    #[test]
    fn string_literals_and_raw_unicode_escapes_follow_python() {
        let u = Unpickler::new(b"");
        assert_eq!(u.python_string_literal(br#"'a\x41\101\n\'\q'"#).unwrap(), b"aAA\n'\\q");
        assert_eq!(u.python_string_literal(br#""\0""#).unwrap(), b"\0");
        assert!(u.python_string_literal(b"'abc").is_err());
        assert!(u.python_string_literal(br"'\x4'").is_err());
        assert_eq!(u.raw_unicode_escape(br"\\u0041").unwrap(), r"\\u0041");
        assert_eq!(u.raw_unicode_escape(br"\\\u0041").unwrap(), r"\\A");
        assert_eq!(u.raw_unicode_escape(b"a\\x\xe9").unwrap(), "a\\xé");
        assert!(u.raw_unicode_escape(br"\u00").is_err());
    }

    #[test]
    fn a_mutation_through_the_memo_is_seen_by_every_reference() {
        // d = {}; pickle.dumps([d, d], 2) with d filled after both references: ]q\x00(}q\x01h\x01e
        // then BINGET 1, SETITEM 'k' 1.
        let bytes = b"\x80\x02]q\x00(}q\x01h\x01eh\x01X\x01\x00\x00\x00kK\x01s0.";
        let (heap, top) = value(bytes);
        let items = heap.items(top).unwrap();
        assert_eq!(items[0], items[1]);
        let dict = heap.dict(items[1]).unwrap();
        assert_eq!(heap.lookup(dict, "k"), Some(Value::Int(1)));
    }

    #[test]
    fn marks_hide_the_values_below_them() {
        assert!(message(b"K\x01(.").contains("byte 3: STOP: stack underflow"));
        assert!(message(b"K\x01(a.").contains("byte 3: APPEND: stack underflow"));
        assert!(message(b"K\x01e.").contains("byte 2: APPENDS: no MARK to close"));
        // POP with nothing above the mark pops the mark, as in CPython.
        let (_, top) = value(b"K\x01(0.");
        assert_eq!(top, Value::Int(1));
    }

    #[test]
    fn lengths_beyond_the_data_are_refused_before_allocating() {
        let mut bytes = vec![op::BINBYTES8];
        bytes.extend_from_slice(&u64::MAX.to_le_bytes());
        assert!(message(&bytes).contains("truncated at byte 9 in BINBYTES8"));
        let mut bytes = vec![op::LONG4];
        bytes.extend_from_slice(&(-1i32).to_le_bytes());
        assert!(message(&bytes).contains("negative length -1"));
        let mut bytes = vec![op::FRAME];
        bytes.extend_from_slice(&100u64.to_le_bytes());
        assert!(message(&bytes).contains("truncated at byte 9 in FRAME"));
    }

    #[test]
    fn unsupported_opcodes_are_named() {
        assert!(message(b"\x80\x06").contains("unsupported pickle protocol 6"));
        assert!(message(b"\x80\x05\x97.").contains("byte 2: NEXT_BUFFER: out-of-band buffers"));
        assert!(message(b"\x82\x01.").contains("extension registry"));
        assert!(message(b"\x80\x02\xff").contains("byte 2: unknown opcode 0xff"));
        assert!(message(b"L123456789012345678901234567890L\n.").contains("does not fit in 64 bits"));
    }

    #[test]
    fn a_numpy_big_endian_float_and_an_int_node_id_decode() {
        let heap_for = |code: &str, order: &str, raw: &[u8]| {
            let mut heap = Heap::default();
            let dtype_global = heap.alloc(Obj::Global { module: "numpy".into(), name: "dtype".into() });
            let code = heap.alloc(Obj::Str(code.into()));
            let dtype_args = heap.alloc(Obj::Tuple(vec![code, Value::Bool(false), Value::Bool(true)]));
            let order = heap.alloc(Obj::Str(order.into()));
            let dtype_state = heap.alloc(Obj::Tuple(vec![Value::Int(3), order]));
            let dtype = heap.alloc(Obj::Object { callable: dtype_global, args: dtype_args, state: Some(dtype_state) });
            let scalar = heap.alloc(Obj::Global { module: "numpy.core.multiarray".into(), name: "scalar".into() });
            let raw = heap.alloc(Obj::Bytes(raw.to_vec()));
            let args = heap.alloc(Obj::Tuple(vec![dtype, raw]));
            let value = heap.alloc(Obj::Object { callable: scalar, args, state: None });
            (heap, value)
        };
        let (heap, value) = heap_for("f8", ">", &1.5f64.to_be_bytes());
        assert_eq!(heap.number(value).unwrap(), 1.5);
        let (heap, value) = heap_for("i8", "<", &(-42i64).to_le_bytes());
        assert_eq!(heap.node_id(value).unwrap(), -42);
        let (heap, value) = heap_for("f4", "<", &0.25f32.to_le_bytes());
        assert_eq!(heap.number(value).unwrap(), 0.25);
        let (heap, value) = heap_for("U3", "<", b"abc");
        assert!(heap.number(value).unwrap_err().contains("'U3' is not a supported number type"));
        let (heap, value) = heap_for("f8", "<", b"abc");
        assert!(heap.number(value).unwrap_err().contains("3 bytes for a 8-byte dtype"));
    }

    /// `BINUNICODE text`.
    fn unicode(text: &str) -> Vec<u8> {
        let mut out = vec![op::BINUNICODE];
        out.extend_from_slice(&(text.len() as u32).to_le_bytes());
        out.extend_from_slice(text.as_bytes());
        out
    }

    /// A protocol-2 Graph pickle whose state dict is `{'_node': <node_dict>, '_adj': <adj_dict>}`,
    /// each given as the opcodes that push it.
    fn graph_pickle(node_dict: &[u8], adj_dict: &[u8]) -> Vec<u8> {
        let mut out = b"\x80\x02cnetworkx.classes.graph\nGraph\n)\x81}(".to_vec();
        out.extend(unicode("_node"));
        out.extend_from_slice(node_dict);
        out.extend(unicode("_adj"));
        out.extend_from_slice(adj_dict);
        out.extend_from_slice(b"ub.");
        out
    }

    #[test]
    fn a_python_2_networkx_1_pickle_parses() {
        // As Python 2 pickles a networkx 1.x graph (protocol 2): `str` is SHORT_BINSTRING, the state
        // has `node`, `adj` and `edge`, numpy lives in `numpy.core` and dtype's flags are ints.
        // Python 3 loads it with `pickle.loads(b, encoding='latin1')`.
        let bytes = b"\x80\x02cnetworkx.classes.graph\nGraph\nq\x00)\x81q\x01}q\x02(U\x05graph}U\x04node}q\x03(K\x00}(U\x05pointcnumpy.core.multiarray\nscalar\nq\x07cnumpy\ndtype\nq\x08U\x02f8K\x00K\x01\x87Rq\t(K\x03U\x01<NNNJ\xff\xff\xff\xffJ\xff\xff\xff\xffK\x00tbU\x08\x00\x00\x00\x00\x00\x00\xf8?\x86Rh\x07h\tU\x08\x00\x00\x00\x00\x00\x00\x00\xc0\x86Rh\x07h\tU\x08\x00\x00\x00\x00\x00\x00\xc0?\x86R\x87uK\x01}uU\x03adj}q\x14(K\x00}q\x15K\x01}q\x16sK\x01}q\x17K\x00h\x16suU\x04edgeh\x14ub.";
        let graph = parse(bytes).unwrap();
        assert_eq!(
            graph,
            PickledGraph { nodes: vec![0, 1], points: vec![Some([1.5, -2.0, 0.125]), None], edges: vec![(0, 1)] }
        );
    }

    #[test]
    fn nodes_may_not_share_a_neighbour_dict() {
        // _adj = {0: d, 1: d} with d = {1: {}}: one dict through the memo.
        let bytes = graph_pickle(b"}(K\x00}K\x01}u", b"}(K\x00}q\x00K\x01}sK\x01h\x00u");
        assert!(message(&bytes).contains("nodes 0 and 1 share one neighbour dict in '_adj'"));
    }

    #[test]
    fn containers_shared_by_many_nodes_are_parsed_once() {
        // 50 000 nodes share one attribute dict of 50 000 keys (none of them 'point'): a reader
        // that scanned it per node would do 2.5e9 comparisons.
        const N: u32 = 50_000;
        let mut nodes = b"}(".to_vec();
        nodes.extend_from_slice(b"K\x00}q\x00(");
        for key in 0..N {
            nodes.push(op::BININT);
            nodes.extend_from_slice(&key.to_le_bytes());
            nodes.push(op::NONE);
        }
        nodes.push(op::SETITEMS);
        for id in 1..N {
            nodes.push(op::BININT);
            nodes.extend_from_slice(&id.to_le_bytes());
            nodes.extend_from_slice(b"h\x00");
        }
        nodes.push(op::SETITEMS);
        let start = std::time::Instant::now();
        let graph = parse(&graph_pickle(&nodes, b"}")).unwrap();
        assert_eq!(graph.nodes.len(), N as usize);
        assert!(graph.points.iter().all(Option::is_none));
        assert!(start.elapsed().as_secs() < 10, "took {:?}", start.elapsed());
    }

    #[test]
    fn the_writer_shares_each_edge_dict_and_adds_missing_endpoints() {
        let graph = PickledGraph {
            nodes: vec![3, 1, 3],
            points: vec![None, Some([0.5, 1.0, -2.0])],
            edges: vec![(1, 3), (3, 1), (1, 1000)],
        };
        let parsed = parse(&encode_graph(&graph)).unwrap();
        assert_eq!(parsed.nodes, [3, 1, 1000]);
        assert_eq!(parsed.points, [None, Some([0.5, 1.0, -2.0]), None]);
        assert_eq!(parsed.edges, [(1, 3), (1, 1000)]);
        let bytes = encode_graph(&graph);
        let (heap, top) = value(&bytes);
        let Some(Obj::Object { state: Some(state), .. }) = heap.get(top) else { panic!("not an object") };
        let adj = heap.dict(heap.lookup(heap.dict(*state).unwrap(), "_adj").unwrap()).unwrap();
        let (_, of_3) = adj[0];
        let (_, of_1) = adj[1];
        assert_eq!(heap.dict(of_3).unwrap()[0].1, heap.dict(of_1).unwrap()[0].1);
    }

    #[test]
    fn the_writer_uses_long_memo_indices_past_255_and_wide_ints() {
        let nodes: Vec<i64> = (0..400).map(|i| i * 1_000_000_007).collect();
        let edges: Vec<(i64, i64)> = nodes.windows(2).map(|w| (w[0], w[1])).collect();
        let graph = PickledGraph { points: vec![Some([1.0, 2.0, 3.0]); nodes.len()], nodes, edges };
        assert_eq!(parse(&encode_graph(&graph)).unwrap(), graph);
    }
}
