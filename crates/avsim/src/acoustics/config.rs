//! Quality and layout knobs of the acoustic simulation, with the two presets the environment uses.

use crate::error::{Error, Result};
use crate::geometry::NUM_BANDS;

/// Speed of sound in air at 20 °C, in m/s.
pub const SPEED_OF_SOUND_M_S: f32 = 343.0;

/// Air absorption per octave band (ISO 9613-1 at 20 °C, 50 % relative humidity) as an energy
/// attenuation coefficient `m` in 1/m: energy falls as `exp(-m · distance)`. From the standard's
/// 0.44, 1.3, 2.7, 4.7, 9.9, 29.7, 106 dB/km divided by 10·log10(e)·1000.
pub const AIR_ABSORPTION_PER_M: [f32; NUM_BANDS] =
    [0.000_101, 0.000_299, 0.000_622, 0.001_082, 0.002_280, 0.006_839, 0.024_407];

/// How an acoustic field is traced and stored. Times in milliseconds or seconds as named.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct AcousticConfig {
    /// Rays shot from the source (64 … 10⁷). Cost is linear in it; noise falls as 1/√rays.
    pub num_rays: u32,
    /// Highest reflection order followed per ray (1 … 10 000).
    pub max_order: u32,
    /// A ray stops once its strongest band has lost this many dB (10 … 200).
    pub energy_threshold_db: f32,
    /// Length of the direction-resolved early part in ms (1 … 200), typically 50.
    pub early_ms: f32,
    /// Time resolution of the early part in ms (0.1 … 10), typically 1.
    pub early_bin_ms: f32,
    /// Number of horizontal direction-of-arrival sectors of the early part (1 … 64), world-aligned:
    /// sector `k` is centred on azimuth `k · 360° / sectors` (azimuth 0 = from −z, 90 = from −x).
    pub azimuth_sectors: u32,
    /// Time resolution of the late part in ms (1 … 100), typically 10.
    pub late_bin_ms: f32,
    /// Longest impulse response in seconds (0.1 … 4): rays are followed this long; the synthesised
    /// RIR is cut where the traced energy has decayed by 60 dB, at most this long.
    pub max_duration_s: f32,
    /// Radius of the receiver spheres in metres (0.05 … 2).
    pub receiver_radius_m: f32,
    /// Whether air absorption ([`AIR_ABSORPTION_PER_M`]) is applied.
    pub air_absorption: bool,
    /// Seed of every random choice (ray jitter, scattering, late-reverb noise).
    pub seed: u64,
}

impl Default for AcousticConfig {
    fn default() -> Self {
        AcousticConfig::accurate()
    }
}

impl AcousticConfig {
    /// Validation quality: 20 000 rays, 0.3 m receivers, 2 s maximum length, −80 dB threshold.
    pub fn accurate() -> Self {
        AcousticConfig {
            num_rays: 20_000,
            max_order: 1000,
            energy_threshold_db: 80.0,
            early_ms: 50.0,
            early_bin_ms: 1.0,
            azimuth_sectors: 8,
            late_bin_ms: 10.0,
            max_duration_s: 2.0,
            receiver_radius_m: 0.3,
            air_absorption: true,
            seed: 0,
        }
    }

    /// Training quality, for tracing a new source on the fly: 2 000 rays, 0.5 m receivers,
    /// 1 s maximum length, −60 dB threshold. About 10× cheaper than [`AcousticConfig::accurate`];
    /// see docs/BENCHMARKS.md "Acoustics" for the fidelity it costs.
    pub fn fast() -> Self {
        AcousticConfig {
            num_rays: 2_000,
            max_order: 500,
            energy_threshold_db: 60.0,
            receiver_radius_m: 0.5,
            max_duration_s: 1.0,
            ..AcousticConfig::accurate()
        }
    }

    /// A preset by name: `"accurate"` or `"fast"`.
    pub fn preset(name: &str) -> Result<Self> {
        match name {
            "accurate" => Ok(Self::accurate()),
            "fast" => Ok(Self::fast()),
            _ => Err(Error::invalid("quality", format!("'{name}'"), "expected 'accurate' or 'fast'")),
        }
    }

    /// Checks every field's range; the error names the bad field and value.
    pub fn validate(&self) -> Result<()> {
        fn range(name: &'static str, v: f32, lo: f32, hi: f32) -> Result<()> {
            if v.is_finite() && (lo..=hi).contains(&v) {
                Ok(())
            } else {
                Err(Error::invalid(name, v, format!("must lie in [{lo}, {hi}]")))
            }
        }
        if !(64..=10_000_000).contains(&self.num_rays) {
            return Err(Error::invalid("num_rays", self.num_rays, "must lie in [64, 10000000]"));
        }
        if !(1..=10_000).contains(&self.max_order) {
            return Err(Error::invalid("max_order", self.max_order, "must lie in [1, 10000]"));
        }
        if !(1..=64).contains(&self.azimuth_sectors) {
            return Err(Error::invalid("azimuth_sectors", self.azimuth_sectors, "must lie in [1, 64]"));
        }
        range("energy_threshold_db", self.energy_threshold_db, 10.0, 200.0)?;
        range("early_ms", self.early_ms, 1.0, 200.0)?;
        range("early_bin_ms", self.early_bin_ms, 0.1, 10.0)?;
        range("late_bin_ms", self.late_bin_ms, 1.0, 100.0)?;
        range("max_duration_s", self.max_duration_s, 0.1, 4.0)?;
        range("receiver_radius_m", self.receiver_radius_m, 0.05, 2.0)?;
        if self.early_bin_ms > self.early_ms {
            return Err(Error::invalid("early_bin_ms", self.early_bin_ms, "must not exceed early_ms"));
        }
        if self.early_ms / 1000.0 >= self.max_duration_s {
            return Err(Error::invalid("early_ms", self.early_ms, "must be shorter than max_duration_s"));
        }
        Ok(())
    }

    /// Number of early time bins.
    pub fn num_early_bins(&self) -> usize {
        (self.early_ms / self.early_bin_ms).ceil() as usize
    }

    /// Number of late time bins (covering `early_ms … max_duration_s`).
    pub fn num_late_bins(&self) -> usize {
        ((self.max_duration_s * 1000.0 - self.early_ms) / self.late_bin_ms).ceil().max(1.0) as usize
    }

    /// Early part length in seconds, rounded to whole bins.
    pub fn early_s(&self) -> f32 {
        self.num_early_bins() as f32 * self.early_bin_ms / 1000.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn presets_validate_and_bad_values_are_named() {
        AcousticConfig::accurate().validate().unwrap();
        AcousticConfig::fast().validate().unwrap();
        let c = AcousticConfig { num_rays: 3, ..AcousticConfig::fast() };
        assert!(c.validate().unwrap_err().to_string().contains("num_rays = 3"));
        let c = AcousticConfig { receiver_radius_m: f32::NAN, ..AcousticConfig::fast() };
        assert!(c.validate().unwrap_err().to_string().contains("receiver_radius_m"));
        assert!(AcousticConfig::preset("best").unwrap_err().to_string().contains("'best'"));
    }
}
