//! The maps' shared vocabulary: the cell size, AV-WaN's map sizes per grid spacing, and the agent's
//! pose in map cells.

use crate::error::{Error, Result};

/// Side of one geometric-map cell, metres (`GEOMETRIC_MAP.MAP_RESOLUTION` and
/// `EGOMAP_SENSOR.MAP_RESOLUTION` in `ss_baselines/av_wan/config/default.py`).
pub const CELL_M: f32 = 0.1;

/// The sizes of one family of AV-WaN maps. The action map and the acoustic map have one cell per
/// navigation node, so their resolution is the grid spacing: AV-WaN's Replica config uses 0.5 m
/// (`config/default.py`), its Matterport3D config 1.0 m with larger geometric maps
/// (`configs/audionav/av_wan/mp3d/audiogoal.yaml`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct MapSizes {
    /// Geometric-map cells per grid step (grid spacing / [`CELL_M`]): 5 (Replica) or 10 (MP3D).
    pub stride: usize,
    /// Side of the internal allocentric geometric map, cells (`INTERNAL_MAP_SIZE`: 500 / 1200).
    pub internal: usize,
    /// Side of the egocentric `geometric_map` observation, cells (`MAP_SIZE`: 200 / 400).
    pub geometric_crop: usize,
    /// Side of the egocentric `acoustic_map` observation, grid cells (`ACOUSTIC_MAP.MAP_SIZE`: 20).
    pub acoustic_crop: usize,
}

impl MapSizes {
    /// AV-WaN's sizes for a navigation grid of `spacing_m` metres: Replica's at 0.5 m, MP3D's at
    /// 1.0 m (AV-WaN defines no others).
    pub fn for_spacing(spacing_m: f32) -> Result<MapSizes> {
        let replica = MapSizes { stride: 5, internal: 500, geometric_crop: 200, acoustic_crop: 20 };
        let mp3d = MapSizes { stride: 10, internal: 1200, geometric_crop: 400, acoustic_crop: 20 };
        match spacing_m {
            s if (s - 0.5).abs() < 1e-4 => Ok(replica),
            s if (s - 1.0).abs() < 1e-4 => Ok(mp3d),
            s => {
                Err(Error::invalid("grid spacing", s, "AV-WaN's maps exist for 0.5 m (Replica) and 1.0 m (MP3D) grids"))
            }
        }
    }

    /// Side of the internal acoustic map, grid cells (the internal geometric map / stride).
    pub fn acoustic_internal(&self) -> usize {
        self.internal / self.stride
    }

    /// The start cell (row = column), the centre of the internal map. It lies on the planner's
    /// lattice of nodes every `stride` cells, as AV-WaN's does (`int(INTERNAL_MAP_SIZE / 2)`).
    pub fn origin(&self) -> i32 {
        (self.internal / 2) as i32
    }
}

/// The agent's pose on the maps: a cell and the number of right turns since the episode's start.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct MapPose {
    /// Row of the agent's cell (grows behind the start heading).
    pub row: i32,
    /// Column of the agent's cell (grows to the right of the start heading).
    pub col: i32,
    /// Right turns since the start, modulo 4: 0 faces −row, 1 +col, 2 +row, 3 −col.
    pub turns: u8,
}

impl MapPose {
    /// Map-cell offset (rows, columns) of one cell ahead and of one cell to the right.
    pub fn axes(self) -> ([i32; 2], [i32; 2]) {
        match self.turns % 4 {
            0 => ([-1, 0], [0, 1]),
            1 => ([0, 1], [1, 0]),
            2 => ([1, 0], [0, -1]),
            _ => ([0, -1], [-1, 0]),
        }
    }

    /// The cell `ahead` cells in front of the agent and `right` cells to its right.
    pub fn ego_to_map(self, ahead: i32, right: i32) -> (i32, i32) {
        let (f, r) = self.axes();
        (self.row + ahead * f[0] + right * r[0], self.col + ahead * f[1] + right * r[1])
    }
}
