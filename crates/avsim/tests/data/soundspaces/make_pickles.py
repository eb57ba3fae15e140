"""Writes the graph.pkl fixtures of tests/soundspaces_pickle.rs (committed; rerun only to change them).

    python crates/avsim/tests/data/soundspaces/make_pickles.py   # needs numpy and networkx

Each fixture is a pickled navigation graph as SoundSpaces 1.0 stores it in
data/metadata/<dataset>/<scene>/graph.pkl: a networkx.Graph whose int nodes carry a 'point'
attribute (3 numbers, metres, habitat frame). The Rust test asserts the exact values below.
"""

import pathlib
import pickle
import sys
import types

import networkx as nx
import numpy as np

HERE = pathlib.Path(__file__).resolve().parent

# The 5-node graph: node -> point, and its edges (both given in the order they are added).
POINTS = {
    0: (0.0, 0.0, 0.0),
    1: (1.0, 0.0, 0.0),
    2: (1.0, 0.0, -1.0),
    3: (0.1, 1.5, -2.25),
    4: (-3.5, 0.25, 1e-3),
}
EDGES = [(0, 1), (1, 2), (2, 3), (3, 4), (4, 0), (1, 3)]


def five_node_graph(point):
    g = nx.Graph()
    for node, p in POINTS.items():
        g.add_node(node, point=point(p))
    g.add_edges_from(EDGES)
    return g


def write(name, data):
    (HERE / name).write_bytes(data)
    print(f"{name}: {len(data)} bytes")


def main():
    # numpy.float64 points (what SoundSpaces' released graphs hold), every protocol.
    numpy_graph = five_node_graph(lambda p: tuple(np.float64(c) for c in p))
    for protocol in range(6):
        write(f"graph_numpy_p{protocol}.pkl", pickle.dumps(numpy_graph, protocol=protocol))

    # Plain Python float tuples.
    write("graph_floats.pkl", pickle.dumps(five_node_graph(lambda p: p), protocol=4))

    # numpy arrays as points (protocol 2: _reconstruct + BUILD; protocol 5: _frombuffer).
    array_graph = five_node_graph(lambda p: np.array(p, dtype=np.float64))
    write("graph_arrays_p2.pkl", pickle.dumps(array_graph, protocol=2))
    write("graph_arrays_p5.pkl", pickle.dumps(array_graph, protocol=5))

    # Shared structure: edge-data dicts with attributes (one dict per edge, shared by both
    # directions through the memo), node views cached in __dict__ (g.nodes, g.adj, g.edges),
    # sparse and wide node ids (BININT, LONG1, negative), a node without a point, a self-loop,
    # float32 and int points.
    g = nx.Graph()
    g.add_node(70000, point=(np.float32(0.5), np.float32(-1.25), np.float32(2.0)))
    g.add_node(-3, point=(1, 2, 3))
    g.add_node(2**40)
    g.add_node(5, point=[np.float64(9.75), 0.0, -0.0])
    g.add_edge(70000, -3, weight=1.5)
    g.add_edge(2**40, 70000, weight=2.0)
    g.add_edge(5, -3)
    g.add_edge(5, 5)
    _ = (g.nodes, g.adj, g.edges)  # the cached properties land in __dict__
    write("graph_shared.pkl", pickle.dumps(g, protocol=2))

    # Without networkx: a class that pickles under networkx's name, written by the pickle module
    # alone, protocol 0 (copyreg._reconstructor + text opcodes).
    fake = {
        name: types.ModuleType(name) for name in ("networkx", "networkx.classes", "networkx.classes.graph")
    }

    class Graph:
        pass

    Graph.__module__ = "networkx.classes.graph"
    Graph.__qualname__ = "Graph"
    fake["networkx.classes.graph"].Graph = Graph
    saved = {name: sys.modules.get(name) for name in fake}
    sys.modules.update(fake)
    try:
        plain = Graph()
        plain.graph = {}
        plain._node = {10: {"point": [1.5, -2.0, 3]}, 11: {"point": (0.0, 0.5, 0.25)}, 12: {}}
        shared = {"weight": 3}
        plain._adj = {10: {11: shared, 12: {}}, 11: {10: shared}, 12: {10: {}}}
        write("graph_plain_pickle.pkl", pickle.dumps(plain, protocol=0))
    finally:
        for name, module in saved.items():
            if module is None:
                del sys.modules[name]
            else:
                sys.modules[name] = module

    # Malformed graphs for the error tests.
    missing = five_node_graph(lambda p: p)
    del missing._node[4]  # _adj still has node 4 and the edges to it
    write("graph_missing_node.pkl", pickle.dumps(missing, protocol=4))
    two = five_node_graph(lambda p: p)
    two.nodes[2]["point"] = (np.float64(1.0), np.float64(2.0))
    write("graph_point_of_two.pkl", pickle.dumps(two, protocol=4))


if __name__ == "__main__":
    main()
