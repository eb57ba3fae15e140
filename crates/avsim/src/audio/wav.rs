//! WAV loading (via `hound`): PCM 8/16/24/32-bit integer and 32-bit float, any number of
//! channels (mixed down to mono by averaging), any sample rate.

use crate::{Error, Result};
use std::path::Path;

/// Loads a WAV file as mono samples in [−1, 1] and its sample rate in Hz.
///
/// Errors: [`Error::Io`] when the file cannot be opened, [`Error::Format`] (naming the file) when
/// it is empty, truncated, not a WAV file or holds an unsupported sample format or non-finite
/// values, [`Error::InvalidArgument`] when it holds no samples.
pub fn load_wav(path: impl AsRef<Path>) -> Result<(Vec<f32>, u32)> {
    let path = path.as_ref();
    let file = std::fs::File::open(path).map_err(|e| Error::io(path, e))?;
    read_wav(std::io::BufReader::new(file), path)
}

/// Decodes the WAV file `bytes` (read from `path`, which names it in errors) as [`load_wav`] does.
pub fn parse_wav(bytes: &[u8], path: &Path) -> Result<(Vec<f32>, u32)> {
    read_wav(std::io::Cursor::new(bytes), path)
}

/// Loads a WAV file keeping its channels: one `Vec` per channel (left first for stereo) and the
/// sample rate in Hz. Errors as [`load_wav`], except that a file without samples gives empty
/// channels.
pub fn load_wav_channels(path: impl AsRef<Path>) -> Result<(Vec<Vec<f32>>, u32)> {
    let path = path.as_ref();
    let file = std::fs::File::open(path).map_err(|e| Error::io(path, e))?;
    let (interleaved, channels, rate) = decode(std::io::BufReader::new(file), path)?;
    let split = (0..channels).map(|c| interleaved.iter().skip(c).step_by(channels).copied().collect()).collect();
    Ok((split, rate))
}

fn read_wav<R: std::io::Read>(source: R, path: &Path) -> Result<(Vec<f32>, u32)> {
    let (interleaved, channels, rate) = decode(source, path)?;
    let mono: Vec<f32> = if channels == 1 {
        interleaved
    } else {
        let scale = 1.0 / channels as f32;
        interleaved.chunks_exact(channels).map(|frame| frame.iter().sum::<f32>() * scale).collect()
    };
    if mono.is_empty() {
        return Err(Error::invalid("wav file", path.display(), "the file holds no samples"));
    }
    Ok((mono, rate))
}

/// Interleaved samples in [−1, 1], channel count and sample rate of a WAV stream.
fn decode<R: std::io::Read>(source: R, path: &Path) -> Result<(Vec<f32>, usize, u32)> {
    let bad = |message: String| Error::format("WAV", path, message);
    let reader = hound::WavReader::new(source).map_err(|e| bad(e.to_string()))?;
    let spec = reader.spec();
    let channels = spec.channels as usize;
    if channels == 0 {
        return Err(bad("the header declares 0 channels".into()));
    }
    if spec.sample_rate == 0 {
        return Err(bad("the header declares a sample rate of 0 Hz".into()));
    }
    let truncated = |e: hound::Error| bad(format!("cannot read the samples (truncated file?): {e}"));
    let interleaved: Vec<f32> = match (spec.sample_format, spec.bits_per_sample) {
        (hound::SampleFormat::Float, 32) => {
            reader.into_samples::<f32>().collect::<std::result::Result<_, _>>().map_err(truncated)?
        }
        (hound::SampleFormat::Int, bits @ (8 | 16 | 24 | 32)) => {
            let scale = 1.0 / (1u64 << (bits - 1)) as f64;
            reader
                .into_samples::<i32>()
                .map(|s| s.map(|v| (v as f64 * scale) as f32))
                .collect::<std::result::Result<_, _>>()
                .map_err(truncated)?
        }
        (format, bits) => return Err(bad(format!("unsupported sample format {format:?} with {bits} bits"))),
    };
    if let Some(i) = interleaved.iter().position(|v| !v.is_finite()) {
        return Err(bad(format!("sample {i} is not finite ({})", interleaved[i])));
    }
    let frames = interleaved.len() / channels;
    let mut interleaved = interleaved;
    interleaved.truncate(frames * channels);
    Ok((interleaved, channels, spec.sample_rate))
}

/// Writes `channels` (equal lengths; left first for stereo) as a 32-bit float WAV at
/// `sample_rate_hz`, interleaved. Errors name the file.
pub fn save_wav_f32(path: &Path, channels: &[&[f32]], sample_rate_hz: u32) -> Result<()> {
    let frames = channels.first().map_or(0, |c| c.len());
    if channels.is_empty() || channels.iter().any(|c| c.len() != frames) {
        return Err(Error::invalid("channels", channels.len(), "need at least one channel, all of equal length"));
    }
    let spec = hound::WavSpec {
        channels: channels.len() as u16,
        sample_rate: sample_rate_hz,
        bits_per_sample: 32,
        sample_format: hound::SampleFormat::Float,
    };
    let io = |e: hound::Error| match e {
        hound::Error::IoError(e) => Error::io(path, e),
        other => Error::format("WAV", path, other.to_string()),
    };
    let mut writer = hound::WavWriter::create(path, spec).map_err(io)?;
    for i in 0..frames {
        for channel in channels {
            writer.write_sample(channel[i]).map_err(io)?;
        }
    }
    writer.finalize().map_err(io)
}
