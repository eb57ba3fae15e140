//! Training-time sound colouring: each episode hears its sound at its own level and spectral tilt,
//! as a recording of the same thing made with another microphone at another distance would be.
//!
//! The colour is a linear, time-invariant filter on the source, so it commutes with the room's
//! impulse response: it is applied to the product of the cached source and RIR spectra as one
//! gain per frequency bin ([`SoundColour::bin_gains`]), and the caches stay shared between envs.
//! A zero-phase gain would be a two-sided filter, whose half before time 0 needs the source's
//! future beyond the segment a step convolves, and the circular product would wrap it into the
//! rendered second's last milliseconds (an error as loud as the sound there at a 100 Hz corner,
//! −25 dB at −3 dB/octave). So a tilt or a low-pass is delayed by [`COLOUR_DELAY_S`]: its impulse
//! response then lies (almost) wholly after time 0, and what it reaches before the segment is the
//! RIR's decayed end.

use crate::error::{Error, Result};
use rand::{Rng, RngExt};
use realfft::num_complex::Complex;

/// The frequency at which a tilt leaves the level unchanged, Hz.
pub const TILT_PIVOT_HZ: f32 = 1000.0;

/// Below this frequency the tilt holds its gain, Hz (the octave bands' lowest, 125 Hz, so DC and
/// the lowest bins are not boosted without bound by a falling tilt).
pub const TILT_FLOOR_HZ: f32 = 125.0;

/// The largest half-range of the level jitter, dB.
pub const MAX_LEVEL_JITTER_DB: f32 = 30.0;

/// The largest half-range of the tilt jitter, dB per octave.
pub const MAX_TILT_JITTER_DB_PER_OCTAVE: f32 = 12.0;

/// The top of the range low-pass corners are drawn from, Hz: a quarter of the draws at a lowest
/// corner of 1 kHz lie above 8 kHz, where a 16 kHz sound has nothing left to cut.
pub const LOWPASS_TOP_HZ: f32 = 16_000.0;

/// The lowest corner a low-pass may be drawn from, Hz.
pub const MIN_LOWPASS_HZ: f32 = 100.0;

/// The delay of a tilt or a low-pass, s (a pure level change is a pure gain, undelayed): long
/// enough for the filters' impulse responses to have died down before time 0 (the error against
/// the exact coloured loop, source at the listener: −86 dB at ±3 dB/octave, against −44 dB
/// undelayed; at a 100 Hz corner −52 dB over the second and −30 dB over its last 10 ms),
/// short against the RIR's decayed end that takes its place in each segment. A constant shift of a
/// looped sound, it changes no level and no spectrogram statistic.
pub const COLOUR_DELAY_S: f32 = 0.008;

/// Order of the low-pass (Butterworth magnitude, `1 / sqrt(1 + (f / fc)^(2n))`): 24 dB per octave
/// above the corner, as dark as a desktop chime or a recording through a door.
pub const LOWPASS_ORDER: i32 = 4;

/// How far the colour of an episode may stray from the sound as the bank holds it: level uniform
/// in ±`level_db`, tilt uniform in ±`tilt_db_per_octave` about [`TILT_PIVOT_HZ`], and a low-pass
/// whose corner is log-uniform in [`lowpass_min_hz`, [`LOWPASS_TOP_HZ`]]. Zero for all (the
/// default) leaves every sound as it is.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ColourJitter {
    /// Half-range of the level change, dB.
    pub level_db: f32,
    /// Half-range of the spectral tilt, dB per octave.
    pub tilt_db_per_octave: f32,
    /// Lowest low-pass corner, Hz (0: no low-pass).
    pub lowpass_min_hz: f32,
}

