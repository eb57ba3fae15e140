//! SoundSpaces' precomputed binaural RIRs, read as `SoundSpacesSim._compute_audiogoal` reads
//! them: a missing file or one without samples is silence (only graph-reachable pairs were
//! rendered); any other unreadable file is an error naming it.

use crate::audio::{load_wav_channels, save_wav_f32};
use crate::error::{Error, Result};
use std::path::Path;

/// A binaural RIR: left and right ear, samples at `sample_rate_hz`.
#[derive(Clone, Debug, PartialEq)]
pub struct BinauralRir {
    /// Left ear.
    pub left: Vec<f32>,
    /// Right ear.
    pub right: Vec<f32>,
}

/// Reads the RIR file `path`, which must be stereo, and its sample rate in Hz; `Ok(None)` for
/// silence (no file, or no samples).
pub fn read_rir(path: &Path) -> Result<Option<(BinauralRir, u32)>> {
    if !path.exists() {
        return Ok(None);
    }
    let (mut channels, rate) = load_wav_channels(path)?;
    if channels.len() != 2 {
        return Err(Error::format("binaural RIR", path, format!("has {} channels, expected 2", channels.len())));
    }
    let right = channels.pop().unwrap_or_default();
    let left = channels.pop().unwrap_or_default();
    if left.is_empty() {
        return Ok(None);
    }
    Ok(Some((BinauralRir { left, right }, rate)))
}

/// Writes a stereo 32-bit float WAV, as SoundSpaces' RIR files are.
pub fn write_rir(path: &Path, rir: &BinauralRir, sample_rate_hz: u32) -> Result<()> {
    save_wav_f32(path, &[&rir.left, &rir.right], sample_rate_hz)
}
