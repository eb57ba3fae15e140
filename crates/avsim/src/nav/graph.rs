//! The navigation graph and its queries: neighbours by heading, nearest node, geodesic distances.

use super::heading::Heading;
use crate::error::{Error, Result};
use crate::math::Vec3;
use std::collections::VecDeque;

/// Marker in [`NavGraph::neighbors`] for "no neighbour in this heading".
pub const NO_NEIGHBOR: u32 = u32::MAX;

/// A 4-connected grid graph over walkable floor.
///
/// Node `n` stands at [`NavGraph::position`]`(n)` (a floor point, metres) on the lattice
/// `(i·spacing_m, j·spacing_m)` in x/z; its neighbour in heading `h` is one lattice step along
/// [`Heading::forward`]. Edges are undirected: if `b` is `a`'s neighbour in heading `h`, then `a`
/// is `b`'s neighbour in the reverse heading.
#[derive(Clone, Debug, PartialEq)]
pub struct NavGraph {
    pub(crate) positions: Vec<Vec3>,
    pub(crate) neighbors: Vec<[u32; 4]>,
    pub(crate) grid: Vec<[i32; 2]>,
    pub(crate) spacing_m: f32,
}

impl NavGraph {
    /// Number of nodes.
    pub fn num_nodes(&self) -> usize {
        self.positions.len()
    }

    /// Node spacing in metres.
    pub fn spacing_m(&self) -> f32 {
        self.spacing_m
    }

    /// Floor points of all nodes, metres.
    pub fn positions(&self) -> &[Vec3] {
        &self.positions
    }

    /// Neighbour table indexed by node then heading; [`NO_NEIGHBOR`] where there is none.
    pub fn neighbors(&self) -> &[[u32; 4]] {
        &self.neighbors
    }

    /// Lattice coordinates `(i, j)` of every node: `x = i·spacing_m`, `z = j·spacing_m`.
    pub fn grid(&self) -> &[[i32; 2]] {
        &self.grid
    }

    /// Floor point of `node` in metres (checked: error for an out-of-range node).
    pub fn position(&self, node: u32) -> Result<Vec3> {
        self.check_node("node", node)?;
        Ok(self.positions[node as usize])
    }

    /// Neighbour of `node` in `heading`, if the agent can move there (`None` for a missing
    /// neighbour or an out-of-range node).
    pub fn neighbor(&self, node: u32, heading: Heading) -> Option<u32> {
        let n = *self.neighbors.get(node as usize)?.get(heading.index())?;
        (n != NO_NEIGHBOR).then_some(n)
    }

    /// Every edge once, as `[a, b]` with `a < b`, sorted.
    pub fn edges(&self) -> Vec<[u32; 2]> {
        let mut edges = Vec::with_capacity(self.positions.len() * 2);
        for (a, row) in self.neighbors.iter().enumerate() {
            for &b in row {
                if b != NO_NEIGHBOR && (a as u32) < b {
                    edges.push([a as u32, b]);
                }
            }
        }
        edges.sort_unstable();
        edges
    }

    /// The node nearest to `point` (Euclidean, metres; ties to the lowest index), `None` for an
    /// empty graph or a non-finite point.
    pub fn nearest_node(&self, point: Vec3) -> Option<u32> {
        if !point.is_finite() {
            return None;
        }
        let mut best: Option<(f32, u32)> = None;
        for (i, p) in self.positions.iter().enumerate() {
            let d = p.distance_squared(point);
            if best.is_none_or(|(bd, _)| d < bd) {
                best = Some((d, i as u32));
            }
        }
        best.map(|(_, i)| i)
    }

    /// Shortest-path distance in metres from every node to `goal` (hops × spacing);
    /// `f32::INFINITY` where unreachable.
    pub fn geodesic_distances(&self, goal: u32) -> Result<Vec<f32>> {
        let hops = self.hop_distances(goal)?;
        Ok(hops.iter().map(|&h| if h == u32::MAX { f32::INFINITY } else { h as f32 * self.spacing_m }).collect())
    }

    /// Shortest-path distance in metres from `a` to `b` (`f32::INFINITY` if unreachable).
    pub fn geodesic_distance(&self, a: u32, b: u32) -> Result<f32> {
        self.check_node("node", a)?;
        let d = self.geodesic_distances(b)?;
        Ok(d[a as usize])
    }

    /// Breadth-first hop counts from every node to `goal` (`u32::MAX` where unreachable).
    pub fn hop_distances(&self, goal: u32) -> Result<Vec<u32>> {
        self.check_node("goal", goal)?;
        let mut hops = vec![u32::MAX; self.positions.len()];
        let mut queue = VecDeque::with_capacity(self.positions.len());
        hops[goal as usize] = 0;
        queue.push_back(goal);
        while let Some(n) = queue.pop_front() {
            let next = hops[n as usize] + 1;
            for &m in &self.neighbors[n as usize] {
                if m != NO_NEIGHBOR && hops[m as usize] == u32::MAX {
                    hops[m as usize] = next;
                    queue.push_back(m);
                }
            }
        }
        Ok(hops)
    }

    pub(crate) fn check_node(&self, name: &'static str, node: u32) -> Result<()> {
        if (node as usize) < self.positions.len() {
            Ok(())
        } else {
            Err(Error::invalid(name, node, format!("the graph has {} nodes", self.positions.len())))
        }
    }
}
