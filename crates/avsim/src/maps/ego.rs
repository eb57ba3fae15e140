//! The egocentric occupancy of one depth frame, as AV-WaN's `EgoMap` sensor computes it
//! (`soundspaces/tasks/nav.py`, `EgoMap._get_depth_projection`, with the sizes of
//! `ss_baselines/av_wan/config/default.py`: 31 × 31 cells of 0.1 m, obstacles between 0.5 m and
//! 2.0 m above the floor).
//!
//! Each pixel's z-depth is unprojected through the camera, lifted by the sensor height and binned
//! into the grid: the agent stands below the bottom row's centre, the grid reaches 3.1 m ahead and
//! 1.5 m to either side. A point below 2.0 m marks its cell explored; between 0.5 m and 2.0 m it
//! also marks it an obstacle. Both channels are then closed with a 3 × 3 square (dilation, then
//! erosion, ignoring cells outside the grid, as OpenCV's `morphologyEx` does), and explored cells
//! include the obstacles.
//!
//! One deviation: AV-WaN unprojects pixel `i` of `W` at `linspace(-1, 1, W)[i]`, which places the
//! outermost pixels on the frustum's edges; we use the pixel centres our renderer shoots rays
//! through (`render::camera`), so that a wall lands where the renderer saw it.

use super::frame::CELL_M;
use crate::error::{Error, Result};
use crate::render::CameraSpec;

/// Cells per side of the ego-map (`EGOMAP_SENSOR.MAP_SIZE`).
pub const EGO_SIZE: usize = 31;
/// Lowest and highest point that counts as an obstacle, metres above the floor
/// (`EGOMAP_SENSOR.HEIGHT_THRESH`).
pub const HEIGHT_BAND_M: (f32, f32) = (0.5, 2.0);

/// An ego-map: obstacle and explored flags, row-major `EGO_SIZE × EGO_SIZE`. Row 0 is the farthest
/// (3.0–3.1 m ahead), row 30 the nearest (0–0.1 m); column 15 is straight ahead.
#[derive(Clone, Debug, PartialEq)]
pub struct EgoMap {
    /// 1 where a cell holds an obstacle.
    pub obstacle: Vec<u8>,
    /// 1 where a cell has been seen (free or obstacle).
    pub explored: Vec<u8>,
}

impl Default for EgoMap {
    fn default() -> Self {
        EgoMap::new()
    }
}

impl EgoMap {
    /// An empty ego-map.
    pub fn new() -> EgoMap {
        let n = EGO_SIZE * EGO_SIZE;
        EgoMap { obstacle: vec![0; n], explored: vec![0; n] }
    }

    /// Flag of `channel` (0 obstacle, 1 explored) at (row, column).
    pub fn get(&self, channel: usize, row: usize, col: usize) -> bool {
        let plane = if channel == 0 { &self.obstacle } else { &self.explored };
        plane.get(row * EGO_SIZE + col).is_some_and(|&v| v != 0)
    }
}

/// The projection of one camera's depth frames, with the per-pixel ray slopes computed once.
#[derive(Clone, Debug)]
pub struct EgoProjector {
    width: usize,
    height: usize,
    /// Right-ward slope (x / z) of each column's ray.
    slope_x: Vec<f32>,
    /// Up-ward slope (y / z) of each row's ray.
    slope_y: Vec<f32>,
    sensor_height_m: f32,
}

impl EgoProjector {
    /// The projection for frames of `camera` taken `sensor_height_m` above the floor.
    pub fn new(camera: &CameraSpec, sensor_height_m: f32) -> Result<EgoProjector> {
        if !(sensor_height_m.is_finite() && sensor_height_m > 0.0) {
            return Err(Error::invalid("sensor_height_m", sensor_height_m, "must be finite and > 0 m"));
        }
        let (width, height) = (camera.width() as usize, camera.height() as usize);
        let tan_x = (camera.hfov_deg().to_radians() * 0.5).tan();
        let tan_y = tan_x * height as f32 / width as f32;
        // Pixel centres, as `render::camera` shoots its rays.
        let slope_x = (0..width).map(|c| (2.0 * (c as f32 + 0.5) / width as f32 - 1.0) * tan_x).collect();
        let slope_y = (0..height).map(|r| (1.0 - 2.0 * (r as f32 + 0.5) / height as f32) * tan_y).collect();
        Ok(EgoProjector { width, height, slope_x, slope_y, sensor_height_m })
    }

    /// Pixels per frame.
    pub fn num_pixels(&self) -> usize {
        self.width * self.height
    }

