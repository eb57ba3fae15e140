//! The spherical-head model (Woodworth ITD, Brown–Duda head shadow) and binaural RIR synthesis from
//! an [`AcousticField`](super::AcousticField) receiver.
//!
//! Synthesis of one (receiver, heading, sample rate):
//! - **direct path** and **early part** (first `early_ms`) are built in the frequency domain over a
//!   short FFT: early arrivals (one per early bin × azimuth sector with energy, at a seeded time
//!   inside the bin, with a seeded sign) are written per band into sparse trains with the ear's
//!   ITD shift and head-shadow gain, transformed, weighted by the band masks and summed; the direct
//!   path is added analytically with its exact fractional delay per ear;
//! - **late part** is band noise from a shared bank shaped by the late envelope ([`super::late`]).
//!
//! Arrival times inside early bins and their signs depend on (seed, receiver) only, so headings of
//! one receiver hear the same reflections; the late noise offsets depend on (seed, receiver, yaw,
//! sample rate).

use super::bands;
use super::config::SPEED_OF_SOUND_M_S;
use super::field::AcousticField;
use super::late::{add_late, NoiseBank};
use crate::error::{Error, Result};
use crate::geometry::{BAND_CENTERS_HZ, NUM_BANDS};
use crate::math::Vec3;
use crate::seed::{mix, ACOUSTICS};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use realfft::num_complex::Complex;

/// Head radius of the spherical-head model, in metres.
pub const HEAD_RADIUS_M: f32 = 0.0875;

/// A two-channel room impulse response.
#[derive(Clone, Debug, PartialEq)]
pub struct BinauralRir {
    /// Sample rate in Hz.
    pub sample_rate_hz: u32,
    /// Left ear samples (pressure, direct path at 1 m has amplitude 1).
    pub left: Vec<f32>,
    /// Right ear samples.
    pub right: Vec<f32>,
}

impl BinauralRir {
    /// Length in seconds.
    pub fn duration_s(&self) -> f32 {
        self.left.len() as f32 / self.sample_rate_hz as f32
    }
}

/// Woodworth's interaural time difference in seconds for a lateral angle `theta_rad` in
/// `[−π/2, π/2]` (0 = median plane): `a/c · (θ + sin θ)`; ≈ 0.656 ms at 90°.
pub fn woodworth_itd_s(theta_rad: f32) -> f32 {
    let t = theta_rad.abs().min(std::f32::consts::FRAC_PI_2);
    HEAD_RADIUS_M / SPEED_OF_SOUND_M_S * (t + t.sin())
}

/// Brown–Duda head-shadow power gain `|H(f, θ)|²` at `f_hz` for an ear whose axis makes angle
/// `theta_rad` with the source direction (0 = source straight at the ear, π = opposite):
/// `H = (1 + jαω/2ω₀) / (1 + jω/2ω₀)`, `ω₀ = c/a`, `α(θ) = 1.05 + 0.95 cos(θ · 180°/150°)`.
pub fn head_shadow_power(theta_rad: f32, f_hz: f32) -> f32 {
    let theta_deg = theta_rad.to_degrees().clamp(0.0, 180.0);
    let alpha = 1.05 + 0.95 * (theta_deg / 150.0 * std::f32::consts::PI).cos();
    let x = std::f32::consts::TAU * f_hz / (2.0 * SPEED_OF_SOUND_M_S / HEAD_RADIUS_M);
    (1.0 + alpha * alpha * x * x) / (1.0 + x * x)
}

/// Listener axes for a yaw in degrees: (facing, left ear), horizontal unit vectors.
pub fn head_axes(yaw_deg: f32) -> (Vec3, Vec3) {
    let y = yaw_deg.to_radians();
    (Vec3::new(-y.sin(), 0.0, -y.cos()), Vec3::new(-y.cos(), 0.0, y.sin()))
}

/// Per-ear delay (s, relative to the head centre) and band amplitude gains for a sound from unit
/// direction `from` (zero = from everywhere/nowhere: no ITD, no shadow). Index 0 = left ear.
pub fn ear_response(from: Vec3, left_axis: Vec3) -> [(f32, [f32; NUM_BANDS]); 2] {
    if from.length_squared() < 1e-12 {
        return [(0.0, [1.0; NUM_BANDS]); 2];
    }
    let lateral = from.dot(left_axis).clamp(-1.0, 1.0); // sin of the lateral angle, + = left
    let theta = lateral.asin();
    let (near, far) = (-HEAD_RADIUS_M * theta.abs().sin() / SPEED_OF_SOUND_M_S, {
        let t = theta.abs();
        HEAD_RADIUS_M * t / SPEED_OF_SOUND_M_S
    });
    let angle_left = lateral.acos(); // angle between the left-ear axis and the source direction
    let angle_right = std::f32::consts::PI - angle_left;
    let gains = |angle: f32| BAND_CENTERS_HZ.map(|f| head_shadow_power(angle, f).sqrt());
    let (dl, dr) = if lateral >= 0.0 { (near, far) } else { (far, near) };
    [(dl, gains(angle_left)), (dr, gains(angle_right))]
}

