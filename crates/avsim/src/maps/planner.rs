//! Shortest paths on the agent's own geometric map (`ss_baselines/av_wan/models/planner.py`).
//!
//! As AV-WaN's planner: the graph's nodes are the geometric-map cells every `stride` cells from the
//! start (the navigation nodes), 4-connected; a node is removed when its cell holds an obstacle,
//! an edge when any cell of the segment between its two nodes (both ends included) does, or when a
//! forward move along it collided. Unexplored cells are free: the agent plans through what it has
//! not seen, as AV-WaN does (only cells both explored and occupied block).
//!
//! One deliberate difference: AV-WaN takes networkx's shortest path in *nodes* and turns towards
//! its next node (a random turn when it lies behind), so ties between equally short paths may cost
//! extra turns. We search over (node, heading) states with FORWARD, LEFT and RIGHT each costing one
//! step, so the plan is a fewest-low-level-steps path and deterministic; its moves are as few as
//! AV-WaN's whenever turns do not decide.

use super::frame::MapPose;
use super::geometric::GeometricMap;
use crate::nav::Action;
use rand::RngExt;

/// The planner's answer for one pose and waypoint.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Plan {
    /// The agent stands on the waypoint.
    Arrived,
    /// Take `action` first; the waypoint is `steps` low-level steps away (this one included).
    Act {
        /// The first action of a shortest plan.
        action: Action,
        /// Low-level steps of the whole plan.
        steps: u32,
    },
    /// No path on the map: the waypoint is off the lattice, off the map, an obstacle, or walled off.
    Unreachable,
}

/// Breadth-first search over (node, heading) on the lattice of one geometric map, with its scratch
/// allocated once and the collision-blocked edges of the episode.
#[derive(Clone, Debug)]
pub struct Planner {
    stride: usize,
    /// Nodes per side of the lattice.
    side: usize,
    /// Per node, bit `d` set when the edge leaving it in map direction `d` (the turns of
    /// [`MapPose`]) collided.
    collided: Vec<u8>,
    stamp: Vec<u32>,
    first: Vec<Action>,
    steps: Vec<u32>,
    queue: Vec<u32>,
    epoch: u32,
}

impl Planner {
    /// A planner for geometric maps of `size × size` cells with one node every `stride` cells.
    pub fn new(size: usize, stride: usize) -> Planner {
        let stride = stride.max(1);
        let side = size / stride;
        let states = side * side * 4;
        Planner {
            stride,
            side,
            collided: vec![0; side * side],
            stamp: vec![0; states],
            first: vec![Action::Stop; states],
            steps: vec![0; states],
            queue: Vec::with_capacity(states),
            epoch: 0,
        }
    }

    /// Forgets the collisions (a new episode).
    pub fn clear(&mut self) {
        self.collided.fill(0);
    }

    /// The lattice node of a map cell, if the cell is one.
    fn node(&self, row: i32, col: i32) -> Option<usize> {
        let s = self.stride as i32;
        let n = self.side as i32;
        if row.rem_euclid(s) != 0 || col.rem_euclid(s) != 0 {
            return None;
        }
        let (i, j) = (row.div_euclid(s), col.div_euclid(s));
        ((0..n).contains(&i) && (0..n).contains(&j)).then(|| i as usize * self.side + j as usize)
    }

    fn cell(&self, node: usize) -> (i32, i32) {
        ((node / self.side * self.stride) as i32, (node % self.side * self.stride) as i32)
    }

    /// The node one step from `node` in map direction `dir`, if the edge is open on `map`.
    fn step(&self, map: &GeometricMap, node: usize, dir: u8) -> Option<usize> {
        if self.collided[node] & (1 << dir) != 0 {
            return None;
        }
        let (f, _) = MapPose { row: 0, col: 0, turns: dir }.axes();
        let (row, col) = self.cell(node);
        let s = self.stride as i32;
        let next = self.node(row + f[0] * s, col + f[1] * s)?;
        // Both ends and the cells between; the agent's own cell is kept free by the caller.
        let blocked = (0..=s).any(|k| map.is_obstacle(row + f[0] * k, col + f[1] * k));
        (!blocked).then_some(next)
    }

