//! The acoustic field of one source: per receiver, the exact direct path, the early energy by time
//! bin × azimuth sector × band, and the late energy by coarse time bin × band.
//!
//! Memory per receiver (f32): `early_bins · sectors · 7 · 4` + `late_bins · 7 · 4` + 32 bytes —
//! with [`AcousticConfig::accurate`] (50 × 8 early, 195 late bins) 16.7 KB, with
//! [`AcousticConfig::fast`] (50 × 8, 95 late bins) 13.9 KB; an mp3d-size field of 1 500 receivers
//! stays under 26 MB. See [`AcousticField::bytes_per_receiver`].
//!
//! The field knows nothing of heads: [`super::binaural`] turns a receiver into two ears
//! ([`AcousticField::binaural_rir`] is defined there).

use super::config::{AcousticConfig, AIR_ABSORPTION_PER_M, SPEED_OF_SOUND_M_S};
use super::direct::DirectPath;
use super::tracer;
use crate::error::{Error, Result};
use crate::geometry::NUM_BANDS;
use crate::math::Vec3;
use crate::scene::Scene;
use parry3d::query::PointQuery;
use rayon::prelude::*;

/// Points may sit this far outside the mesh bounds (on a wall), in metres.
const BOUNDS_TOLERANCE_M: f32 = 1e-3;

/// Energy fields of one source at a set of receivers (see the module docs for the layout).
#[derive(Clone, Debug, PartialEq)]
pub struct AcousticField {
    pub(crate) config: AcousticConfig,
    pub(crate) source: Vec3,
    pub(crate) receivers: Vec<Vec3>,
    pub(crate) direct: Vec<DirectPath>,
    /// `[receiver][early_bin][sector][band]`, squared amplitude per bin, air absorption applied.
    pub(crate) early: Vec<f32>,
    /// `[receiver][late_bin][band]`.
    pub(crate) late: Vec<f32>,
    /// RIR length per receiver in seconds.
    pub(crate) length_s: Vec<f32>,
    /// Reflections followed by the tracer.
    pub(crate) reflections: u64,
}

fn check_point(name: &'static str, index: Option<usize>, p: Vec3, scene: &Scene) -> Result<()> {
    let label = match index {
        Some(i) => format!("#{i} ({}, {}, {})", p.x, p.y, p.z),
        None => format!("({}, {}, {})", p.x, p.y, p.z),
    };
    if !p.is_finite() {
        return Err(Error::invalid(name, label, "coordinates must be finite metres"));
    }
    let b = scene.bounds;
    let t = Vec3::splat(BOUNDS_TOLERANCE_M);
    if !(p.cmpge(b.min - t).all() && p.cmple(b.max + t).all()) {
        return Err(Error::invalid(
            name,
            label,
            format!("lies outside the scene bounds {:?} … {:?}", b.min.to_array(), b.max.to_array()),
        ));
    }
    Ok(())
}

/// Rejects a source that sits on a surface (closer than 1 cm to a triangle) or inside a closed
/// solid (most probe rays hit the back of a triangle, by the mesh's winding: walls, furniture and
/// shoebox faces all face the free space; "most" rather than "all" because solids that touch share
/// coplanar faces, where either triangle may be reported). A mesh whose faces all point away from
/// the free space is rejected too: fix its winding.
fn check_source_free(scene: &Scene, source: Vec3) -> Result<()> {
    let label = || format!("({}, {}, {})", source.x, source.y, source.z);
    if scene.rays.trimesh().distance_to_local_point(source, false) < 0.01 {
        return Err(Error::invalid("source", label(), "lies on a surface (geometry within 1 cm)"));
    }
    let probes = 64;
    let mut inside = 0;
    for i in 0..probes {
        let y = 1.0 - (2 * i + 1) as f32 / probes as f32;
        let r = (1.0 - y * y).max(0.0).sqrt();
        let phi = 2.399_963_1 * i as f32;
        let dir = Vec3::new(r * phi.cos(), y, r * phi.sin());
        // The triangle's own (unflipped) normal says which side was hit; `RayHit::normal` faces
        // the origin whatever the winding.
        if let Some(hit) = scene.rays.cast(source, dir, 1.0e5) {
            let t = hit.triangle as usize;
            if t < scene.mesh.triangles.len() && scene.mesh.triangle_normal(t).dot(dir) > 0.0 {
                inside += 1;
            }
        }
    }
    if 2 * inside > probes {
        return Err(Error::invalid(
            "source",
            label(),
            format!("lies inside geometry ({inside} of {probes} probe rays hit the back of a surface)"),
        ));
    }
    Ok(())
}