/// Diffuse-field power gain of [`head_shadow_power`] per band: its mean over arrival directions
/// spread evenly in azimuth around the head (the early part's sector model; the ear–source angle is
/// then uniform on `[0, π]`), at the band centres of [`BAND_CENTERS_HZ`]. Dimensionless, ≈ 1 at
/// 125 Hz rising to ≈ 1.3 (+1.1 dB) at 8 kHz.
pub fn diffuse_head_power() -> [f32; NUM_BANDS] {
    static GAINS: std::sync::OnceLock<[f32; NUM_BANDS]> = std::sync::OnceLock::new();
    *GAINS.get_or_init(|| {
        const STEPS: usize = 720;
        BAND_CENTERS_HZ.map(|f| {
            let sum: f64 = (0..STEPS)
                .map(|i| head_shadow_power((i as f32 + 0.5) / STEPS as f32 * std::f32::consts::PI, f) as f64)
                .sum();
            (sum / STEPS as f64) as f32
        })
    })
}

impl AcousticField {
    /// Binaural RIR of receiver `receiver` for a listener facing `yaw_deg` (0 = −z, 90 = −x) at
    /// `sample_rate_hz` (8 kHz … 192 kHz). Deterministic in (seed, receiver, yaw, sample rate).
    /// Cost ≈ 0.1–0.3 ms at 16 kHz single-threaded (docs/BENCHMARKS.md "Acoustics").
    pub fn binaural_rir(&self, receiver: usize, yaw_deg: f32, sample_rate_hz: u32) -> Result<BinauralRir> {
        synthesize(self, receiver, yaw_deg, sample_rate_hz)
    }
}