    /// Records that moving forward from `pose` collided: the edge is removed both ways.
    pub fn block_ahead(&mut self, pose: MapPose) {
        let Some(node) = self.node(pose.row, pose.col) else { return };
        let dir = pose.turns % 4;
        self.collided[node] |= 1 << dir;
        let (f, _) = pose.axes();
        let s = self.stride as i32;
        if let Some(next) = self.node(pose.row + f[0] * s, pose.col + f[1] * s) {
            self.collided[next] |= 1 << ((dir + 2) % 4);
        }
    }

    /// The first action of a fewest-steps path from `pose` to the node at map cell `goal`.
    pub fn plan(&mut self, map: &GeometricMap, pose: MapPose, goal: (i32, i32)) -> Plan {
        if (pose.row, pose.col) == goal {
            return Plan::Arrived;
        }
        let (Some(start), Some(target)) = (self.node(pose.row, pose.col), self.node(goal.0, goal.1)) else {
            return Plan::Unreachable;
        };
        if map.is_obstacle(goal.0, goal.1) {
            return Plan::Unreachable;
        }
        self.epoch = self.epoch.wrapping_add(1);
        if self.epoch == 0 {
            self.stamp.fill(0);
            self.epoch = 1;
        }
        self.queue.clear();
        let root = (start * 4 + (pose.turns % 4) as usize) as u32;
        self.stamp[root as usize] = self.epoch;
        self.steps[root as usize] = 0;
        self.queue.push(root);
        let mut head = 0;
        while let Some(&state) = self.queue.get(head) {
            head += 1;
            let (node, dir) = (state as usize / 4, (state % 4) as u8);
            let moves = [
                (Action::MoveForward, self.step(map, node, dir).map(|n| (n, dir))),
                (Action::TurnLeft, Some((node, (dir + 3) % 4))),
                (Action::TurnRight, Some((node, (dir + 1) % 4))),
            ];
            for (action, next) in moves {
                let Some((next_node, next_dir)) = next else { continue };
                let next_state = next_node * 4 + next_dir as usize;
                if self.stamp[next_state] == self.epoch {
                    continue;
                }
                self.stamp[next_state] = self.epoch;
                let steps = self.steps[state as usize] + 1;
                let first = if state == root { action } else { self.first[state as usize] };
                if next_node == target {
                    return Plan::Act { action: first, steps };
                }
                self.steps[next_state] = steps;
                self.first[next_state] = first;
                self.queue.push(next_state as u32);
            }
        }
        Plan::Unreachable
    }

    /// Whether the waypoint at `goal` can be reached from `pose` (`Planner.check_navigability`).
    pub fn reachable(&mut self, map: &GeometricMap, pose: MapPose, goal: (i32, i32)) -> bool {
        self.plan(map, pose, goal) != Plan::Unreachable
    }

