//! The acoustic benchmark's measurements of one traced field (`_native._testing.acoustic_field_stats`):
//! trace and synthesis times, memory, direct-to-reverberant ratios and reverberation times.

use crate::acoustics::{bands, metrics, AcousticConfig, AcousticField, BinauralRir};
use crate::geometry::BAND_1KHZ;
use crate::math::Vec3;
use crate::scene::Scene;
use crate::{Error, Result};
use std::time::Instant;

/// What [`field_stats`] measures.
#[derive(Debug)]
pub struct FieldStats {
    /// The traced field.
    pub field: AcousticField,
    /// Wall time of the trace, seconds.
    pub trace_s: f64,
    /// Mean wall time of one binaural synthesis over every receiver and yaw, seconds.
    pub synth_s: f64,
    /// Receiver 0's RIR at the first yaw.
    pub rir0: BinauralRir,
    /// Direct-to-reverberant ratio of every receiver in the 1 kHz band, dB.
    pub drr_db: Vec<f32>,
    /// Schroeder T30 of the left ear's 1 kHz band at the first yaw, seconds, for the first
    /// `rt60_receivers` receivers (NaN where the decay is too short to fit).
    pub rt60_1khz_s: Vec<f32>,
}

/// Traces `source` to every receiver (metres), then synthesises every receiver at each of
/// `yaws_deg` at `sample_rate_hz`, timing both.
///
/// # Errors
/// An empty `yaws_deg`, and those of [`AcousticField::trace`] and [`AcousticField::binaural_rir`].
pub fn field_stats(
    scene: &Scene,
    source: Vec3,
    receivers: &[Vec3],
    config: &AcousticConfig,
    yaws_deg: &[f32],
    sample_rate_hz: u32,
    rt60_receivers: usize,
) -> Result<FieldStats> {
    let Some(&first_yaw) = yaws_deg.first() else {
        return Err(Error::invalid("yaws", "[]", "need at least one heading"));
    };
    let t0 = Instant::now();
    let field = AcousticField::trace(scene, source, receivers, config)?;
    let trace_s = t0.elapsed().as_secs_f64();
    let rir0 = field.binaural_rir(0, first_yaw, sample_rate_hz)?;
    let t1 = Instant::now();
    for i in 0..field.num_receivers() {
        for &yaw in yaws_deg {
            std::hint::black_box(field.binaural_rir(i, yaw, sample_rate_hz)?);
        }
    }
    let synth_s = t1.elapsed().as_secs_f64() / (field.num_receivers() * yaws_deg.len()) as f64;
    let mut rt60_1khz_s = Vec::new();
    for i in 0..rt60_receivers.min(field.num_receivers()) {
        let left = field.binaural_rir(i, first_yaw, sample_rate_hz)?.left;
        let band = bands::band_filter(&left, sample_rate_hz, BAND_1KHZ);
        rt60_1khz_s.push(metrics::schroeder_rt60(&band, sample_rate_hz, 30.0).unwrap_or(f32::NAN));
    }
    let drr_db = (0..field.num_receivers()).map(|i| field.direct_to_reverberant_db(i, BAND_1KHZ)).collect();
    Ok(FieldStats { field, trace_s, synth_s, rir0, drr_db, rt60_1khz_s })
}
