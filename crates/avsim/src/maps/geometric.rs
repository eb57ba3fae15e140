//! The allocentric geometric map: every ego-map OR-ed in at the pose it was seen from, as
//! `Mapper.update` in `ss_baselines/av_wan/models/mapper.py` does, and its egocentric crop, as
//! `Mapper.get_egocentric_geometric_map` cuts it (the agent in the centre facing up; 200 × 200
//! cells of 0.1 m for Replica, two channels: obstacle, explored).

use super::ego::{EgoMap, EGO_SIZE};
use super::frame::MapPose;

const OBSTACLE: u8 = 1;
const EXPLORED: u8 = 2;

/// A square map of `size × size` cells of [`super::frame::CELL_M`], each an obstacle flag and an
/// explored flag. Cells outside it read as unexplored and free (AV-WaN's unexplored space).
#[derive(Clone, Debug, PartialEq)]
pub struct GeometricMap {
    size: usize,
    cells: Vec<u8>,
    /// The same cells, transposed: the crop of an agent facing ±col reads map columns, which are
    /// rows here (sequential instead of `size` bytes apart).
    transposed: Vec<u8>,
}

impl GeometricMap {
    /// An empty (unexplored) map of `size × size` cells.
    pub fn new(size: usize) -> GeometricMap {
        GeometricMap { size, cells: vec![0; size * size], transposed: vec![0; size * size] }
    }

    /// Side of the map, cells.
    pub fn size(&self) -> usize {
        self.size
    }

    /// Forgets everything (a new episode).
    pub fn clear(&mut self) {
        self.cells.fill(0);
        self.transposed.fill(0);
    }

    fn index(&self, row: i32, col: i32) -> Option<usize> {
        let n = self.size as i32;
        ((0..n).contains(&row) && (0..n).contains(&col)).then(|| row as usize * self.size + col as usize)
    }

    /// Whether the cell holds an obstacle (false outside the map).
    pub fn is_obstacle(&self, row: i32, col: i32) -> bool {
        self.index(row, col).is_some_and(|i| self.cells[i] & OBSTACLE != 0)
    }

    /// Whether the cell has been seen (false outside the map).
    pub fn is_explored(&self, row: i32, col: i32) -> bool {
        self.index(row, col).is_some_and(|i| self.cells[i] & EXPLORED != 0)
    }

    /// Clears the cell's obstacle flag: the agent's own cell is never an obstacle (AV-WaN resets
    /// it when a projection marks it).
    pub fn clear_obstacle(&mut self, row: i32, col: i32) {
        if let Some(i) = self.index(row, col) {
            self.cells[i] &= !OBSTACLE;
            self.transposed[col as usize * self.size + row as usize] &= !OBSTACLE;
        }
    }

    /// ORs `ego`, seen from `pose`, into the map. Ego row `r` lies `31 − r` cells ahead of the
    /// agent and ego column `c` lies `c − 15` cells to its right: the agent's own cell is not
    /// updated, as AV-WaN places the ego-map's bottom edge at the agent's row. Cells outside the
    /// map are dropped.
    pub fn accumulate(&mut self, pose: MapPose, ego: &EgoMap) {
        let half = (EGO_SIZE / 2) as i32;
        for er in 0..EGO_SIZE {
            let ahead = EGO_SIZE as i32 - er as i32;
            for ec in 0..EGO_SIZE {
                let k = er * EGO_SIZE + ec;
                let bits = ((ego.obstacle[k] != 0) as u8 * OBSTACLE) | ((ego.explored[k] != 0) as u8 * EXPLORED);
                if bits == 0 {
                    continue;
                }
                let (row, col) = pose.ego_to_map(ahead, ec as i32 - half);
                if let Some(i) = self.index(row, col) {
                    self.cells[i] |= bits;
                    self.transposed[col as usize * self.size + row as usize] |= bits;
                }
            }
        }
    }

    /// Writes the egocentric crop of `crop × crop` cells around `pose` into `out` (row-major,
    /// `crop × crop × 2`: obstacle then explored, 0 or 1): the agent sits at (`crop / 2`,
    /// `crop / 2`) facing row 0; cells beyond the map are 0.
    pub fn write_egocentric(&self, pose: MapPose, crop: usize, out: &mut [u8]) {
        let half = (crop / 2) as i32;
        let (_, r) = pose.axes();
        // One crop row is a straight run of map cells, one apart in `cells` (facing ±row) or in
        // `transposed` (facing ±col): walk the part inside the map with no per-cell range test
        // (this runs every step, for 200 × 200 cells).
        let along_rows = r[0] == 0;
        let (cells, step) = if along_rows { (&self.cells, r[1] as isize) } else { (&self.transposed, r[0] as isize) };
        let n = self.size as isize;
        for (i, line) in out.chunks_exact_mut(crop * 2).enumerate().take(crop) {
            let (row, col) = pose.ego_to_map(half - i as i32, -half);
            let (lo, hi) = inside(row, col, r, self.size as i32, crop as i32);
            line[..lo * 2].fill(0);
            line[hi * 2..].fill(0);
            let (r0, c0) = ((row + lo as i32 * r[0]) as isize, (col + lo as i32 * r[1]) as isize);
            let mut k = if along_rows { r0 * n + c0 } else { c0 * n + r0 };
            for px in line[lo * 2..hi * 2].chunks_exact_mut(2) {
                let bits = cells[k as usize];
                px[0] = bits & OBSTACLE;
                px[1] = (bits & EXPLORED) >> 1;
                k += step;
            }
        }
    }
}

