//! A SoundSpaces scene graph (`points.txt` + `graph.pkl`) as our [`NavGraph`], moving as
//! SoundSpaces' `SoundSpacesSim.step` does: MOVE_FORWARD goes to the neighbour whose direction
//! `round(atan2(Δz, Δx))` in degrees equals the agent's orientation `(270 − yaw) mod 360`, so
//! heading 0 (yaw 0) walks edges towards −z, heading 1 towards −x, and so on; geodesic distances
//! are hops × grid spacing (`nx.shortest_path_length · GRID_SIZE`).

use super::pickle::PickledGraph;
use super::points::Point;
use super::{mesh_point_to_floor, Dataset};
use crate::error::{Error, Result};
use crate::math::Vec3;
use crate::nav::{Heading, NavGraph, NO_NEIGHBOR};
use std::collections::HashMap;
use std::path::Path;

/// A scene's navigation graph with the SoundSpaces node id of each of our nodes.
#[derive(Clone, Debug, PartialEq)]
pub struct SceneGraph {
    /// The graph; its nodes are sorted by lattice cell as every [`NavGraph`]'s are.
    pub nav: NavGraph,
    /// SoundSpaces node id (row of `points.txt`, number in RIR file names) of each node.
    pub node_ids: Vec<i64>,
    /// Edges that no heading walks (not along a grid axis); SoundSpaces' agent cannot take
    /// them either, and its 4-connected grids have none.
    pub skipped_edges: usize,
    index: HashMap<i64, u32>,
}

impl SceneGraph {
    /// Builds the graph of `graph` (from `graph_path`, named in errors): nodes at their `point`
    /// attribute (habitat frame, metres), or, for a node without one, at its `points.txt` row
    /// converted with [`mesh_point_to_floor`].
    pub fn build(dataset: Dataset, points: &[Point], graph: &PickledGraph, graph_path: &Path) -> Result<SceneGraph> {
        let bad = |message: String| Error::format("SoundSpaces graph", graph_path, message);
        if graph.nodes.is_empty() {
            return Err(bad("the graph has no node".into()));
        }
        let rows: HashMap<i64, [f64; 3]> = points.iter().map(|p| (p.index, p.mesh)).collect();
        let mut nodes: Vec<(i64, Vec3)> = Vec::with_capacity(graph.nodes.len());
        for (&id, point) in graph.nodes.iter().zip(&graph.points) {
            let floor = match point {
                Some(p) => Vec3::new(p[0] as f32, p[1] as f32, p[2] as f32),
                None => match rows.get(&id) {
                    Some(&row) => mesh_point_to_floor(dataset, row),
                    None => return Err(bad(format!("node {id} has no 'point' and no row in points.txt"))),
                },
            };
            if !floor.is_finite() {
                return Err(bad(format!("node {id}: point {floor:?} is not finite")));
            }
            nodes.push((id, floor));
        }
        let spacing = dataset.grid_spacing_m();
        let origin = nodes.iter().fold(Vec3::splat(f32::INFINITY), |m, (_, p)| m.min(*p));
        let cell = |p: Vec3| {
            let snap = |v: f32, o: f32| ((v - o) / spacing).round() as i32 + (o / spacing).round() as i32;
            [snap(p.x, origin.x), snap(p.z, origin.z)]
        };
        nodes.sort_by(|(ia, a), (ib, b)| {
            let (ca, cb) = (cell(*a), cell(*b));
            (ca[1], ca[0]).cmp(&(cb[1], cb[0])).then(a.y.total_cmp(&b.y)).then(ia.cmp(ib))
        });
        let index: HashMap<i64, u32> = nodes.iter().enumerate().map(|(k, (id, _))| (*id, k as u32)).collect();
        let mut neighbors = vec![[NO_NEIGHBOR; 4]; nodes.len()];
        let mut skipped_edges = 0;
        for &(a, b) in &graph.edges {
            let (Some(&ka), Some(&kb)) = (index.get(&a), index.get(&b)) else {
                return Err(bad(format!("edge ({a}, {b}) names a node that is not in the graph")));
            };
            let Some(heading) = walking_heading(nodes[ka as usize].1, nodes[kb as usize].1) else {
                skipped_edges += 1;
                continue;
            };
            let (from, back) = (&mut neighbors[ka as usize][heading.index()], heading.reverse().index());
            if *from == NO_NEIGHBOR && neighbors[kb as usize][back] == NO_NEIGHBOR {
                neighbors[ka as usize][heading.index()] = kb;
                neighbors[kb as usize][back] = ka;
            } else {
                skipped_edges += 1;
            }
        }
        let grid = nodes.iter().map(|(_, p)| cell(*p)).collect();
        let node_ids = nodes.iter().map(|(id, _)| *id).collect();
        let positions = nodes.into_iter().map(|(_, p)| p).collect();
        let nav = NavGraph { positions, neighbors, grid, spacing_m: spacing };
        Ok(SceneGraph { nav, node_ids, skipped_edges, index })
    }

