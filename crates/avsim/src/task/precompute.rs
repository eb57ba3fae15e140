//! Work a [`World`] does for a whole scene or goal at once, in parallel: preparing a scene before
//! envs step in it, and every RIR of a goal for the peer reference benchmark.

use super::config::Sensor;
use super::world::World;
use crate::error::{Error, Result};
use crate::nav::Heading;
use rayon::prelude::*;

impl World {
    /// With [`EnvConfig::precompute`](super::EnvConfig::precompute) on, the first call for a scene
    /// traces the acoustic fields of its source pool and renders all its (node, heading) frames, in
    /// parallel over sources and poses; later calls return at once. Call it outside any parallel
    /// loop over envs (the batch does, before stepping), so no env waits on another's first visit.
    /// Each part is skipped when its cache could not hold it, and nothing it computes changes what
    /// an env observes.
    pub fn prepare_scene(&self, index: u32) -> Result<()> {
        if !self.config.precompute || !self.prepared.lock().insert(index) {
            return Ok(());
        }
        let assets = self.scene(index)?;
        let scenes = self.num_scenes().max(1);
        if self.hears() && assets.source_nodes.len() * scenes <= self.config.field_cache_entries {
            assets.source_nodes.par_iter().try_for_each(|&goal| self.goal(&assets, goal).map(drop))?;
        }
        let sees = self.sensors.iter().any(|s| matches!(s, Sensor::Depth | Sensor::Rgb));
        let poses = assets.nav.num_nodes() * 4;
        let frame_bytes = self.camera.num_pixels()
            * (4 * usize::from(self.sensors.contains(&Sensor::Depth))
                + 3 * usize::from(self.sensors.contains(&Sensor::Rgb)));
        let fits = poses * scenes <= self.config.frame_cache_frames
            && (poses * scenes).saturating_mul(frame_bytes) <= self.config.frame_cache_mb.saturating_mul(1 << 20);
        if sees && fits {
            self.camera.rays();
            (0..poses).into_par_iter().try_for_each(|p| {
                let heading = Heading::new((p % 4) as u8)?;
                self.frame(&assets, (p / 4) as u32, heading).map(drop)
            })?;
        }
        Ok(())
    }

    /// Every binaural RIR of the source above `goal` in scene `scene`: `(num_nodes, 4 headings,
    /// 2 ears, L)` float32 samples at the configured rate, each zero-padded to
    /// `L = max_duration_s · sample_rate` (what SoundSpaces stores on disk per source; used by the
    /// peer reference benchmark). Computed in parallel; needs an audio sensor.
    pub fn goal_rirs(&self, scene: u32, goal: u32) -> Result<(Vec<f32>, usize, usize)> {
        let assets = self.scene(scene)?;
        let goal_data = self.goal(&assets, goal)?;
        let field = goal_data.field.as_ref().ok_or_else(|| match self.soundspaces {
            Some(_) => Error::State("SoundSpaces data: RIRs are read from its files, not traced".into()),
            None => Error::State("no audio sensor is on".into()),
        })?;
        let sr = self.config.sample_rate;
        let len = self.rir_len();
        let nodes = assets.nav.num_nodes();
        let mut out = vec![0.0f32; nodes * 4 * 2 * len];
        out.par_chunks_mut(2 * len).enumerate().try_for_each(|(p, chunk)| -> Result<()> {
            let heading = Heading::new((p % 4) as u8)?;
            let rir = field.binaural_rir(p / 4, heading.yaw_deg(), sr)?;
            let (left, right) = chunk.split_at_mut(len);
            for (o, x) in left.iter_mut().zip(&rir.left).chain(right.iter_mut().zip(&rir.right)) {
                *o = *x;
            }
            Ok(())
        })?;
        Ok((out, nodes, len))
    }
}