impl ColourJitter {
    /// A jitter of the given ranges; errors name the key (`augment_level_db`,
    /// `augment_tilt_db_per_octave`, `augment_lowpass_min_hz`) a value out of range came from.
    pub fn new(level_db: f32, tilt_db_per_octave: f32, lowpass_min_hz: f32) -> Result<ColourJitter> {
        if !(level_db.is_finite() && (0.0..=MAX_LEVEL_JITTER_DB).contains(&level_db)) {
            return Err(Error::invalid(
                "augment_level_db",
                level_db,
                format!("must be in [0, {MAX_LEVEL_JITTER_DB}] dB"),
            ));
        }
        if !(tilt_db_per_octave.is_finite() && (0.0..=MAX_TILT_JITTER_DB_PER_OCTAVE).contains(&tilt_db_per_octave)) {
            return Err(Error::invalid(
                "augment_tilt_db_per_octave",
                tilt_db_per_octave,
                format!("must be in [0, {MAX_TILT_JITTER_DB_PER_OCTAVE}] dB/octave"),
            ));
        }
        if !(lowpass_min_hz == 0.0 || (MIN_LOWPASS_HZ..=LOWPASS_TOP_HZ).contains(&lowpass_min_hz)) {
            return Err(Error::invalid(
                "augment_lowpass_min_hz",
                lowpass_min_hz,
                format!("must be 0 (no low-pass) or in [{MIN_LOWPASS_HZ}, {LOWPASS_TOP_HZ}] Hz"),
            ));
        }
        Ok(ColourJitter { level_db, tilt_db_per_octave, lowpass_min_hz })
    }

    /// The jitter, if its lowest low-pass corner lies below the Nyquist frequency of
    /// `sample_rate_hz` (above it the low-pass would cut nothing); else an error naming
    /// `augment_lowpass_min_hz` and the limit.
    pub fn below_nyquist(self, sample_rate_hz: u32) -> Result<ColourJitter> {
        let nyquist_hz = sample_rate_hz as f32 / 2.0;
        if self.lowpass_min_hz >= nyquist_hz {
            return Err(Error::invalid(
                "augment_lowpass_min_hz",
                self.lowpass_min_hz,
                format!("must lie below {nyquist_hz} Hz, the Nyquist frequency of sample_rate {sample_rate_hz}"),
            ));
        }
        Ok(self)
    }

    /// Whether the jitter changes anything.
    pub fn is_off(&self) -> bool {
        self.level_db == 0.0 && self.tilt_db_per_octave == 0.0 && self.lowpass_min_hz == 0.0
    }

    /// One episode's colour, drawn from the ranges (level, tilt, then corner).
    pub fn draw(&self, rng: &mut impl Rng) -> SoundColour {
        let mut symmetric = |half: f32| if half > 0.0 { rng.random_range(-half..=half) } else { 0.0 };
        let (level_db, tilt_db_per_octave) = (symmetric(self.level_db), symmetric(self.tilt_db_per_octave));
        let lowpass_hz = (self.lowpass_min_hz > 0.0).then(|| {
            let (lo, hi) = (self.lowpass_min_hz.ln(), LOWPASS_TOP_HZ.ln());
            if lo < hi {
                rng.random_range(lo..=hi).exp()
            } else {
                LOWPASS_TOP_HZ
            }
        });
        SoundColour { level_db, tilt_db_per_octave, lowpass_hz }
    }
}

/// One episode's colour: a level change, a spectral tilt about [`TILT_PIVOT_HZ`] and a low-pass.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SoundColour {
    /// Level change, dB.
    pub level_db: f32,
    /// Spectral tilt, dB per octave (positive: brighter).
    pub tilt_db_per_octave: f32,
    /// Corner of the low-pass, Hz (order [`LOWPASS_ORDER`]), or none.
    pub lowpass_hz: Option<f32>,
}

impl SoundColour {
    /// The amplitude gain at `frequency_hz`: `level + tilt · log2(f / pivot)` dB, the frequency
    /// held at [`TILT_FLOOR_HZ`] below it, times the low-pass's `1 / sqrt(1 + (f / fc)^8)`.
    pub fn gain_at(&self, frequency_hz: f32) -> f32 {
        let octaves = (frequency_hz.max(TILT_FLOOR_HZ) / TILT_PIVOT_HZ).log2();
        let lowpass =
            self.lowpass_hz.map_or(1.0, |fc| 1.0 / (1.0 + (frequency_hz / fc).powi(2 * LOWPASS_ORDER)).sqrt());
        10f32.powf((self.level_db + self.tilt_db_per_octave * octaves) / 20.0) * lowpass
    }

    /// Whether the colour is a pure level change (the same gain at every frequency).
    pub fn is_flat(&self) -> bool {
        self.tilt_db_per_octave == 0.0 && self.lowpass_hz.is_none()
    }

