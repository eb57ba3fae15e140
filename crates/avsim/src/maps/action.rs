//! The local action map: the 9 × 9 navigation nodes around the agent, in its frame, that a
//! waypoint policy chooses from (`ACTION_MAP` in `ss_baselines/av_wan/config/default.py`;
//! `Mapper.get_egocentric_occupancy_map` in `models/mapper.py`). Cell `k` lies in row `k / 9`,
//! column `k % 9`; the agent stands in the centre cell, [`STOP_CELL`], which means STOP
//! (`MapNavEnv.step` in `mapnav_env.py`); row 0 is ahead of it.

use super::frame::MapPose;
use super::geometric::GeometricMap;
use crate::error::{Error, Result};

/// Nodes per side of the action map.
pub const ACTION_MAP_SIZE: usize = 9;
/// Cells of the action map: the number of waypoint actions.
pub const ACTION_MAP_CELLS: usize = ACTION_MAP_SIZE * ACTION_MAP_SIZE;
/// The centre cell, the agent's own node: choosing it calls STOP.
pub const STOP_CELL: usize = ACTION_MAP_CELLS / 2;

/// The geometric-map cell (row, column) of the node that action-map `cell` names, for an agent at
/// `pose` on a lattice of one node every `stride` cells.
pub fn waypoint_cell(pose: MapPose, cell: usize, stride: usize) -> Result<(i32, i32)> {
    if cell >= ACTION_MAP_CELLS {
        return Err(Error::invalid(
            "waypoint",
            cell,
            format!("expected a cell of the {ACTION_MAP_SIZE} × {ACTION_MAP_SIZE} action map, 0..{ACTION_MAP_CELLS}"),
        ));
    }
    let half = (ACTION_MAP_SIZE / 2) as i32;
    let (i, j) = ((cell / ACTION_MAP_SIZE) as i32, (cell % ACTION_MAP_SIZE) as i32);
    let s = stride as i32;
    Ok(pose.ego_to_map((half - i) * s, (j - half) * s))
}

/// Writes the action map (`ACTION_MAP_CELLS` values, row-major, 1 channel): 1 where the node is
/// free or unexplored, 0 where the geometric map holds an obstacle on it or it lies beyond the map.
pub fn write_action_map(map: &GeometricMap, pose: MapPose, stride: usize, out: &mut [u8]) {
    let n = map.size() as i32;
    for (cell, o) in out.iter_mut().enumerate().take(ACTION_MAP_CELLS) {
        // `cell` < ACTION_MAP_CELLS, so this cannot fail.
        let (row, col) = waypoint_cell(pose, cell, stride).unwrap_or((-1, -1));
        let inside = (0..n).contains(&row) && (0..n).contains(&col);
        *o = (inside && !map.is_obstacle(row, col)) as u8;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cells_name_nodes_in_the_agents_frame_and_the_centre_is_the_agent() {
        let pose = MapPose { row: 50, col: 50, turns: 0 };
        assert_eq!(waypoint_cell(pose, STOP_CELL, 5).unwrap(), (50, 50));
        // Row 3 (one ahead), column 6 (two right).
        assert_eq!(waypoint_cell(pose, 3 * 9 + 6, 5).unwrap(), (45, 60));
        // Facing +col (one right turn): ahead is +col, right is +row.
        assert_eq!(waypoint_cell(MapPose { turns: 1, ..pose }, 3 * 9 + 6, 5).unwrap(), (60, 55));
        assert!(waypoint_cell(pose, 81, 5).unwrap_err().to_string().contains("81"));
    }

    #[test]
    fn the_action_map_marks_obstacle_nodes_and_the_outside() {
        let mut map = GeometricMap::new(100);
        let mut ego = crate::maps::EgoMap::new();
        // An obstacle 5 cells ahead (one node): ego row 31 − 5 = 26, centre column.
        ego.obstacle[26 * 31 + 15] = 1;
        let pose = MapPose { row: 50, col: 50, turns: 0 };
        map.accumulate(pose, &ego);
        let mut out = [9u8; ACTION_MAP_CELLS];
        write_action_map(&map, pose, 5, &mut out);
        assert_eq!(out[3 * 9 + 4], 0);
        assert_eq!(out.iter().filter(|&&v| v == 0).count(), 1);
        // Near the map's corner the nodes beyond it read as blocked.
        write_action_map(&map, MapPose { row: 0, col: 0, turns: 0 }, 5, &mut out);
        assert_eq!(out.iter().filter(|&&v| v == 1).count(), 25);
    }
}
