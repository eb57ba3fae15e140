//! Band-limited sample-rate conversion: exact rational polyphase resampling with a
//! Kaiser-windowed sinc (β = 8.6, ≈ 86 dB stop band, 32 zero crossings per side, cut-off at 90 %
//! of the lower Nyquist frequency). Samples outside the signal count as zeros.

/// Zero crossings of the sinc on each side of the kernel centre.
const ZERO_CROSSINGS: f64 = 32.0;
/// Kaiser window shape parameter (stop-band attenuation ≈ 86 dB).
const KAISER_BETA: f64 = 8.6;
/// Cut-off as a fraction of the lower of the two Nyquist frequencies.
const ROLLOFF: f64 = 0.9;
/// Above this many polyphase phases the kernel is evaluated on the fly instead of tabulated.
const MAX_TABLE_PHASES: usize = 4096;

fn gcd(a: u64, b: u64) -> u64 {
    if b == 0 {
        a
    } else {
        gcd(b, a % b)
    }
}

/// Modified Bessel function of the first kind, order 0 (power series).
fn bessel_i0(x: f64) -> f64 {
    let mut sum = 1.0;
    let mut term = 1.0;
    let q = x * x / 4.0;
    for k in 1..200 {
        term *= q / (k * k) as f64;
        sum += term;
        if term < sum * 1e-17 {
            break;
        }
    }
    sum
}

/// The low-pass kernel: cut-off `fc` (cycles per input sample), evaluated at offset `u` input
/// samples from its centre, with half-width `half` input samples.
fn kernel(u: f64, fc: f64, half: f64, i0_beta: f64) -> f64 {
    if u.abs() >= half {
        return 0.0;
    }
    let x = 2.0 * fc * u;
    let sinc = if x.abs() < 1e-12 { 1.0 } else { (std::f64::consts::PI * x).sin() / (std::f64::consts::PI * x) };
    let r = u / half;
    let window = bessel_i0(KAISER_BETA * (1.0 - r * r).max(0.0).sqrt()) / i0_beta;
    2.0 * fc * sinc * window
}

/// Resamples `samples` from `from_hz` to `to_hz` (both > 0). Output length
/// `ceil(len · to_hz / from_hz)`; returns a copy when the rates are equal.
pub fn resample(samples: &[f32], from_hz: u32, to_hz: u32) -> Vec<f32> {
    if from_hz == to_hz || samples.is_empty() || from_hz == 0 || to_hz == 0 {
        return samples.to_vec();
    }
    let g = gcd(from_hz as u64, to_hz as u64);
    let up = (to_hz as u64 / g) as usize;
    let down = (from_hz as u64 / g) as usize;
    let ratio = to_hz as f64 / from_hz as f64;
    let fc = 0.5 * ROLLOFF * ratio.min(1.0);
    let half = ZERO_CROSSINGS / (2.0 * fc);
    let taps_per_side = half.ceil() as isize;
    let width = (2 * taps_per_side + 1) as usize;
    let i0_beta = bessel_i0(KAISER_BETA);
    let out_len = (samples.len() as u64 * up as u64).div_ceil(down as u64) as usize;

    // Output m sits at input time m·down/up = base + phase/up. Tap j uses input base − taps + j.
    let phase_taps = |phase: usize, taps: &mut [f32]| {
        let frac = phase as f64 / up as f64;
        let mut sum = 0.0f64;
        for (j, t) in taps.iter_mut().enumerate() {
            let v = kernel(frac + taps_per_side as f64 - j as f64, fc, half, i0_beta);
            sum += v;
            *t = v as f32;
        }
        // Normalise each phase to unit DC gain (removes the pass-band ripple at DC).
        if sum.abs() > 1e-12 {
            let norm = (1.0 / sum) as f32;
            taps.iter_mut().for_each(|t| *t *= norm);
        }
    };
    let table: Option<Vec<f32>> = (up <= MAX_TABLE_PHASES).then(|| {
        let mut table = vec![0.0f32; up * width];
        for (phase, taps) in table.chunks_exact_mut(width).enumerate() {
            phase_taps(phase, taps);
        }
        table
    });
    let mut scratch = vec![0.0f32; width];
    let n = samples.len() as isize;
    let mut out = Vec::with_capacity(out_len);
    for m in 0..out_len {
        let pos = m as u64 * down as u64;
        let base = (pos / up as u64) as isize;
        let phase = (pos % up as u64) as usize;
        let taps: &[f32] = match &table {
            Some(t) => &t[phase * width..(phase + 1) * width],
            None => {
                phase_taps(phase, &mut scratch);
                &scratch
            }
        };
        let first = base - taps_per_side;
        let lo = (-first).clamp(0, width as isize) as usize;
        let hi = (n - first).clamp(0, width as isize) as usize;
        let mut acc = 0.0f32;
        if lo < hi {
            let x = &samples[(first + lo as isize) as usize..(first + hi as isize) as usize];
            for (&xi, &ti) in x.iter().zip(&taps[lo..hi]) {
                acc += xi * ti;
            }
        }
        out.push(acc);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn equal_rates_copy() {
        assert_eq!(resample(&[1.0, 2.0], 16_000, 16_000), vec![1.0, 2.0]);
    }

    #[test]
    fn lengths() {
        assert_eq!(resample(&[0.0; 441], 44_100, 16_000).len(), 160);
        assert_eq!(resample(&[0.0; 100], 8_000, 16_000).len(), 200);
    }

    #[test]
    fn bessel_known_value() {
        assert!((bessel_i0(1.0) - 1.266_065_877_752_008_4).abs() < 1e-12);
    }
}
