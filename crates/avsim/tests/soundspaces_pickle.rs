//! The restricted pickle reader and writer of SoundSpaces' `graph.pkl` (networkx graphs): the
//! fixtures in `tests/data/soundspaces/` (written by `make_pickles.py` there, with numpy and
//! networkx) parse to exactly the graph the script built, our pickles round-trip and load in
//! Python as a working `networkx.Graph`, and malformed or hostile pickles fail with a message
//! that names what is wrong, without panicking or running anything.

use avsim::soundspaces::pickle::{encode_graph, parse_graph, read_graph, write_graph, PickledGraph};
use std::path::{Path, PathBuf};
use std::process::Command;

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/soundspaces").join(name)
}

fn read_fixture(name: &str) -> PickledGraph {
    read_graph(&fixture(name)).unwrap_or_else(|e| panic!("{name}: {e}"))
}

fn error_of(bytes: &[u8]) -> String {
    match parse_graph(bytes, Path::new("graph.pkl")) {
        Ok(graph) => panic!("expected an error, parsed {graph:?}"),
        Err(e) => e.to_string(),
    }
}

/// The 5-node graph of `make_pickles.py` (`POINTS`, `EDGES`).
fn five_node_graph() -> PickledGraph {
    PickledGraph {
        nodes: vec![0, 1, 2, 3, 4],
        points: vec![
            Some([0.0, 0.0, 0.0]),
            Some([1.0, 0.0, 0.0]),
            Some([1.0, 0.0, -1.0]),
            Some([0.1, 1.5, -2.25]),
            Some([-3.5, 0.25, 1e-3]),
        ],
        edges: vec![(0, 1), (0, 4), (1, 2), (1, 3), (2, 3), (3, 4)],
    }
}

#[test]
fn numpy_float64_points_parse_in_every_protocol() {
    for protocol in 0..=5 {
        let graph = read_fixture(&format!("graph_numpy_p{protocol}.pkl"));
        assert_eq!(graph, five_node_graph(), "protocol {protocol}");
    }
}

#[test]
fn plain_float_and_numpy_array_points_parse() {
    for name in ["graph_floats.pkl", "graph_arrays_p2.pkl", "graph_arrays_p5.pkl"] {
        assert_eq!(read_fixture(name), five_node_graph(), "{name}");
    }
}

#[test]
fn shared_edge_data_cached_views_and_wide_ids_parse() {
    let graph = read_fixture("graph_shared.pkl");
    let wide = 1i64 << 40;
    assert_eq!(graph.nodes, [70000, -3, wide, 5]);
    assert_eq!(graph.points, [Some([0.5, -1.25, 2.0]), Some([1.0, 2.0, 3.0]), None, Some([9.75, 0.0, -0.0])]);
    // The self-loop (5, 5) is dropped.
    assert_eq!(graph.edges, [(-3, 5), (-3, 70000), (70000, wide)]);
}

#[test]
fn a_graph_pickled_without_networkx_parses() {
    let graph = read_fixture("graph_plain_pickle.pkl");
    assert_eq!(graph.nodes, [10, 11, 12]);
    assert_eq!(graph.points, [Some([1.5, -2.0, 3.0]), Some([0.0, 0.5, 0.25]), None]);
    assert_eq!(graph.edges, [(10, 11), (10, 12)]);
}

#[test]
fn encoded_graphs_parse_back_unchanged() {
    let sparse = PickledGraph {
        nodes: vec![7, -1, 300, 1 << 33, 65536],
        points: vec![Some([0.1, -0.2, 1e300]), None, Some([f64::MIN_POSITIVE, -0.0, 5.0]), Some([1.0, 2.0, 3.0]), None],
        edges: vec![(-1, 7), (-1, 1 << 33), (7, 300), (300, 65536)],
    };
    for graph in [five_node_graph(), sparse, PickledGraph::default()] {
        let parsed = parse_graph(&encode_graph(&graph), Path::new("ours.pkl")).expect("our own pickle parses");
        assert_eq!(parsed, graph);
    }
}

#[test]
fn write_graph_then_read_graph_round_trips_through_a_file() {
    let dir = tempfile::tempdir().expect("a temporary directory");
    let path = dir.path().join("graph.pkl");
    write_graph(&five_node_graph(), &path).expect("written");
    assert_eq!(read_graph(&path).expect("read back"), five_node_graph());
    let missing = dir.path().join("absent.pkl");
    let error = read_graph(&missing).expect_err("no such file").to_string();
    assert!(error.contains("absent.pkl"), "{error}");
}

/// A Python with networkx to check that Python reads our pickles: `AVSIM_PYTHON`, else `python3`.
fn python_with_networkx() -> Option<String> {
    let python = std::env::var("AVSIM_PYTHON").unwrap_or_else(|_| "python3".to_string());
    match Command::new(&python).args(["-c", "import networkx"]).output() {
        Ok(out) if out.status.success() => Some(python),
        Ok(out) => {
            eprintln!("skipped: {python} has no networkx: {}", String::from_utf8_lossy(&out.stderr).trim());
            None
        }
        Err(e) => {
            eprintln!("skipped: cannot run {python} ({e}); set AVSIM_PYTHON to a Python with networkx");
            None
        }
    }
}