impl AcousticField {
    /// Traces the field of `source` at every receiver in one pass (see [`super::tracer`]).
    ///
    /// Errors: invalid config; empty receiver list; a NaN point or one outside the scene bounds; a
    /// source on a surface or inside geometry. Each names the value.
    /// Cost: about `num_rays × reflections per ray` ray casts plus the receiver walk; a 150 m²
    /// scene with 600 receivers takes ≈ 0.1–0.2 s with [`AcousticConfig::fast`] on 2 cores
    /// (docs/BENCHMARKS.md "Acoustics").
    pub fn trace(scene: &Scene, source: Vec3, receivers: &[Vec3], config: &AcousticConfig) -> Result<AcousticField> {
        config.validate()?;
        check_point("source", None, source, scene)?;
        if receivers.is_empty() {
            return Err(Error::invalid("receivers", "[]", "need at least one receiver position"));
        }
        for (i, &p) in receivers.iter().enumerate() {
            check_point("receiver", Some(i), p, scene)?;
        }
        check_source_free(scene, source)?;
        let direct: Vec<DirectPath> = receivers.par_iter().map(|&r| DirectPath::compute(scene, source, r)).collect();
        let traced = tracer::trace(scene, source, receivers, config);
        let mut field = AcousticField {
            config: config.clone(),
            source,
            receivers: receivers.to_vec(),
            direct,
            early: traced.early,
            late: traced.late,
            length_s: Vec::new(),
            reflections: traced.reflections,
        };
        field.apply_air_absorption();
        field.length_s = (0..receivers.len()).map(|i| field.decay_length_s(i)).collect();
        Ok(field)
    }

    /// Multiplies each bin by `exp(−m_band · c · t_bin_centre)` (air absorption depends only on path length).
    fn apply_air_absorption(&mut self) {
        if !self.config.air_absorption {
            return;
        }
        let (ne, nl, s) =
            (self.config.num_early_bins(), self.config.num_late_bins(), self.config.azimuth_sectors as usize);
        let eb = self.config.early_bin_ms / 1000.0;
        let lb = self.config.late_bin_ms / 1000.0;
        let early_s = self.config.early_s();
        let factor = |t: f32| AIR_ABSORPTION_PER_M.map(|m| (-m * SPEED_OF_SOUND_M_S * t).exp());
        let early_f: Vec<[f32; NUM_BANDS]> = (0..ne).map(|j| factor((j as f32 + 0.5) * eb)).collect();
        let late_f: Vec<[f32; NUM_BANDS]> = (0..nl).map(|j| factor(early_s + (j as f32 + 0.5) * lb)).collect();
        for (i, chunk) in self.early.chunks_exact_mut(NUM_BANDS).enumerate() {
            let f = &early_f[(i / s) % ne];
            chunk.iter_mut().zip(f).for_each(|(e, f)| *e *= f);
        }
        for (i, chunk) in self.late.chunks_exact_mut(NUM_BANDS).enumerate() {
            let f = &late_f[i % nl];
            chunk.iter_mut().zip(f).for_each(|(e, f)| *e *= f);
        }
    }

    /// Time at which the broadband energy decay curve (backward integral) of receiver `i` has
    /// fallen by 60 dB, rounded up to a late bin, at most `max_duration_s`.
    fn decay_length_s(&self, i: usize) -> f32 {
        let direct = self.direct[i].gain() as f64 * self.direct[i].gain() as f64 * NUM_BANDS as f64;
        let early: f64 = self.early(i).iter().map(|&e| e as f64).sum();
        let per_bin: Vec<f64> =
            self.late(i).chunks_exact(NUM_BANDS).map(|c| c.iter().map(|&e| e as f64).sum()).collect();
        // Suffix sums: energy still to come after each late bin.
        let mut after = vec![0.0f64; per_bin.len()];
        let mut acc = 0.0;
        for j in (0..per_bin.len()).rev() {
            after[j] = acc;
            acc += per_bin[j];
        }
        let total = direct + early + acc;
        let lb = self.config.late_bin_ms / 1000.0;
        match after.iter().position(|&a| a <= total * 1e-6) {
            Some(j) => (self.config.early_s() + (j + 1) as f32 * lb).min(self.config.max_duration_s),
            None => self.config.max_duration_s,
        }
    }

