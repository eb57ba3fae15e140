//! The acoustic map: the audio intensity heard at each visited node, one cell per node, with
//! AV-WaN's default `average_intensity` encoding (`ss_baselines/av_wan/config/default.py`,
//! `ACOUSTIC_MAP`; `Mapper.update` in `models/mapper.py`): a cell's first visit stores the
//! intensity, each later visit averages it with the stored value half and half. The observation is
//! the 20 × 20 egocentric crop (`Mapper.get_egocentric_acoustic_map`).

use super::frame::MapPose;

/// Samples after the onset that [`intensity`] averages (`Intensity.get_observation` in
/// `ss_baselines/av_wan/avwan_sensors.py`: `num_frame = 150`).
pub const INTENSITY_SAMPLES: usize = 150;

/// AV-WaN's intensity of a binaural second (`Intensity.get_observation`): the onset is the first
/// sample above a tenth of the largest sample of either ear (the earlier of the two ears; 0 when
/// none is); the intensity is the mean square of both ears over the 150 samples from there.
pub fn intensity(left: &[f32], right: &[f32]) -> f32 {
    let max = left.iter().chain(right).fold(f32::NEG_INFINITY, |m, &x| m.max(x));
    let threshold = 0.1 * max;
    let onset = |ear: &[f32]| ear.iter().position(|&x| x > threshold).unwrap_or(0);
    let start = onset(left).min(onset(right));
    let (mut sum, mut count) = (0.0f64, 0usize);
    for ear in [left, right] {
        let window = ear.get(start..).unwrap_or(&[]);
        for &x in window.iter().take(INTENSITY_SAMPLES) {
            sum += f64::from(x) * f64::from(x);
            count += 1;
        }
    }
    if count == 0 {
        0.0
    } else {
        (sum / count as f64) as f32
    }
}

/// A square map of `size × size` cells, one per navigation node.
#[derive(Clone, Debug, PartialEq)]
pub struct AcousticMap {
    size: usize,
    stride: usize,
    cells: Vec<f32>,
}

impl AcousticMap {
    /// An empty map of `size × size` cells, each `stride` geometric-map cells wide.
    pub fn new(size: usize, stride: usize) -> AcousticMap {
        AcousticMap { size, stride: stride.max(1), cells: vec![0.0; size * size] }
    }

    /// Forgets everything (a new episode).
    pub fn clear(&mut self) {
        self.cells.fill(0.0);
    }

    fn index(&self, row: i32, col: i32) -> Option<usize> {
        let n = self.size as i32;
        ((0..n).contains(&row) && (0..n).contains(&col)).then(|| row as usize * self.size + col as usize)
    }

    /// The cell of the node under the geometric-map cell (row, col).
    fn cell_of(&self, row: i32, col: i32) -> (i32, i32) {
        let s = self.stride as i32;
        (row.div_euclid(s), col.div_euclid(s))
    }

    /// The stored intensity of the cell (0 if never visited or outside the map).
    pub fn get(&self, row: i32, col: i32) -> f32 {
        self.index(row, col).map_or(0.0, |i| self.cells[i])
    }

    /// Records `intensity` heard at `pose` (average_intensity: a zero cell takes the value, a
    /// visited one becomes the mean of the two).
    pub fn update(&mut self, pose: MapPose, intensity: f32) {
        let (row, col) = self.cell_of(pose.row, pose.col);
        if let Some(i) = self.index(row, col) {
            let old = self.cells[i];
            self.cells[i] = if old == 0.0 { intensity } else { 0.5 * intensity + 0.5 * old };
        }
    }

    /// Writes the egocentric crop of `crop × crop` cells (× 1 channel) around `pose` into `out`:
    /// the agent's node at (`crop / 2`, `crop / 2`) facing row 0, cells beyond the map 0.
    pub fn write_egocentric(&self, pose: MapPose, crop: usize, out: &mut [f32]) {
        let (row0, col0) = self.cell_of(pose.row, pose.col);
        let here = MapPose { row: row0, col: col0, turns: pose.turns };
        let (_, r) = here.axes();
        let half = (crop / 2) as i32;
        for (i, line) in out.chunks_exact_mut(crop).enumerate().take(crop) {
            let (mut row, mut col) = here.ego_to_map(half - i as i32, -half);
            for o in line {
                *o = self.get(row, col);
                row += r[0];
                col += r[1];
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn intensity_is_the_mean_square_after_the_onset() {
        let mut left = vec![0.0f32; 1000];
        let mut right = vec![0.0f32; 1000];
        // Onset at 100 in the right ear (left's first loud sample is later), 2.0 peak.
        right[100] = 2.0;
        left[120] = 1.0;
        right[260] = 5.0; // beyond the window of 150 from 100, but sets the threshold: 0.5.
        let expect = (4.0 + 1.0) / 300.0;
        assert!((intensity(&left, &right) - expect).abs() < 1e-7, "{}", intensity(&left, &right));
        // Silence: onset 0, intensity 0.
        assert_eq!(intensity(&[0.0; 10], &[0.0; 10]), 0.0);
    }

    #[test]
    fn visits_average_half_and_half_and_the_crop_turns_with_the_agent() {
        let mut map = AcousticMap::new(100, 5);
        let pose = MapPose { row: 250, col: 250, turns: 0 };
        map.update(pose, 4.0);
        map.update(pose, 2.0);
        assert_eq!(map.get(50, 50), 3.0);
        // A node one step ahead (row 245) heard 1.0; facing right (turns 1), it is on the left.
        map.update(MapPose { row: 245, ..pose }, 1.0);
        let mut out = vec![0.0f32; 400];
        map.write_egocentric(pose, 20, &mut out);
        assert_eq!((out[10 * 20 + 10], out[9 * 20 + 10]), (3.0, 1.0));
        map.write_egocentric(MapPose { turns: 1, ..pose }, 20, &mut out);
        assert_eq!((out[10 * 20 + 10], out[10 * 20 + 9]), (3.0, 1.0));
        assert_eq!(out.iter().filter(|&&v| v != 0.0).count(), 2);
    }
}