#[test]
fn python_loads_our_pickle_as_a_working_networkx_graph() {
    let Some(python) = python_with_networkx() else { return };
    let dir = tempfile::tempdir().expect("a temporary directory");
    let path = dir.path().join("graph.pkl");
    let mut graph = five_node_graph();
    graph.nodes.push(1 << 40);
    graph.points.push(None);
    graph.edges.push((4, 1 << 40));
    write_graph(&graph, &path).expect("written");
    // Prints the nodes, points (repr round-trips floats exactly), sorted edges, and uses the graph
    // as SoundSpaces does: a shortest path, and an edge attribute set through one direction seen
    // through the other (networkx shares the edge-data dict).
    let script = r#"
import pickle, sys, networkx as nx
g = pickle.load(open(sys.argv[1], "rb"))
assert type(g) is nx.Graph, type(g)
print(list(g.nodes))
print([repr(tuple(g.nodes[n]["point"])) if "point" in g.nodes[n] else None for n in g.nodes])
print(sorted(tuple(sorted(e)) for e in g.edges))
print(nx.shortest_path_length(g, 0, 1 << 40))
g[0][1]["w"] = 1
print(g[1][0]["w"], g.number_of_edges())
"#;
    let out = Command::new(&python).arg("-c").arg(script).arg(&path).output().expect("python runs");
    assert!(out.status.success(), "python failed: {}", String::from_utf8_lossy(&out.stderr));
    let stdout = String::from_utf8(out.stdout).expect("utf-8");
    let lines: Vec<&str> = stdout.lines().collect();
    let node_list = graph.nodes.iter().map(i64::to_string).collect::<Vec<_>>().join(", ");
    assert_eq!(lines[0], format!("[{node_list}]"));
    assert_eq!(
        lines[1],
        "['(0.0, 0.0, 0.0)', '(1.0, 0.0, 0.0)', '(1.0, 0.0, -1.0)', '(0.1, 1.5, -2.25)', '(-3.5, 0.25, 0.001)', None]"
    );
    let edge_list = graph.edges.iter().map(|(a, b)| format!("({a}, {b})")).collect::<Vec<_>>().join(", ");
    assert_eq!(lines[2], format!("[{edge_list}]"));
    assert_eq!(lines[3], "2");
    assert_eq!(lines[4], "1 7");
}

#[test]
fn every_truncation_of_a_fixture_is_an_error() {
    for name in ["graph_numpy_p0.pkl", "graph_numpy_p2.pkl", "graph_numpy_p5.pkl", "graph_arrays_p5.pkl"] {
        let bytes = std::fs::read(fixture(name)).expect("fixture");
        for len in 0..bytes.len() {
            let error = error_of(&bytes[..len]);
            assert!(error.contains("truncated at byte"), "{name}[..{len}]: {error}");
        }
    }
}

#[test]
fn random_bytes_are_errors() {
    let mut state = 0x9e37_79b9_7f4a_7c15u64;
    let mut next = || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        state
    };
    for case in 0..2000 {
        let len = (next() % 64) as usize;
        let mut bytes: Vec<u8> = (0..len).map(|_| next() as u8).collect();
        // Half the cases start like a real pickle, to get past the first opcode.
        if case % 2 == 0 {
            bytes.splice(0..0, [0x80, 0x04]);
        }
        // Rarely the bytes are a valid pickle of something else, such as an int.
        let error = error_of(&bytes);
        assert!(error.contains("byte") || error.contains("not a networkx Graph"), "{bytes:?}: {error}");
    }
    assert!(error_of(&[0x80, 0x02, 0x9f, b'.']).contains("byte 2: unknown opcode 0x9f"));
}

#[test]
fn corrupted_fixtures_fail_without_panicking() {
    // Every single-byte change of a real pickle, to reach deep into the reader.
    let bytes = std::fs::read(fixture("graph_numpy_p2.pkl")).expect("fixture");
    for i in 0..bytes.len() {
        for value in [0x00, 0x7f, 0xff, bytes[i] ^ 0x01] {
            let mut corrupt = bytes.clone();
            corrupt[i] = value;
            let _ = parse_graph(&corrupt, Path::new("corrupt.pkl"));
        }
    }
}

#[test]
fn a_pickled_list_is_not_a_graph() {
    // pickle.dumps([1, 2, 3], 2)
    let error = error_of(b"\x80\x02]q\x00(K\x01K\x02K\x03e.");
    assert!(error.contains("the pickle is a list of 3, not a networkx Graph"), "{error}");
    assert!(error.contains("'_node' and '_adj'"), "{error}");
}

#[test]
fn an_edge_to_a_node_not_in_the_graph_is_named() {
    let error = read_graph(&fixture("graph_missing_node.pkl")).expect_err("node 4 is missing").to_string();
    // networkx's _adj reaches node 4 first as the neighbour of node 0.
    assert!(error.contains("edge (0, 4) goes to node 4, which is not in '_node'"), "{error}");
}

#[test]
fn a_point_of_two_numbers_is_named() {
    let error = read_graph(&fixture("graph_point_of_two.pkl")).expect_err("a 2-number point").to_string();
    assert!(error.contains("node 2: 'point' is not 3 numbers (it is a tuple of 2)"), "{error}");
    assert!(error.contains("graph_point_of_two.pkl"), "{error}");
}

#[test]
fn a_pickle_that_would_call_os_system_runs_nothing() {
    let dir = tempfile::tempdir().expect("a temporary directory");
    let marker = dir.path().join("pwned");
    // pickle.loads of this runs `os.system("touch <marker>")` (protocol 0: GLOBAL, args, REDUCE).
    let bytes = format!("cos\nsystem\n(S'touch {}'\ntR.", marker.display()).into_bytes();
    let error = error_of(&bytes);
    assert!(error.contains("an object made by os.system, not a networkx Graph"), "{error}");
    // The same call as the state of a Graph, and as the class itself.
    let mut hidden = b"cnetworkx.classes.graph\nGraph\n)\x81".to_vec();
    hidden.extend_from_slice(&bytes[..bytes.len() - 1]);
    hidden.extend_from_slice(b"b.");
    assert!(error_of(&hidden).contains("has no state dict"));
    assert!(!marker.exists(), "the pickle ran a command");
}