    /// Projects `depth` (z-depth in metres, row-major H × W, 0 where nothing was hit) into `out`.
    pub fn project(&self, depth: &[f32], out: &mut EgoMap) -> Result<()> {
        if depth.len() != self.num_pixels() {
            return Err(Error::invalid(
                "depth",
                format!("{} values", depth.len()),
                format!("expected {} × {} = {}", self.height, self.width, self.num_pixels()),
            ));
        }
        out.obstacle.fill(0);
        out.explored.fill(0);
        let v = EGO_SIZE as f32;
        let half = (EGO_SIZE / 2) as f32;
        let max_range_m = v * CELL_M;
        // AV-WaN divides by the resolution in float64; multiplying by its inverse in float32 is
        // closer to that than dividing by 0.1f32, and cheaper.
        let per_m = 1.0 / CELL_M;
        let (low, high) = HEIGHT_BAND_M;
        for (row, line) in depth.chunks_exact(self.width).enumerate() {
            let sy = self.slope_y[row];
            for (&d, &sx) in line.iter().zip(&self.slope_x) {
                // AV-WaN drops misses (0) and points beyond the grid's reach.
                if !(d > 0.0 && d <= max_range_m) {
                    continue;
                }
                let grid_x = sx * d * per_m + half;
                let grid_y = v - d * per_m;
                if !(grid_x >= 0.0 && grid_x <= v - 1.0 && grid_y >= 0.0 && grid_y <= v - 1.0) {
                    continue;
                }
                let cell = grid_y as usize * EGO_SIZE + grid_x as usize;
                let y = sy * d + self.sensor_height_m;
                if y < high {
                    out.explored[cell] = 1;
                    if y > low {
                        out.obstacle[cell] = 1;
                    }
                }
            }
        }
        let mut scratch = [0u8; EGO_SIZE * EGO_SIZE];
        close(&mut out.obstacle, &mut scratch);
        close(&mut out.explored, &mut scratch);
        for (e, &o) in out.explored.iter_mut().zip(&out.obstacle) {
            *e |= o;
        }
        Ok(())
    }
}

/// Morphological closing with a 3 × 3 square: dilation into `scratch`, then erosion back, each
/// over the neighbours inside the grid only (OpenCV's default border for `morphologyEx`).
fn close(plane: &mut [u8], scratch: &mut [u8]) {
    filter3(plane, scratch, |a, b| a | b);
    filter3(scratch, plane, |a, b| a & b);
}

fn filter3(src: &[u8], dst: &mut [u8], op: impl Fn(u8, u8) -> u8) {
    let n = EGO_SIZE;
    for r in 0..n {
        for c in 0..n {
            let mut acc = src[r * n + c];
            for rr in r.saturating_sub(1)..(r + 2).min(n) {
                for cc in c.saturating_sub(1)..(c + 2).min(n) {
                    acc = op(acc, src[rr * n + cc]);
                }
            }
            dst[r * n + c] = acc;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn projector(size: u32) -> EgoProjector {
        EgoProjector::new(&CameraSpec::new(size, size, 90.0).unwrap(), 1.25).unwrap()
    }

    #[test]
    fn a_flat_wall_ahead_fills_one_row_and_explores_nothing_beyond() {
        // A wall 1.05 m ahead, seen by every pixel at z-depth 1.05 m: at 1.25 m ± 1.05 m the band
        // 0.5–2.0 m covers the rows whose rays meet the wall there.
        let p = projector(64);
        let depth = vec![1.05; 64 * 64];
        let mut ego = EgoMap::new();
        p.project(&depth, &mut ego).unwrap();
        // grid_y = 31 − 10.5 = 20.5 → row 20; the outermost pixel centres see x = ±0.98 · 1.05 m,
        // grid_x = 15 ± 10.3 → columns 4 … 25.
        for row in 0..EGO_SIZE {
            for col in 0..EGO_SIZE {
                let expect = row == 20 && (4..=25).contains(&col);
                assert_eq!(ego.get(0, row, col), expect, "obstacle at ({row}, {col})");
                assert_eq!(ego.get(1, row, col), expect, "explored at ({row}, {col})");
            }
        }
    }

    #[test]
    fn misses_far_points_and_low_points_follow_av_wans_filters() {
        let p = projector(16);
        let mut ego = EgoMap::new();
        // Nothing hit, or everything beyond 3.1 m: an empty map.
        p.project(&vec![0.0; 256], &mut ego).unwrap();
        assert!(ego.explored.iter().all(|&v| v == 0));
        p.project(&vec![3.5; 256], &mut ego).unwrap();
        assert!(ego.explored.iter().all(|&v| v == 0));
        // A floor seen below the horizon is explored free space, never an obstacle.
        let mut depth = vec![0.0; 256];
        for row in 8..16 {
            for col in 0..16 {
                // The lower half of the frame looking at a floor 1.25 m below: z = 1.25 / slope.
                let sy = p.slope_y[row];
                depth[row * 16 + col] = 1.25 / -sy;
            }
        }
        p.project(&depth, &mut ego).unwrap();
        assert!(ego.obstacle.iter().all(|&v| v == 0));
        assert!(ego.explored.iter().any(|&v| v != 0));
        assert!(p.project(&[0.0; 3], &mut ego).unwrap_err().to_string().contains("3 values"));
    }

    #[test]
    fn closing_fills_one_cell_gaps_and_keeps_isolated_cells() {
        let n = EGO_SIZE;
        let mut plane = vec![0u8; n * n];
        let mut scratch = vec![0u8; n * n];
        // A row with a one-cell gap, and a lone cell: the gap closes, the lone cell stays.
        for c in 5..15 {
            if c != 10 {
                plane[3 * n + c] = 1;
            }
        }
        plane[20 * n + 20] = 1;
        close(&mut plane, &mut scratch);
        assert!((5..15).all(|c| plane[3 * n + c] == 1));
        assert_eq!(plane[20 * n + 20], 1);
        assert_eq!(plane.iter().filter(|&&v| v != 0).count(), 11);
    }
}