/// The steps `j` in `0..len` for which (`row + j·r[0]`, `col + j·r[1]`) lies inside an `n × n`
/// map, as a range (`lo..hi`, empty as `(0, 0)`); `r` is a unit axis.
fn inside(row: i32, col: i32, r: [i32; 2], n: i32, len: i32) -> (usize, usize) {
    let (mut lo, mut hi) = (0, len);
    for (start, d) in [(row, r[0]), (col, r[1])] {
        match d {
            1 => (lo, hi) = (lo.max(-start), hi.min(n - start)),
            -1 => (lo, hi) = (lo.max(start - n + 1), hi.min(start + 1)),
            _ if !(0..n).contains(&start) => return (0, 0),
            _ => {}
        }
    }
    if lo >= hi {
        (0, 0)
    } else {
        (lo as usize, hi as usize)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_ego_cell_lands_ahead_and_right_of_the_agent_in_every_heading() {
        let mut ego = EgoMap::new();
        // Ego cell (row 21, col 18): 10 cells ahead, 3 to the right.
        ego.obstacle[21 * EGO_SIZE + 18] = 1;
        ego.explored[21 * EGO_SIZE + 18] = 1;
        for (turns, expect) in [(0, (40, 53)), (1, (53, 60)), (2, (60, 47)), (3, (47, 40))] {
            let mut map = GeometricMap::new(100);
            let pose = MapPose { row: 50, col: 50, turns };
            map.accumulate(pose, &ego);
            assert!(map.is_obstacle(expect.0, expect.1), "turns {turns}");
            assert!(map.is_explored(expect.0, expect.1));
            assert_eq!(map.cells.iter().filter(|&&c| c != 0).count(), 1);
            // The egocentric crop shows it 10 up and 3 right of its centre whatever the heading.
            let mut out = vec![0u8; 40 * 40 * 2];
            map.write_egocentric(pose, 40, &mut out);
            assert_eq!(&out[((20 - 10) * 40 + 23) * 2..][..2], &[1, 1]);
            assert_eq!(out.iter().filter(|&&v| v != 0).count(), 2);
        }
    }

    #[test]
    fn the_crop_matches_a_cell_by_cell_reference_at_the_edges() {
        let mut map = GeometricMap::new(30);
        for k in 0..30 * 30 {
            let bits = (k * 7 % 4) as u8;
            map.cells[k] = bits;
            map.transposed[k % 30 * 30 + k / 30] = bits;
        }
        for (row, col) in [(0, 0), (29, 3), (15, 15), (2, 28), (-3, 40)] {
            for turns in 0..4 {
                let pose = MapPose { row, col, turns };
                let mut out = vec![9u8; 12 * 12 * 2];
                map.write_egocentric(pose, 12, &mut out);
                for i in 0..12 {
                    for j in 0..12 {
                        let (r, c) = pose.ego_to_map(6 - i as i32, j as i32 - 6);
                        let want = [map.is_obstacle(r, c) as u8, map.is_explored(r, c) as u8];
                        assert_eq!(out[(i * 12 + j) * 2..][..2], want, "{pose:?} ({i}, {j})");
                    }
                }
            }
        }
    }

    #[test]
    fn accumulation_is_an_or_and_the_edges_are_dropped() {
        let mut ego = EgoMap::new();
        ego.explored.fill(1);
        let mut map = GeometricMap::new(40);
        let pose = MapPose { row: 5, col: 5, turns: 0 };
        map.accumulate(pose, &ego);
        map.accumulate(pose, &EgoMap::new());
        // Rows 0..5 ahead, columns 0..=20 (5 − 15 < 0 clipped): explored, no obstacle.
        assert!(map.is_explored(0, 0) && map.is_explored(4, 20) && !map.is_explored(4, 21));
        assert!(!map.is_explored(5, 5) && !map.is_obstacle(4, 4));
        assert!(!map.is_explored(-1, 0) && !map.is_obstacle(0, 40));
    }
}