    /// The configuration the field was traced with.
    pub fn config(&self) -> &AcousticConfig {
        &self.config
    }

    /// Source position in metres.
    pub fn source(&self) -> Vec3 {
        self.source
    }

    /// Receiver positions in metres.
    pub fn receivers(&self) -> &[Vec3] {
        &self.receivers
    }

    /// Number of receivers.
    pub fn num_receivers(&self) -> usize {
        self.receivers.len()
    }

    /// Reflections the tracer followed in total.
    pub fn reflections(&self) -> u64 {
        self.reflections
    }

    /// Direct path of receiver `i` (panics if `i` is out of range: callers check `num_receivers`).
    pub fn direct(&self, i: usize) -> &DirectPath {
        &self.direct[i]
    }

    /// Early energies of receiver `i`: `[early_bin][sector][band]`, squared amplitude per bin.
    pub fn early(&self, i: usize) -> &[f32] {
        let n = self.config.num_early_bins() * self.config.azimuth_sectors as usize * NUM_BANDS;
        &self.early[i * n..(i + 1) * n]
    }

    /// Late energies of receiver `i`: `[late_bin][band]`, squared amplitude per bin.
    pub fn late(&self, i: usize) -> &[f32] {
        let n = self.config.num_late_bins() * NUM_BANDS;
        &self.late[i * n..(i + 1) * n]
    }

    /// Air-absorption amplitude gain of the direct path of receiver `i`, per band.
    pub fn direct_air_gains(&self, i: usize) -> [f32; NUM_BANDS] {
        if !self.config.air_absorption {
            return [1.0; NUM_BANDS];
        }
        let d = self.direct[i].distance_m;
        AIR_ABSORPTION_PER_M.map(|m| (-0.5 * m * d).exp())
    }

    /// Length of receiver `i`'s impulse response in seconds.
    pub fn rir_length_s(&self, i: usize) -> f32 {
        self.length_s[i]
    }

    /// Length of receiver `i`'s impulse response in samples at `sample_rate_hz` (at least 1): what
    /// [`AcousticField::binaural_rir`] synthesises.
    pub fn rir_samples(&self, i: usize, sample_rate_hz: u32) -> usize {
        ((self.length_s[i] * sample_rate_hz as f32).ceil() as usize).max(1)
    }

    /// The longest [`AcousticField::rir_samples`] over all receivers (1 for a field without any).
    pub fn longest_rir_samples(&self, sample_rate_hz: u32) -> usize {
        (0..self.num_receivers()).map(|i| self.rir_samples(i, sample_rate_hz)).max().unwrap_or(1)
    }

    /// Reflected (early + late) energy of receiver `i` per band, squared amplitude.
    pub fn reflected_energy(&self, i: usize) -> [f32; NUM_BANDS] {
        let mut e = [0.0; NUM_BANDS];
        for c in self.early(i).chunks_exact(NUM_BANDS).chain(self.late(i).chunks_exact(NUM_BANDS)) {
            e.iter_mut().zip(c).for_each(|(a, b)| *a += b);
        }
        e
    }

    /// Direct-to-reverberant ratio of receiver `i` in band `band`, in dB (−∞ when occluded).
    pub fn direct_to_reverberant_db(&self, i: usize, band: usize) -> f32 {
        let b = band.min(NUM_BANDS - 1);
        let d = (self.direct[i].gain() * self.direct_air_gains(i)[b]).powi(2);
        10.0 * (d / self.reflected_energy(i)[b].max(1e-30)).log10()
    }

    /// Bytes of per-receiver state with this config (energies, direct path, length, position).
    pub fn bytes_per_receiver(config: &AcousticConfig) -> usize {
        let early = config.num_early_bins() * config.azimuth_sectors as usize * NUM_BANDS;
        let late = config.num_late_bins() * NUM_BANDS;
        (early + late) * 4 + std::mem::size_of::<DirectPath>() + 4 + std::mem::size_of::<Vec3>()
    }

    /// Heap bytes held by the field.
    pub fn bytes(&self) -> usize {
        (self.early.len() + self.late.len() + self.length_s.len()) * 4
            + self.direct.len() * std::mem::size_of::<DirectPath>()
            + self.receivers.len() * std::mem::size_of::<Vec3>()
            + std::mem::size_of::<Self>()
    }
}
