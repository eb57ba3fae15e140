//! The reader's and writer's tests: the VM alone, malformed and hostile pickles, numpy's and
//! networkx's constructions, and round trips through the writer.

use super::literals::{decode_long, python_string_literal, raw_unicode_escape};
use super::value::{Heap, Obj, Value};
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
    assert_eq!(decode_long(&[]).unwrap(), 0);
    assert_eq!(decode_long(&[0xff]).unwrap(), -1);
    assert_eq!(decode_long(&[0x00, 0x80]).unwrap(), -32768);
    assert_eq!(decode_long(&[0xff, 0x00]).unwrap(), 255);
    assert_eq!(decode_long(&[0, 0, 0, 0, 0, 0, 0, 0x80, 0xff]).unwrap(), i64::MIN);
    assert_eq!(decode_long(&[0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0x7f, 0x00]).unwrap(), i64::MAX);
    assert!(decode_long(&[0, 0, 0, 0, 0, 0, 0, 0x80, 0x00]).unwrap_err().contains("64 bits"));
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
    assert_eq!(python_string_literal(br#"'a\x41\101\n\'\q'"#).unwrap(), b"aAA\n'\\q");
    assert_eq!(python_string_literal(br#""\0""#).unwrap(), b"\0");
    assert!(python_string_literal(b"'abc").is_err());
    assert!(python_string_literal(br"'\x4'").is_err());
    assert_eq!(raw_unicode_escape(br"\\u0041").unwrap(), r"\\u0041");
    assert_eq!(raw_unicode_escape(br"\\\u0041").unwrap(), r"\\A");
    assert_eq!(raw_unicode_escape(b"a\\x\xe9").unwrap(), "a\\xé");
    assert!(raw_unicode_escape(br"\u00").is_err());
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