    /// The complex gain of each bin of a real FFT of `fft_len` samples at `sample_rate_hz`
    /// (`fft_len / 2 + 1` bins, DC first): [`SoundColour::gain_at`] in magnitude, delayed by
    /// [`COLOUR_DELAY_S`] unless the colour [is flat](SoundColour::is_flat).
    pub fn bin_gains(&self, sample_rate_hz: u32, fft_len: usize) -> Vec<Complex<f32>> {
        let bin_hz = sample_rate_hz as f32 / fft_len as f32;
        let delay = if self.is_flat() { 0 } else { (COLOUR_DELAY_S * sample_rate_hz as f32).round() as usize };
        (0..fft_len / 2 + 1)
            .map(|k| {
                // The phase of a delay of `delay` samples at bin k, reduced exactly in integers.
                let turns = (k * delay % fft_len) as f64 / fft_len as f64;
                let phase = -std::f64::consts::TAU * turns;
                Complex::from_polar(self.gain_at(k as f32 * bin_hz), phase as f32)
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn gain_follows_level_and_tilt_in_decibels() {
        let colour = SoundColour { level_db: -6.0, tilt_db_per_octave: 3.0, lowpass_hz: None };
        let db = |f: f32| 20.0 * colour.gain_at(f).log10();
        assert!((db(1000.0) + 6.0).abs() < 1e-4);
        assert!((db(2000.0) + 3.0).abs() < 1e-4);
        assert!((db(4000.0) - 0.0).abs() < 1e-4);
        assert!((db(250.0) + 12.0).abs() < 1e-4);
        // Held below the floor: DC gets the 125 Hz gain.
        assert!((db(0.0) - db(TILT_FLOOR_HZ)).abs() < 1e-4);
        assert!((db(125.0) + 15.0).abs() < 1e-4);
    }

    #[test]
    fn the_lowpass_passes_below_its_corner_and_falls_24_db_per_octave_above() {
        let colour = SoundColour { lowpass_hz: Some(2000.0), ..SoundColour::default() };
        let db = |f: f32| 20.0 * colour.gain_at(f).log10();
        assert!(db(200.0).abs() < 0.01);
        assert!((db(2000.0) + 3.0103).abs() < 1e-3, "−3 dB at the corner");
        let slope = db(16_000.0) - db(8000.0);
        assert!((slope + 24.08).abs() < 0.1, "{slope} dB per octave");
    }

    #[test]
    fn corners_are_log_uniform_between_the_lowest_and_the_top() {
        let jitter = ColourJitter::new(0.0, 0.0, 1000.0).unwrap();
        assert!(!jitter.is_off());
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let corners: Vec<f32> = (0..4000).map(|_| jitter.draw(&mut rng).lowpass_hz.unwrap()).collect();
        assert!(corners.iter().all(|&c| (1000.0..=LOWPASS_TOP_HZ * 1.0001).contains(&c)));
        // Log-uniform over four octaves: a quarter above 8 kHz, half above 4 kHz.
        let above = |f: f32| corners.iter().filter(|&&c| c > f).count() as f32 / corners.len() as f32;
        assert!(
            (above(8000.0) - 0.25).abs() < 0.03 && (above(4000.0) - 0.5).abs() < 0.03,
            "{} {}",
            above(8000.0),
            above(4000.0)
        );
    }

    #[test]
    fn bin_gains_cover_dc_to_nyquist() {
        let colour = SoundColour { level_db: 0.0, tilt_db_per_octave: -2.0, lowpass_hz: None };
        let gains = colour.bin_gains(16_000, 32_000);
        assert_eq!(gains.len(), 16_001);
        assert!((gains[2000].norm() - 1.0).abs() < 1e-5, "1 kHz is the pivot");
        assert!((gains[16_000].norm() - colour.gain_at(8000.0)).abs() < 1e-6);
        // Delayed by COLOUR_DELAY_S (128 samples at 16 kHz): bin k turns by −2π·k·128/N.
        let expected = -std::f32::consts::TAU * (1.0 * 128.0 / 32_000.0);
        assert!((gains[1].arg() - expected).abs() < 1e-5, "{} vs {expected}", gains[1].arg());
        assert!(gains[0].im == 0.0 && gains[16_000].im.abs() < 1e-6, "DC and Nyquist stay real");
        // A pure level is a pure gain: no delay.
        let level = SoundColour { level_db: 6.0, ..SoundColour::default() };
        assert!(level.bin_gains(16_000, 64).iter().all(|g| g.im == 0.0 && (g.re - 10f32.powf(0.3)).abs() < 1e-5));
    }

    #[test]
    fn draws_stay_in_range_and_zero_jitter_is_identity() {
        let jitter = ColourJitter::new(10.0, 3.0, 0.0).unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let draws: Vec<SoundColour> = (0..2000).map(|_| jitter.draw(&mut rng)).collect();
        assert!(draws.iter().all(|c| c.level_db.abs() <= 10.0 && c.tilt_db_per_octave.abs() <= 3.0));
        // Uniform: both signs and most of the range are drawn.
        let (lo, hi) = draws.iter().fold((0f32, 0f32), |(lo, hi), c| (lo.min(c.level_db), hi.max(c.level_db)));
        assert!(lo < -9.5 && hi > 9.5, "{lo} {hi}");
        let none = ColourJitter::default();
        assert!(none.is_off());
        assert_eq!(none.draw(&mut rng), SoundColour::default());
        assert!(SoundColour::default().bin_gains(16_000, 64).iter().all(|&g| g == Complex::new(1.0, 0.0)));
    }

    #[test]
    fn out_of_range_jitter_names_its_key() {
        let err = ColourJitter::new(-1.0, 0.0, 0.0).unwrap_err().to_string();
        assert!(err.contains("augment_level_db") && err.contains("-1"), "{err}");
        let err = ColourJitter::new(0.0, f32::NAN, 0.0).unwrap_err().to_string();
        assert!(err.contains("augment_tilt_db_per_octave"), "{err}");
        let err = ColourJitter::new(0.0, 13.0, 0.0).unwrap_err().to_string();
        assert!(err.contains("13"), "{err}");
        for bad in [50.0, -1000.0, 16_001.0, f32::INFINITY] {
            let err = ColourJitter::new(0.0, 0.0, bad).unwrap_err().to_string();
            assert!(err.contains("augment_lowpass_min_hz") && err.contains(&bad.to_string()), "{err}");
        }
        let err = ColourJitter::new(f32::INFINITY, 0.0, 0.0).unwrap_err().to_string();
        assert!(err.contains("augment_level_db") && err.contains("inf"), "{err}");
        let jitter = ColourJitter::new(0.0, 0.0, 9000.0).unwrap();
        let err = jitter.below_nyquist(16_000).unwrap_err().to_string();
        assert!(err.contains("augment_lowpass_min_hz") && err.contains("8000 Hz"), "{err}");
        assert_eq!(jitter.below_nyquist(44_100).unwrap(), jitter);
        assert!(ColourJitter::default().below_nyquist(8000).is_ok(), "no low-pass, nothing to check");
    }

    /// 2.5 s of deterministic white-ish noise in [−1, 1] (a multiplicative hash of the index).
    fn noise() -> Vec<f32> {
        (0..40_000u64).map(|n| ((n.wrapping_mul(2_654_435_761) >> 7) % 2001) as f32 / 1000.0 - 1.0).collect()
    }

    /// The relative error (dB) of a coloured render against the exact coloured loop, over the
    /// whole second and over its last 10 ms, for a source at the listener (an impulse at time 0 in
    /// an RIR of 1/8 s, the shortest a convolver is planned for: the worst case, as no propagation
    /// delay absorbs the colour's impulse response).
    fn wraparound_error_db(colour: SoundColour) -> (f32, f32) {
        let sr = 16_000;
        let sound = noise();
        // The coloured loop exactly: a periodic signal filtered (and delayed) on its own period's
        // spectrum.
        let mut planner = realfft::RealFftPlanner::<f32>::new();
        let (forward, inverse) = (planner.plan_fft_forward(sound.len()), planner.plan_fft_inverse(sound.len()));
        let (mut input, mut spectrum) = (sound.clone(), forward.make_output_vec());
        forward.process(&mut input, &mut spectrum).unwrap();
        for (bin, gain) in spectrum.iter_mut().zip(colour.bin_gains(sr, sound.len())) {
            *bin *= gain / sound.len() as f32;
        }
        spectrum[0].im = 0.0;
        let mut looped = inverse.make_output_vec();
        inverse.process(&mut spectrum, &mut looped).unwrap();

        let mut rir = vec![0.0f32; sr as usize / 8];
        rir[0] = 1.0;
        let mut conv = crate::audio::StepConvolver::new(sr, rir.len()).unwrap();
        let t = 3u64;
        let (src, h) = (conv.source_spectrum(&sound, t).unwrap(), conv.rir_spectrum(&rir, &rir).unwrap());
        let n = sr as usize;
        let (mut out, mut right) = (vec![0.0; n], vec![0.0; n]);
        conv.render_coloured(&src, &h, Some(&colour.bin_gains(sr, conv.fft_len())), &mut out, &mut right).unwrap();
        let exact: Vec<f32> = (0..n).map(|i| looped[(t as usize * n + i) % sound.len()]).collect();
        let error_db = |range: std::ops::Range<usize>| {
            let error: f32 = range.clone().map(|i| (out[i] - exact[i]).powi(2)).sum();
            let energy: f32 = range.map(|i| exact[i].powi(2)).sum();
            10.0 * (error / energy).log10()
        };
        (error_db(0..n), error_db(n - n / 100..n))
    }

    #[test]
    fn the_colours_wraparound_stays_far_below_the_sound() {
        // Delayed by COLOUR_DELAY_S, the colour's impulse response barely reaches before time 0,
        // so the circular product has (almost) nothing to wrap into the rendered second, even at
        // the lowest corner, whose impulse response is the longest.
        for (colour, whole_db, last_db) in [
            (SoundColour { tilt_db_per_octave: 3.0, ..SoundColour::default() }, -70.0, -50.0),
            (SoundColour { tilt_db_per_octave: -3.0, ..SoundColour::default() }, -70.0, -50.0),
            (SoundColour { lowpass_hz: Some(1000.0), ..SoundColour::default() }, -70.0, -50.0),
            (SoundColour { lowpass_hz: Some(MIN_LOWPASS_HZ), ..SoundColour::default() }, -45.0, -25.0),
        ] {
            let (whole, last) = wraparound_error_db(colour);
            eprintln!("{colour:?}: {whole:.1} dB over the second, {last:.1} dB over its last 10 ms");
            assert!(whole < whole_db && last < last_db, "{colour:?}: {whole} dB, {last} dB at the end");
        }
    }

    #[test]
    fn coloured_rendering_tilts_the_band_levels_by_the_colour() {
        // Noise through an impulse RIR, rendered plain and through a +6 dB/octave tilt about 1 kHz:
        // each octave band moves by the tilt at its centre (±1 dB), and a bad gain length is an
        // error naming it.
        let sr = 16_000;
        let sound = noise();
        let rir = [1.0f32; 1];
        let mut conv = crate::audio::StepConvolver::new(sr, rir.len()).unwrap();
        let (src, h) = (conv.source_spectrum(&sound, 1).unwrap(), conv.rir_spectrum(&rir, &rir).unwrap());
        let colour = SoundColour { level_db: 0.0, tilt_db_per_octave: 6.0, lowpass_hz: None };
        let gains = colour.bin_gains(sr, conv.fft_len());
        let n = sr as usize;
        let (mut plain, mut tilted, mut right) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        conv.render(&src, &h, &mut plain, &mut right).unwrap();
        conv.render_coloured(&src, &h, Some(&gains), &mut tilted, &mut right).unwrap();
        let band_db = |x: &[f32], lo: f32, hi: f32| {
            let fft = realfft::RealFftPlanner::<f32>::new().plan_fft_forward(x.len());
            let (mut input, mut out) = (x.to_vec(), fft.make_output_vec());
            fft.process(&mut input, &mut out).unwrap();
            let bin_hz = sr as f32 / x.len() as f32;
            let energy: f32 =
                (0..out.len()).filter(|&k| (lo..hi).contains(&(k as f32 * bin_hz))).map(|k| out[k].norm_sqr()).sum();
            10.0 * energy.log10()
        };
        for (lo, hi) in [(2000.0f32, 4000.0f32), (500.0, 1000.0), (250.0, 500.0)] {
            // The tilt at the band's geometric centre (9, −3 and −9 dB).
            let expected = 6.0 * ((lo * hi).sqrt() / 1000.0).log2();
            let rise = band_db(&tilted, lo, hi) - band_db(&plain, lo, hi);
            assert!((rise - expected).abs() < 1.0, "{lo}–{hi} Hz: {rise} dB, expected {expected}");
        }
        let err = conv.render_coloured(&src, &h, Some(&gains[1..]), &mut tilted, &mut right).unwrap_err().to_string();
        assert!(err.contains("bin_gains"), "{err}");
    }
}