    /// Our node of SoundSpaces node `id`.
    pub fn node_of_id(&self, id: i64) -> Option<u32> {
        self.index.get(&id).copied()
    }

    /// SoundSpaces id of our node `node`.
    pub fn id_of_node(&self, node: u32) -> Result<i64> {
        self.node_ids
            .get(node as usize)
            .copied()
            .ok_or_else(|| Error::invalid("node", node, format!("the graph has {} nodes", self.node_ids.len())))
    }

    /// The node within [`super::POSITION_TOLERANCE_M`] of `position` (habitat frame, metres) on
    /// every axis, as SoundSpaces matches an episode's positions to its graph.
    pub fn node_at(&self, position: Vec3) -> Option<u32> {
        let node = self.nav.nearest_node(position)?;
        let d = (self.nav.positions()[node as usize] - position).abs();
        (d.max_element() <= super::POSITION_TOLERANCE_M).then_some(node)
    }
}

/// The heading whose forward move goes from `a` to `b` under SoundSpaces' rule (see the module
/// docs), `None` when the edge is not along a grid axis.
pub fn walking_heading(a: Vec3, b: Vec3) -> Option<Heading> {
    let direction = ((b.z - a.z) as f64).atan2((b.x - a.x) as f64).to_degrees().round().rem_euclid(360.0) as u32;
    // orientation = (270 − 90·h) mod 360, so h = (270 − direction) / 90.
    match direction {
        270 => Some(Heading::ALL[0]),
        180 => Some(Heading::ALL[1]),
        90 => Some(Heading::ALL[2]),
        0 => Some(Heading::ALL[3]),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn soundspaces_directions_match_our_headings() {
        let o = Vec3::ZERO;
        for heading in Heading::ALL {
            let step = heading.forward() * 0.5;
            assert_eq!(walking_heading(o, o + step), Some(heading), "{heading:?}");
        }
        assert_eq!(walking_heading(o, Vec3::new(0.5, 0.0, 0.5)), None);
    }

    #[test]
    fn a_small_graph_walks_its_edges_and_keeps_its_ids() {
        // 10 — 11
        //       |
        //      12 (towards +z)
        let graph = PickledGraph {
            nodes: vec![12, 11, 10],
            points: vec![Some([1.5, 0.0, 0.5]), Some([1.5, 0.0, 0.0]), Some([1.0, 0.0, 0.0])],
            edges: vec![(10, 11), (11, 12)],
        };
        let g = SceneGraph::build(Dataset::Replica, &[], &graph, Path::new("graph.pkl")).unwrap();
        assert_eq!(g.nav.num_nodes(), 3);
        let n10 = g.node_of_id(10).unwrap();
        let n11 = g.node_of_id(11).unwrap();
        let n12 = g.node_of_id(12).unwrap();
        let east = Heading::ALL[3];
        let south = Heading::ALL[2];
        assert_eq!(g.nav.neighbor(n10, east), Some(n11));
        assert_eq!(g.nav.neighbor(n11, east.reverse()), Some(n10));
        assert_eq!(g.nav.neighbor(n11, south), Some(n12));
        assert_eq!(g.nav.neighbor(n10, south), None);
        assert_eq!(g.nav.geodesic_distance(n10, n12).unwrap(), 1.0);
        assert_eq!(g.id_of_node(n12).unwrap(), 12);
        assert_eq!(g.node_at(Vec3::new(1.504, 0.0, 0.497)), Some(n12));
        assert_eq!(g.node_at(Vec3::new(1.52, 0.0, 0.5)), None);
        let bad = PickledGraph { edges: vec![(10, 99)], ..graph };
        let e = SceneGraph::build(Dataset::Replica, &[], &bad, Path::new("graph.pkl")).unwrap_err().to_string();
        assert!(e.contains("(10, 99)") && e.contains("graph.pkl"), "{e}");
    }
}
