//! The oracle: the exact minimal number of actions to reach a goal, and an optimal next action.
//!
//! The oracle walks a geodesic shortest path (as SoundSpaces' shortest-path follower does, so its
//! SPL is 1) and, among those paths, takes the fewest turns. States are `(node, heading)`, `4·N` of
//! them. Moves: MOVE_FORWARD along an edge that brings the agent one hop closer to the goal,
//! TURN_LEFT and TURN_RIGHT in place, all of cost one. One breadth-first search per goal, run
//! backwards from the four goal states, gives every state's distance; a query is then O(1).

use super::graph::{NavGraph, NO_NEIGHBOR};
use super::heading::{Action, Heading};
use crate::error::Result;
use std::collections::VecDeque;

/// Per-goal table of the minimal number of moves (forwards and turns, without the final STOP)
/// from every `(node, heading)` state to the goal node.
#[derive(Clone, Debug, PartialEq)]
pub struct OracleTable {
    goal: u32,
    /// `moves[4·node + heading]`, `u32::MAX` where the goal is unreachable.
    moves: Vec<u32>,
    /// Geodesic hop count of every node to the goal, `u32::MAX` where unreachable.
    hops: Vec<u32>,
}

impl OracleTable {
    /// Runs the state-space search towards `goal` on `graph`.
    pub fn new(graph: &NavGraph, goal: u32) -> Result<OracleTable> {
        graph.check_node("goal", goal)?;
        let n = graph.num_nodes();
        let mut moves = vec![u32::MAX; 4 * n];
        let mut queue = VecDeque::with_capacity(4 * n);
        for h in 0..4 {
            let s = 4 * goal as usize + h;
            moves[s] = 0;
            queue.push_back(s);
        }
        let neighbors = graph.neighbors();
        let hops = graph.hop_distances(goal)?;
        while let Some(s) = queue.pop_front() {
            let (node, h) = (s / 4, s % 4);
            let next = moves[s] + 1;
            // Predecessors of (node, h): (node, h−1) turned left, (node, h+1) turned right,
            // and (m, h) moved forward from m, the neighbour of node in the reverse heading.
            let m = neighbors[node][(h + 2) % 4];
            let preds = [
                Some(4 * node + (h + 3) % 4),
                Some(4 * node + (h + 1) % 4),
                (m != NO_NEIGHBOR && hops[m as usize] == hops[node].saturating_add(1)).then(|| 4 * m as usize + h),
            ];
            for p in preds.into_iter().flatten() {
                if moves[p] == u32::MAX {
                    moves[p] = next;
                    queue.push_back(p);
                }
            }
        }
        Ok(OracleTable { goal, moves, hops })
    }

    /// The goal node.
    pub fn goal(&self) -> u32 {
        self.goal
    }

    /// Minimal moves from `(node, heading)` to the goal, without the STOP (`None`: unreachable
    /// or out-of-range node).
    pub fn moves(&self, node: u32, heading: Heading) -> Option<u32> {
        let m = *self.moves.get(4 * node as usize + heading.index())?;
        (m != u32::MAX).then_some(m)
    }

    /// Minimal number of actions including the final STOP (SNA's `a*`).
    pub fn action_count(&self, node: u32, heading: Heading) -> Option<u32> {
        self.moves(node, heading).map(|m| m + 1)
    }

    /// The next action of an optimal policy from `(node, heading)`: STOP on the goal, otherwise
    /// the first of MOVE_FORWARD, TURN_LEFT, TURN_RIGHT that brings the agent one move closer.
    /// `None` if the goal is unreachable or `node` is out of range.
    pub fn next_action(&self, graph: &NavGraph, node: u32, heading: Heading) -> Option<Action> {
        let here = self.moves(node, heading)?;
        if node == self.goal {
            return Some(Action::Stop);
        }
        let closer = |m: Option<u32>| m.is_some_and(|m| m + 1 == here);
        if let Some(next) = graph.neighbor(node, heading) {
            let geodesic =
                self.hops.get(next as usize).is_some_and(|&h| h.saturating_add(1) == self.hops[node as usize]);
            if geodesic && closer(self.moves(next, heading)) {
                return Some(Action::MoveForward);
            }
        }
        if closer(self.moves(node, heading.turn_left())) {
            return Some(Action::TurnLeft);
        }
        if closer(self.moves(node, heading.turn_right())) {
            return Some(Action::TurnRight);
        }
        None
    }
}

