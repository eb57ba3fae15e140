//! The per-step audio of an env without a world: what `Percept` hears (a source segment convolved
//! with the RIR of the pose, then the spectrogram), from a sound and an RIR given directly. The
//! binding's `_native._testing.step_audio` / `step_audio_loop` run these, so tests and benchmarks
//! of the audio path call the simulator's own sequence of operations.

use crate::audio::convolve::{SegmentKey, SourceSpectrum, StepConvolver};
use crate::audio::Spectrogram;
use crate::Result;
use std::collections::HashMap;

/// Second `t` of the looped mono `sound` heard through the binaural RIR (`left`, `right`) at
/// `sample_rate_hz`: `2 × sample_rate_hz` samples, left ear first.
///
/// # Errors
/// A sample rate outside 8 kHz … 192 kHz, an empty RIR or channels of different lengths, an empty
/// or non-finite sound (each named by [`StepConvolver`]).
pub fn step_audio(sound: &[f32], left: &[f32], right: &[f32], t: u64, sample_rate_hz: u32) -> Result<Vec<f32>> {
    let mut convolver = StepConvolver::new(sample_rate_hz, left.len())?;
    let n = sample_rate_hz as usize;
    let mut out = vec![0.0; 2 * n];
    let (l, r) = out.split_at_mut(n);
    convolver.step(sound, left, right, t, l, r)?;
    Ok(out)
}

/// Runs steps `t = 0 … num_steps − 1` as an env at one pose does: the RIR's spectrum once, each
/// source segment's spectrum once (cached by its [`SegmentKey`], as the world caches it), then one
/// convolution and one spectrogram per step. Returns the last step's spectrogram and its shape
/// `(65, T, 2)` (zeros when `num_steps` is 0).
///
/// # Errors
/// Those of [`step_audio`].
pub fn step_audio_loop(
    sound: &[f32],
    left: &[f32],
    right: &[f32],
    num_steps: u64,
    sample_rate_hz: u32,
) -> Result<(Vec<f32>, (usize, usize, usize))> {
    let n = sample_rate_hz as usize;
    let mut convolver = StepConvolver::new(sample_rate_hz, left.len())?;
    let mut spectrogram = Spectrogram::new(sample_rate_hz, n)?;
    let rir = convolver.rir_spectrum(left, right)?;
    let mut sources: HashMap<SegmentKey, SourceSpectrum> = HashMap::new();
    let (mut l, mut r) = (vec![0.0; n], vec![0.0; n]);
    let mut out = vec![0.0; spectrogram.len()];
    for t in 0..num_steps {
        let key = convolver.segment_key(sound.len(), t);
        let source = match sources.entry(key) {
            std::collections::hash_map::Entry::Occupied(e) => e.into_mut(),
            std::collections::hash_map::Entry::Vacant(e) => e.insert(convolver.source_spectrum(sound, t)?),
        };
        convolver.render(source, &rir, &mut l, &mut r)?;
        spectrogram.compute(&l, &r, &mut out)?;
    }
    Ok((out, spectrogram.shape()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_loop_ends_on_the_spectrogram_of_its_last_step() {
        let rate = 8_000;
        let sound: Vec<f32> = (0..12_000).map(|i| ((i as f32) * 0.37).sin() * 0.5).collect();
        let (left, right) = ([1.0, 0.5, 0.25, 0.0], [0.0, 0.0, 1.0, 0.5]);
        let (last, shape) = step_audio_loop(&sound, &left, &right, 4, rate).unwrap();
        let second = step_audio(&sound, &left, &right, 3, rate).unwrap();
        let (l, r) = second.split_at(rate as usize);
        let (expected, expected_shape) = crate::audio::spectrogram(l, r, rate).unwrap();
        assert_eq!(shape, expected_shape);
        assert_eq!(last, expected);
        assert!(last.iter().any(|&x| x > 0.0));
    }
}
