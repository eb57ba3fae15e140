//! Room-acoustic measures for validation: Schroeder backward integration, reverberation time from
//! an impulse response, and the Sabine / Eyring formulas.

use crate::error::{Error, Result};

/// Schroeder energy decay curve of impulse response `h` in dB: `10·log10(∫ₜ^∞ h² / ∫₀^∞ h²)`
/// (0 dB at the first sample; −∞ dB past the last non-zero sample).
pub fn schroeder_decay_db(h: &[f32]) -> Vec<f32> {
    let mut acc = 0.0f64;
    let mut edc: Vec<f64> = h
        .iter()
        .rev()
        .map(|&x| {
            acc += x as f64 * x as f64;
            acc
        })
        .collect();
    edc.reverse();
    let total = edc.first().copied().unwrap_or(0.0).max(1e-300);
    edc.iter().map(|&e| (10.0 * (e / total).max(1e-300).log10()) as f32).collect()
}

/// Reverberation time in seconds from impulse response `h` at `sample_rate_hz`, by a least-squares
/// line through the Schroeder curve between −5 dB and `−5 − decay_db` dB, extrapolated to 60 dB
/// (`decay_db` = 30 gives T30, 20 gives T20). Errors if the curve never falls that far.
pub fn schroeder_rt60(h: &[f32], sample_rate_hz: u32, decay_db: f32) -> Result<f32> {
    if !(decay_db.is_finite() && (5.0..=60.0).contains(&decay_db)) {
        return Err(Error::invalid("decay_db", decay_db, "must lie in [5, 60] dB"));
    }
    if sample_rate_hz == 0 {
        return Err(Error::invalid("sample_rate_hz", 0, "must be positive"));
    }
    let edc = schroeder_decay_db(h);
    let (hi, lo) = (-5.0, -5.0 - decay_db);
    let start = edc.iter().position(|&d| d <= hi);
    let end = edc.iter().position(|&d| d <= lo);
    let (Some(start), Some(end)) = (start, end) else {
        return Err(Error::invalid(
            "h",
            format!("{} samples", h.len()),
            format!("the decay curve never falls {} dB below its start", 5.0 + decay_db),
        ));
    };
    if end <= start + 1 {
        return Err(Error::invalid("h", format!("{} samples", h.len()), "the decay is too fast to fit"));
    }
    let (mut sx, mut sy, mut sxx, mut sxy) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    let n = (end - start) as f64;
    for (i, &d) in edc[start..end].iter().enumerate() {
        let x = (start + i) as f64 / sample_rate_hz as f64;
        let y = d as f64;
        sx += x;
        sy += y;
        sxx += x * x;
        sxy += x * y;
    }
    let slope = (n * sxy - sx * sy) / (n * sxx - sx * sx);
    if slope.is_nan() || slope >= 0.0 {
        return Err(Error::invalid("h", format!("{} samples", h.len()), "the decay curve does not fall"));
    }
    Ok((-60.0 / slope) as f32)
}

/// Sabine's reverberation time in seconds: `0.161 V / (S α + 4 m V)`.
pub fn sabine_rt60(volume_m3: f32, surface_m2: f32, mean_absorption: f32, air_m: f32) -> f32 {
    0.161 * volume_m3 / (surface_m2 * mean_absorption + 4.0 * air_m * volume_m3)
}

/// Eyring's reverberation time in seconds: `0.161 V / (−S ln(1 − α) + 4 m V)`, `V` in m³, `S` in m²,
/// `α` the mean energy absorption coefficient, `m` the air energy attenuation in 1/m.
pub fn eyring_rt60(volume_m3: f32, surface_m2: f32, mean_absorption: f32, air_m: f32) -> f32 {
    let a = mean_absorption.clamp(0.0, 0.999_999);
    0.161 * volume_m3 / (-surface_m2 * (1.0 - a).ln() + 4.0 * air_m * volume_m3)
}

/// Eyring's reverberation time of a shoebox of `size` metres with uniform absorption.
pub fn shoebox_eyring_rt60(size: [f32; 3], absorption: f32, air_m: f32) -> f32 {
    let [x, y, z] = size;
    eyring_rt60(x * y * z, 2.0 * (x * y + y * z + x * z), absorption, air_m)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};

    /// An exponentially decaying noise with a known T60 gives that T60 back.
    #[test]
    fn schroeder_recovers_synthetic_decays() {
        let sr = 16_000;
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
        for &t60 in &[0.3f32, 0.8, 1.5] {
            let h: Vec<f32> = (0..(2.5 * t60 * sr as f32) as usize)
                .map(|i| {
                    let t = i as f32 / sr as f32;
                    (rng.random::<f32>() - 0.5) * 10f32.powf(-3.0 * t / t60)
                })
                .collect();
            for decay in [20.0, 30.0] {
                let est = schroeder_rt60(&h, sr, decay).unwrap();
                assert!((est / t60 - 1.0).abs() < 0.03, "T60 {t60}: T{decay} gives {est}");
            }
        }
        assert!(schroeder_rt60(&[1.0, 1.0, 1.0], sr, 30.0).is_err());
    }

    #[test]
    fn eyring_is_below_sabine_and_matches_a_hand_value() {
        let t = shoebox_eyring_rt60([5.0, 3.0, 4.0], 0.2, 0.0);
        // V = 60, S = 94: 0.161·60 / (94 · 0.2231) = 0.4606 s.
        assert!((t - 0.4606).abs() < 1e-3, "{t}");
        assert!(t < sabine_rt60(60.0, 94.0, 0.2, 0.0));
    }
}