impl NavGraph {
    /// Minimal number of actions (turns, forwards and the final STOP) from `node` facing
    /// `heading` to `goal`; `None` if unreachable. Runs one search; build an [`OracleTable`]
    /// to answer many queries for one goal.
    pub fn oracle_action_count(&self, node: u32, heading: Heading, goal: u32) -> Result<Option<u32>> {
        self.check_node("node", node)?;
        Ok(OracleTable::new(self, goal)?.action_count(node, heading))
    }

    /// The oracle table towards `goal` ([`OracleTable::new`]).
    pub fn oracle_table(&self, goal: u32) -> Result<OracleTable> {
        OracleTable::new(self, goal)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Vec3;

    /// A straight corridor of `n` nodes along +x.
    fn corridor(n: usize) -> NavGraph {
        let mut neighbors = vec![[NO_NEIGHBOR; 4]; n];
        for (i, row) in neighbors.iter_mut().enumerate() {
            if i + 1 < n {
                row[3] = i as u32 + 1;
            }
            if i > 0 {
                row[1] = i as u32 - 1;
            }
        }
        NavGraph {
            positions: (0..n).map(|i| Vec3::new(i as f32, 0.0, 0.0)).collect(),
            neighbors,
            grid: (0..n).map(|i| [i as i32, 0]).collect(),
            spacing_m: 1.0,
        }
    }

    #[test]
    fn corridor_action_counts_are_turns_plus_forwards_plus_stop() {
        let g = corridor(5);
        let east = Heading::new(3).unwrap();
        let west = Heading::new(1).unwrap();
        let north = Heading::new(0).unwrap();
        assert_eq!(g.oracle_action_count(0, east, 4).unwrap(), Some(5)); // 4 forwards + stop
        assert_eq!(g.oracle_action_count(0, west, 4).unwrap(), Some(7)); // goal behind: 2 turns
        assert_eq!(g.oracle_action_count(0, north, 4).unwrap(), Some(6)); // 1 turn
        assert_eq!(g.oracle_action_count(4, north, 4).unwrap(), Some(1)); // just stop
        let t = g.oracle_table(4).unwrap();
        assert_eq!(t.next_action(&g, 0, east), Some(Action::MoveForward));
        assert_eq!(t.next_action(&g, 0, north), Some(Action::TurnRight));
        assert_eq!(t.next_action(&g, 0, west), Some(Action::TurnLeft));
        assert_eq!(t.next_action(&g, 4, west), Some(Action::Stop));
    }

    #[test]
    fn following_the_oracle_takes_exactly_the_counted_actions() {
        let g = corridor(6);
        let t = g.oracle_table(2).unwrap();
        for start in 0..6u32 {
            for h in Heading::ALL {
                let (mut node, mut heading, mut actions) = (start, h, 0);
                loop {
                    actions += 1;
                    match t.next_action(&g, node, heading).unwrap() {
                        Action::Stop => break,
                        Action::MoveForward => node = g.neighbor(node, heading).unwrap(),
                        Action::TurnLeft => heading = heading.turn_left(),
                        Action::TurnRight => heading = heading.turn_right(),
                    }
                }
                assert_eq!(node, 2);
                assert_eq!(Some(actions), t.action_count(start, h));
            }
        }
    }

    #[test]
    fn out_of_range_goal_is_an_error_naming_it() {
        let g = corridor(3);
        let e = g.oracle_table(9).unwrap_err().to_string();
        assert!(e.contains("goal") && e.contains('9'), "{e}");
        assert!(g.geodesic_distances(3).is_err());
    }
}