/// Synthesises the binaural RIR of `field`'s receiver `receiver` for heading `yaw_deg`.
pub fn synthesize(field: &AcousticField, receiver: usize, yaw_deg: f32, sample_rate_hz: u32) -> Result<BinauralRir> {
    crate::audio::check_sample_rate_named("sample_rate_hz", sample_rate_hz)?;
    if !yaw_deg.is_finite() {
        return Err(Error::invalid("yaw_deg", yaw_deg, "must be finite degrees"));
    }
    let n_receivers = field.num_receivers();
    if receiver >= n_receivers {
        return Err(Error::invalid("receiver", receiver, format!("the field has {n_receivers} receivers")));
    }
    let config = field.config();
    let sr = sample_rate_hz as f32;
    let length = field.rir_samples(receiver, sample_rate_hz);
    let (_, left_axis) = head_axes(yaw_deg);
    let mut out = [vec![0.0f32; length], vec![0.0f32; length]];

    // Early section over a short FFT: the early part plus room for the band filters' ringing.
    let early_s = config.early_s();
    let ring = (0.04 * sr) as usize;
    let n = ((early_s * sr).ceil() as usize + 2 * ring).next_power_of_two();
    let bins = n / 2 + 1;
    let fft = bands::forward(n);
    let ifft = bands::inverse(n);
    let masks = bands::shared_masks(n, sample_rate_hz);
    let sectors = config.azimuth_sectors as usize;
    let num_early = config.num_early_bins();
    let bin_s = config.early_bin_ms / 1000.0;
    let early = field.early(receiver);
    let direct = field.direct(receiver);
    let direct_from = Vec3::from(direct.from);
    let direct_air = field.direct_air_gains(receiver);

    // Sector responses per ear.
    let sector_resp: Vec<[(f32, [f32; NUM_BANDS]); 2]> = (0..sectors)
        .map(|s| {
            let az = (s as f32 * 360.0 / sectors as f32).to_radians();
            ear_response(Vec3::new(-az.sin(), 0.0, -az.cos()), left_axis)
        })
        .collect();
    let direct_resp = ear_response(direct_from, left_axis);
    // Arrival jitter and signs from (seed, receiver): identical for every heading.
    let mut rng = ChaCha8Rng::seed_from_u64(mix(config.seed ^ 0xEA21_7A11, receiver as u64, ACOUSTICS));
    let jitter: Vec<(f32, f32)> = (0..num_early * sectors)
        .map(|_| (rng.random::<f32>(), if rng.random::<bool>() { 1.0 } else { -1.0 }))
        .collect();

    let mut trains = vec![vec![0.0f32; n]; NUM_BANDS];
    let mut spectrum = vec![Complex::new(0.0f32, 0.0); bins];
    let mut total = vec![Complex::new(0.0f32, 0.0); bins];
    let mut time = vec![0.0f32; n];
    for ear in 0..2 {
        for t in trains.iter_mut() {
            t.fill(0.0);
        }
        for bin in 0..num_early {
            for (s, resp) in sector_resp.iter().enumerate() {
                let e = &early[(bin * sectors + s) * NUM_BANDS..(bin * sectors + s + 1) * NUM_BANDS];
                if e.iter().all(|&x| x <= 0.0) {
                    continue;
                }
                let (u, sign) = jitter[bin * sectors + s];
                let (delay, gains) = resp[ear];
                // Nearest sample, not a linear-interpolation split: splitting an impulse over two
                // samples is a low-pass (−4.8 dB at Nyquist on average over the fraction) that made
                // the early part darker than the late noise. The time inside the bin is random anyway.
                let i0 = (((bin as f32 + u) * bin_s + delay).max(0.0) * sr).round() as usize;
                if i0 >= n {
                    continue;
                }
                for b in 0..NUM_BANDS {
                    trains[b][i0] += sign * e[b].max(0.0).sqrt() * gains[b];
                }
            }
        }
        total.fill(Complex::new(0.0, 0.0));
        for b in 0..NUM_BANDS {
            if trains[b].iter().all(|&x| x == 0.0) {
                continue;
            }
            time.copy_from_slice(&trains[b]);
            fft.process(&mut time, &mut spectrum).map_err(|e| Error::State(format!("FFT failed: {e}")))?;
            for ((t, s), m) in total.iter_mut().zip(&spectrum).zip(&masks[b]) {
                *t += *s * *m;
            }
        }
        // Direct path: exact fractional delay, band gains (1/d, air, head shadow) through the masks.
        if direct.visible {
            let (delay, shadow) = direct_resp[ear];
            let tau = ((direct.delay_s() + delay) * sr).max(0.0) as f64;
            let g: [f32; NUM_BANDS] = std::array::from_fn(|b| direct.gain() * direct_air[b] * shadow[b]);
            let (sin, cos) = (-std::f64::consts::TAU * tau / n as f64).sin_cos();
            let rotation = Complex::new(cos, sin);
            let mut phase = Complex::new(1.0f64, 0.0);
            for (k, t) in total.iter_mut().enumerate() {
                let w: f32 = (0..NUM_BANDS).map(|b| masks[b][k] * g[b]).sum();
                *t += Complex::new(w * phase.re as f32, w * phase.im as f32);
                phase *= rotation;
                if k % 256 == 255 {
                    phase /= phase.norm(); // keep |phase| = 1 against rounding drift
                }
            }
        }
        total[0].im = 0.0;
        if let Some(last) = total.last_mut() {
            last.im = 0.0;
        }
        ifft.process(&mut total, &mut time).map_err(|e| Error::State(format!("inverse FFT failed: {e}")))?;
        // Samples past n − ring hold the zero-phase filters' pre-ringing wrapped around: drop them.
        let keep = (n - ring).min(length);
        let scale = 1.0 / n as f32;
        for (o, t) in out[ear][..keep].iter_mut().zip(&time) {
            *o += t * scale;
        }
    }

    // Late part from the shared noise bank.
    let bank = NoiseBank::shared(sample_rate_hz, length);
    let mut rng = ChaCha8Rng::seed_from_u64(mix(
        mix(config.seed ^ 0x1A7E, receiver as u64, ACOUSTICS),
        (yaw_deg.to_bits() as u64) << 32 | sample_rate_hz as u64,
        ACOUSTICS,
    ));
    let left_offset = rng.random::<u64>() as usize & (bank.len - 1);
    let offsets = [left_offset, (left_offset + bank.len / 2) & (bank.len - 1)];
    let late_bin_s = config.late_bin_ms / 1000.0;
    // The late field arrives from all around: it carries the head model's diffuse-field power gain
    // per band (the same for both ears), as the early part carries it per sector.
    let diffuse = diffuse_head_power();
    let late: Vec<f32> =
        field.late(receiver).chunks_exact(NUM_BANDS).flat_map(|c| (0..NUM_BANDS).map(|b| c[b] * diffuse[b])).collect();
    for ear in 0..2 {
        add_late(&mut out[ear], &bank, &late, early_s, late_bin_s, offsets[ear]);
    }
    let [left, right] = out;
    Ok(BinauralRir { sample_rate_hz, left, right })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn woodworth_at_90_degrees_is_0_656_ms() {
        let itd = woodworth_itd_s(std::f32::consts::FRAC_PI_2);
        assert!((itd - 0.000_656).abs() < 5e-6, "{itd}");
        assert_eq!(woodworth_itd_s(0.0), 0.0);
    }

    #[test]
    fn head_shadow_boosts_the_near_ear_and_cuts_the_far_ear_at_high_frequency() {
        assert!((head_shadow_power(0.0, 10.0) - 1.0).abs() < 1e-3);
        assert!(head_shadow_power(0.0, 8000.0) > 3.0); // → +6 dB
        assert!(head_shadow_power(150f32.to_radians(), 8000.0) < 0.05); // → −20 dB
    }

    #[test]
    fn axes_follow_the_yaw_convention() {
        let (f, l) = head_axes(0.0);
        assert!((f - Vec3::NEG_Z).length() < 1e-6 && (l - Vec3::NEG_X).length() < 1e-6);
        let (f, l) = head_axes(90.0);
        assert!((f - Vec3::NEG_X).length() < 1e-6 && (l - Vec3::Z).length() < 1e-6);
        let [(dl, gl), (dr, gr)] = ear_response(Vec3::NEG_X, Vec3::NEG_X);
        assert!(dr - dl > 6.0e-4 && gl[6] > gr[6]);
    }
}
