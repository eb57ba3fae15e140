//! AV-WaN's maps (Chen et al., ICLR 2021), built from what the agent perceives, and the planner that
//! walks to a waypoint on them (`docs/ARCHITECTURE.md`, "Maps and waypoints").
//!
//! - [`ego`]: the egocentric occupancy projected from one depth frame (31 × 31 cells at 0.1 m);
//! - [`geometric`]: the allocentric geometric map it accumulates into (obstacle and explored);
//! - [`acoustic`]: the acoustic map (audio intensity at the visited poses);
//! - [`action`]: the local 9 × 9 action map and the waypoint each of its cells names;
//! - [`planner`]: shortest paths on the agent's own geometric map, in low-level actions;
//! - this module: their sizes ([`MapSizes`]), the pose in map cells ([`MapPose`]) and one agent's
//!   maps together ([`AgentMaps`]).
//!
//! Everything here is pure: it sees depth frames, intensities and poses, never a scene, and it
//! allocates only when built; an episode's reset clears the buffers in place.
//!
//! Map frame: allocentric, anchored at the episode's start pose. Rows grow "down", columns "right";
//! the agent starts in the centre cell facing up (−row), as `ss_baselines/av_wan/models/mapper.py`
//! starts it at orientation 270°. Its heading is the number of right turns since the start
//! ([`MapPose::turns`]).

pub mod acoustic;
pub mod action;
pub mod ego;
pub mod frame;
pub mod geometric;
pub mod planner;

pub use acoustic::{intensity, AcousticMap};
pub use action::{waypoint_cell, write_action_map, ACTION_MAP_CELLS, ACTION_MAP_SIZE, STOP_CELL};
pub use ego::{EgoMap, EgoProjector};
pub use frame::{MapPose, MapSizes, CELL_M};
pub use geometric::GeometricMap;
pub use planner::{Plan, Planner};

use crate::error::Result;

/// One agent's maps, the scratch they need, and its planner: everything the maps and the
/// waypoint step keep per env, allocated once.
#[derive(Clone, Debug)]
pub struct AgentMaps {
    /// Sizes of every map.
    pub sizes: MapSizes,
    /// The projection of depth frames.
    pub projector: EgoProjector,
    /// The last ego-map (scratch of each update).
    pub ego: EgoMap,
    /// The allocentric geometric map.
    pub geometric: GeometricMap,
    /// The allocentric acoustic map.
    pub acoustic: AcousticMap,
    /// Shortest paths on the geometric map.
    pub planner: Planner,
    /// The agent's current pose on the maps.
    pub pose: MapPose,
}

impl AgentMaps {
    /// Empty maps of `sizes` for depth frames of `projector`'s camera.
    pub fn new(sizes: MapSizes, projector: EgoProjector) -> AgentMaps {
        let origin = sizes.origin();
        AgentMaps {
            sizes,
            projector,
            ego: EgoMap::new(),
            geometric: GeometricMap::new(sizes.internal),
            acoustic: AcousticMap::new(sizes.acoustic_internal(), sizes.stride),
            planner: Planner::new(sizes.internal, sizes.stride),
            pose: MapPose { row: origin, col: origin, turns: 0 },
        }
    }

    /// Clears every map for a new episode; the agent stands at the origin facing up.
    pub fn clear(&mut self) {
        self.geometric.clear();
        self.acoustic.clear();
        self.planner.clear();
        let origin = self.sizes.origin();
        self.pose = MapPose { row: origin, col: origin, turns: 0 };
    }

    /// Puts the agent `ahead_steps` grid steps ahead of its start pose and `right_steps` to its
    /// right, `turns` right turns from its start heading.
    pub fn set_pose(&mut self, ahead_steps: i32, right_steps: i32, turns: u8) {
        let origin = self.sizes.origin();
        let s = self.sizes.stride as i32;
        let start = MapPose { row: origin, col: origin, turns: 0 };
        let (row, col) = start.ego_to_map(ahead_steps * s, right_steps * s);
        self.pose = MapPose { row, col, turns: turns % 4 };
    }

    /// One perception update, as `Mapper.update` in `ss_baselines/av_wan/models/mapper.py`: the
    /// depth frame (z-depth, metres, row-major, 0 where nothing was hit) is projected and OR-ed into
    /// the geometric map, the agent's own cell is kept free, and `intensity` enters the acoustic
    /// map. AV-WaN skips this after a collision (the pose did not change); so do callers.
    pub fn observe(&mut self, depth: &[f32], intensity: f32) -> Result<()> {
        self.projector.project(depth, &mut self.ego)?;
        add(&mut self.geometric, &mut self.acoustic, self.pose, &self.ego, intensity);
        Ok(())
    }

    /// [`AgentMaps::observe`] with the frame's ego-map already projected (shared between envs).
    pub fn observe_ego(&mut self, ego: &EgoMap, intensity: f32) {
        add(&mut self.geometric, &mut self.acoustic, self.pose, ego, intensity);
    }

    /// Records that a forward move from the current pose was blocked: the planner drops that
    /// edge, as `Planner.update_map_and_graph` removes the edge to the node it was heading for.
    pub fn observe_collision(&mut self) {
        self.planner.block_ahead(self.pose);
    }
}

/// One percept into the maps (see [`AgentMaps::observe`]).
fn add(geometric: &mut GeometricMap, acoustic: &mut AcousticMap, pose: MapPose, ego: &EgoMap, intensity: f32) {
    geometric.accumulate(pose, ego);
    geometric.clear_obstacle(pose.row, pose.col);
    acoustic.update(pose, intensity);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn axes_turn_clockwise_and_ego_offsets_follow_them() {
        let p = MapPose { row: 10, col: 10, turns: 0 };
        assert_eq!(p.ego_to_map(2, 1), (8, 11));
        let right = MapPose { turns: 1, ..p };
        assert_eq!(right.ego_to_map(2, 1), (11, 12));
        let back = MapPose { turns: 2, ..p };
        assert_eq!(back.ego_to_map(2, 1), (12, 9));
        let left = MapPose { turns: 3, ..p };
        assert_eq!(left.ego_to_map(2, 1), (9, 8));
    }

    #[test]
    fn sizes_are_av_wans_and_the_origin_is_a_lattice_node() {
        let r = MapSizes::for_spacing(0.5).unwrap();
        assert_eq!(
            (r.stride, r.internal, r.geometric_crop, r.acoustic_crop, r.acoustic_internal()),
            (5, 500, 200, 20, 100)
        );
        let m = MapSizes::for_spacing(1.0).unwrap();
        assert_eq!((m.stride, m.internal, m.geometric_crop), (10, 1200, 400));
        for s in [r, m] {
            assert_eq!(s.origin() % s.stride as i32, 0);
        }
        let e = MapSizes::for_spacing(0.25).unwrap_err().to_string();
        assert!(e.contains("0.25"), "{e}");
    }
}
