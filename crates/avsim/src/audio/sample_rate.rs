//! The one sample-rate range of avsim (`docs/ARCHITECTURE.md`, "Conventions"): audio, acoustics
//! and the task all check rates here.

use crate::{Error, Result};

/// Lowest sample rate accepted anywhere in avsim (audio, acoustics, the task), Hz.
pub const MIN_SAMPLE_RATE_HZ: u32 = 8_000;
/// Highest sample rate accepted anywhere in avsim, Hz.
pub const MAX_SAMPLE_RATE_HZ: u32 = 192_000;

/// Checks that `sample_rate_hz` lies in [`MIN_SAMPLE_RATE_HZ`, `MAX_SAMPLE_RATE_HZ`]; the error
/// names the value `sample_rate`.
pub fn check_sample_rate(sample_rate_hz: u32) -> Result<()> {
    check_sample_rate_named("sample_rate", sample_rate_hz)
}

/// The one sample-rate range check of avsim: [`check_sample_rate`] with the error naming the
/// value `name` (a config key, an argument).
pub fn check_sample_rate_named(name: &'static str, sample_rate_hz: u32) -> Result<()> {
    if (MIN_SAMPLE_RATE_HZ..=MAX_SAMPLE_RATE_HZ).contains(&sample_rate_hz) {
        Ok(())
    } else {
        Err(Error::invalid(
            name,
            sample_rate_hz,
            format!("must lie in [{MIN_SAMPLE_RATE_HZ}, {MAX_SAMPLE_RATE_HZ}] Hz"),
        ))
    }
}
