//! The direct path from the source to each receiver, computed exactly with a visibility ray.

use super::config::SPEED_OF_SOUND_M_S;
use crate::math::Vec3;
use crate::scene::Scene;

/// Distances below this are clamped (a listener standing on the source), in metres.
pub const MIN_DISTANCE_M: f32 = 0.1;

/// Offset at both ends of the visibility segment, in metres (sources and ears near walls).
const VISIBILITY_EPSILON_M: f32 = 1e-3;

/// The direct sound at one receiver.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct DirectPath {
    /// Source–receiver distance in metres (at least [`MIN_DISTANCE_M`]).
    pub distance_m: f32,
    /// Unit vector from the receiver towards the source (the direction the sound comes from);
    /// zero when the receiver sits on the source.
    pub from: [f32; 3],
    /// Whether the segment between source and receiver is free of geometry.
    pub visible: bool,
}

impl DirectPath {
    /// Computes the direct path from `source` to `receiver` in `scene`.
    pub fn compute(scene: &Scene, source: Vec3, receiver: Vec3) -> DirectPath {
        let delta = source - receiver;
        let d = delta.length();
        let from = if d > 1e-6 { delta / d } else { Vec3::ZERO };
        let visible = !scene.rays.occluded(source, receiver, VISIBILITY_EPSILON_M);
        DirectPath { distance_m: d.max(MIN_DISTANCE_M), from: from.into(), visible }
    }

    /// Propagation delay `d / c` in seconds.
    pub fn delay_s(&self) -> f32 {
        self.distance_m / SPEED_OF_SOUND_M_S
    }

    /// Pressure gain `1/d` (0 when occluded).
    pub fn gain(&self) -> f32 {
        if self.visible {
            1.0 / self.distance_m
        } else {
            0.0
        }
    }
}