    /// AV-WaN's move when no path exists (`Planner.plan`, its `NetworkXNoPath` branch): a random
    /// FORWARD, LEFT or RIGHT when the edge ahead is open, else a random turn.
    pub fn fallback(&self, map: &GeometricMap, pose: MapPose, rng: &mut impl rand::Rng) -> Action {
        let open = self.node(pose.row, pose.col).is_some_and(|n| self.step(map, n, pose.turns % 4).is_some());
        let choices: &[Action] = if open {
            &[Action::MoveForward, Action::TurnLeft, Action::TurnRight]
        } else {
            &[Action::TurnLeft, Action::TurnRight]
        };
        choices[rng.random_range(0..choices.len())]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::maps::EgoMap;

    fn wall(map: &mut GeometricMap, row: i32, cols: std::ops::Range<i32>) {
        // Mark cells as obstacles through the public accumulation: one ego cell at a time.
        for col in cols {
            let mut ego = EgoMap::new();
            ego.obstacle[30 * 31 + 15] = 1;
            map.accumulate(MapPose { row: row + 1, col, turns: 0 }, &ego);
        }
    }

    fn walk(planner: &mut Planner, map: &GeometricMap, mut pose: MapPose, goal: (i32, i32)) -> Option<u32> {
        for taken in 0..200 {
            match planner.plan(map, pose, goal) {
                Plan::Arrived => return Some(taken),
                Plan::Unreachable => return None,
                Plan::Act { action, .. } => match action {
                    Action::MoveForward => (pose.row, pose.col) = pose.ego_to_map(5, 0),
                    Action::TurnLeft => pose.turns = (pose.turns + 3) % 4,
                    Action::TurnRight => pose.turns = (pose.turns + 1) % 4,
                    Action::Stop => return None,
                },
            }
        }
        None
    }

    #[test]
    fn an_open_map_costs_the_moves_plus_the_fewest_turns() {
        let map = GeometricMap::new(100);
        let mut planner = Planner::new(100, 5);
        let pose = MapPose { row: 50, col: 50, turns: 0 };
        // Two nodes ahead: two moves. Two ahead and one right: three moves and one turn. Behind: two
        // turns and a move.
        assert_eq!(planner.plan(&map, pose, (40, 50)), Plan::Act { action: Action::MoveForward, steps: 2 });
        assert!(matches!(planner.plan(&map, pose, (40, 55)), Plan::Act { steps: 4, .. }));
        assert!(matches!(planner.plan(&map, pose, (55, 50)), Plan::Act { steps: 3, .. }));
        assert_eq!(walk(&mut planner, &map, pose, (40, 55)), Some(4));
        assert_eq!(planner.plan(&map, pose, (50, 50)), Plan::Arrived);
    }

    #[test]
    fn a_wall_is_walked_around_in_the_fewest_steps_and_a_closed_room_is_unreachable() {
        let mut map = GeometricMap::new(100);
        let mut planner = Planner::new(100, 5);
        // A wall across row 47 from column 40 to 60: the node ahead, (45, 50), is behind it, and so
        // are the edges up from columns 40 … 60. Around its end at column 65: a turn, 3 moves, a
        // turn, 1 move, a turn, 3 moves — or the mirror image at column 35: 10 steps either way.
        wall(&mut map, 47, 40..61);
        let pose = MapPose { row: 50, col: 50, turns: 0 };
        let plan = planner.plan(&map, pose, (45, 50));
        assert!(matches!(plan, Plan::Act { action: Action::TurnLeft | Action::TurnRight, steps: 10 }), "{plan:?}");
        assert_eq!(walk(&mut planner, &map, pose, (45, 50)), Some(10));
        // Wall the goal in: unreachable; an obstacle node or a cell off the lattice too.
        wall(&mut map, 43, 40..61);
        for col in [40, 60] {
            for row in 43..48 {
                wall(&mut map, row, col..col + 1);
            }
        }
        assert_eq!(planner.plan(&map, pose, (45, 50)), Plan::Unreachable);
        assert_eq!(planner.plan(&map, pose, (45, 40)), Plan::Unreachable);
        assert_eq!(planner.plan(&map, pose, (47, 45)), Plan::Unreachable);
        assert_eq!(planner.plan(&map, pose, (51, 50)), Plan::Unreachable);
        assert_eq!(planner.plan(&map, pose, (500, 50)), Plan::Unreachable);
    }

    #[test]
    fn a_collision_removes_the_edge_both_ways() {
        let map = GeometricMap::new(100);
        let mut planner = Planner::new(100, 5);
        let pose = MapPose { row: 50, col: 50, turns: 0 };
        planner.block_ahead(pose);
        // One node ahead now costs a detour: right, move, left, move, left, move = 6 steps.
        assert!(matches!(planner.plan(&map, pose, (45, 50)), Plan::Act { steps: 6, .. }));
        let back = MapPose { row: 45, col: 50, turns: 2 };
        assert!(matches!(planner.plan(&map, back, (50, 50)), Plan::Act { steps: 6, .. }));
        planner.clear();
        assert!(matches!(planner.plan(&map, pose, (45, 50)), Plan::Act { steps: 1, .. }));
    }
}
