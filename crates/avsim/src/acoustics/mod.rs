//! Geometric room acoustics: source-centric tracing, energy fields, binaural synthesis.
//!
//! - [`AcousticConfig`] — quality knobs and the `fast()` / `accurate()` presets;
//! - [`AcousticField::trace`] — one source → energy fields at every receiver in one pass;
//! - [`AcousticField::binaural_rir`] — (receiver, heading, sample rate) → [`BinauralRir`];
//! - [`metrics`] — Schroeder decay, RT60 and Eyring's formula for validation.

pub mod bands;
pub mod binaural;
pub mod config;
pub mod direct;
pub mod field;
pub mod late;
pub mod metrics;
pub mod receivers;
pub mod store;
pub mod tracer;

pub use binaural::BinauralRir;
pub use config::AcousticConfig;
pub use direct::DirectPath;
pub use field::AcousticField;
pub use store::FieldStore;

use crate::error::Result;
use crate::math::Vec3;
use crate::scene::Scene;

/// Binaural RIR for one listener at `receiver` (ear height, metres) facing `yaw_deg`, from a source
/// at `source`: traces a field with the single receiver, then synthesises it.
pub fn binaural_rir(
    scene: &Scene,
    source: Vec3,
    receiver: Vec3,
    yaw_deg: f32,
    sample_rate_hz: u32,
    config: &AcousticConfig,
) -> Result<BinauralRir> {
    crate::audio::check_sample_rate_named("sample_rate_hz", sample_rate_hz)?;
    if !yaw_deg.is_finite() {
        return Err(crate::Error::invalid("yaw_deg", yaw_deg, "must be finite degrees"));
    }
    AcousticField::trace(scene, source, &[receiver], config)?.binaural_rir(0, yaw_deg, sample_rate_hz)
}
