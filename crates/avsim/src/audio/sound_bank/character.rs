//! What a recording does to a sound, added to the synthesised ones so that the bank is as varied
//! as real recordings in the figures `benchmarks/sound_bank_stats.py` measures
//! (`docs/BENCHMARKS.md`, "Sound bank: real recordings vs the bank"): recordings are darker
//! (their spectra fall with frequency, where the synthesis is flat or rising), quieter or louder
//! (no one normalises them), often short clips that loop several times a second, and they carry
//! a noise floor under the sound.
//!
//! Each built-in sound but the heard `telephone` (whose broadband ring carries the direction cue
//! the `heard` setting is tested on) gets a [`Character`] drawn from its own seed in the
//! [`crate::seed::SOUND_CHARACTER`] domain, so its synthesis draws are unchanged and the bank
//! stays deterministic.

use super::synth::{self, PinkNoise, SR};
use rand::RngExt;
use rand_chacha::ChaCha8Rng;
use std::f32::consts::TAU;

/// Range of the loop's RMS level, dBFS (the 10th–90th percentiles of the recordings: −30 … −15).
pub const LEVEL_DBFS: (f32, f32) = (-30.0, -14.0);
/// Share of sounds whose highs are cut, the range of the cut, dB (each of two first-order shelf
/// passes: a −12 dB/octave slope from the corner down to twice this), and of the corner, Hz.
pub const DARKEN_SHARE: f32 = 0.85;
pub const DARKEN_DB: (f32, f32) = (-24.0, -6.0);
pub const DARKEN_CORNER_HZ: (f32, f32) = (400.0, 2_500.0);
/// Categories never darkened: struck things, whose contact click radiates the highs that real
/// recordings of knocks, ticks, keys and steps keep (the recordings' impacts are their brightest
/// group).
pub const BRIGHT_CATEGORIES: [&str; 4] = ["knocking", "clock", "typing", "footsteps"];
/// Share of sounds cut to a short clip, and the range of the clip's length, seconds.
pub const SHORT_SHARE: f32 = 0.35;
pub const SHORT_S: (f32, f32) = (0.15, 0.9);
/// Share of sounds (or clips) with a recording's edges: a fade in, a fade out and a gap after
/// it, so that each loop starts with an onset, instead of a seamless cross-fade. Ranges, seconds
/// (the gap as a share of the sound's length, up to 1 s).
pub const EDGES_SHARE: f32 = 0.6;
pub const ATTACK_S: (f32, f32) = (0.002, 0.03);
pub const RELEASE_S: (f32, f32) = (0.02, 0.2);
pub const GAP_SHARE: (f32, f32) = (0.0, 0.3);
/// Range of the noise floor, dB relative to the sound's RMS.
pub const FLOOR_DB: (f32, f32) = (-55.0, -35.0);
/// Quietest loop a short clip or a recording's edges may leave, dBFS: a lone tick cut short or
/// followed by a gap is so peaky that its peak (kept ≤ 0.95) would hold it below this, far under
/// the quietest recordings (−30 dBFS at the 10th percentile); such a sound keeps its whole,
/// seamless loop instead.
pub const MIN_LEVEL_DBFS: f32 = -38.0;
/// Shortest loop file, seconds: a short clip is repeated whole until the loop is this long, so
/// that it loops with the clip's period (as a short recording loops) inside a loop of ≥ 1 s.
pub const MIN_LOOP_S: f32 = 1.0;

/// Fade in, fade out and trailing gap of a recording's edges, seconds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Edges {
    /// Fade-in length.
    pub attack_s: f32,
    /// Fade-out length.
    pub release_s: f32,
    /// Silence after the fade out, as a share of the sound's length up to 1 s.
    pub gap_share: f32,
}

/// A sound's recorded character (see the module doc).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Character {
    /// RMS level of the loop, dBFS (the peak stays ≤ 0.95 regardless).
    pub level_dbfs: f32,
    /// Gain above `corner_hz` of a first-order high shelf, dB (0: untouched).
    pub darken_db: f32,
    /// Corner of the shelf, Hz.
    pub corner_hz: f32,
    /// Length of the short clip the sound is cut to, seconds; `None` keeps the whole sound.
    pub clip_s: Option<f32>,
    /// A recording's edges on the sound (or on each repeat of the clip); `None`: seamless.
    pub edges: Option<Edges>,
    /// Pink noise floor, dB relative to the sound's RMS.
    pub floor_db: f32,
}

fn uniform(rng: &mut ChaCha8Rng, (lo, hi): (f32, f32)) -> f32 {
    synth::uniform(rng, lo, hi)
}

impl Character {
    /// Draws the character of a sound of `category` (the draws happen in a fixed order, whatever
    /// is kept).
    pub fn draw(rng: &mut ChaCha8Rng, category: &str) -> Character {
        let level_dbfs = uniform(rng, LEVEL_DBFS);
        let darken = rng.random::<f32>() < DARKEN_SHARE && !BRIGHT_CATEGORIES.contains(&category);
        let darken_db = uniform(rng, DARKEN_DB);
        let corner_hz = (uniform(rng, (DARKEN_CORNER_HZ.0.ln(), DARKEN_CORNER_HZ.1.ln()))).exp();
        let short = rng.random::<f32>() < SHORT_SHARE;
        let clip_s = uniform(rng, SHORT_S);
        let with_edges = rng.random::<f32>() < EDGES_SHARE;
        let edges = Edges {
            attack_s: uniform(rng, ATTACK_S),
            release_s: uniform(rng, RELEASE_S),
            gap_share: uniform(rng, GAP_SHARE),
        };
        let floor_db = uniform(rng, FLOOR_DB);
        Character {
            level_dbfs,
            darken_db: if darken { darken_db } else { 0.0 },
            corner_hz,
            clip_s: short.then_some(clip_s),
            edges: with_edges.then_some(edges),
            floor_db,
        }
    }

    /// The finished loop of raw synthesised samples `raw`: cut to the clip (or cross-faded at
    /// the loop point over `fade_len` samples), darkened, with the noise floor, at the level.
    pub fn apply(&self, raw: Vec<f32>, fade_len: usize, rng: &mut ChaCha8Rng) -> Vec<f32> {
        let reshaped = self.clip_s.is_some() || self.edges.is_some();
        let whole = reshaped.then(|| raw.clone());
        let x = self.shape(raw, fade_len, rng);
        let rms = (synth::energy(&x) / x.len().max(1) as f32).sqrt();
        match whole {
            Some(raw) if 20.0 * rms.max(1e-12).log10() < MIN_LEVEL_DBFS => {
                Character { clip_s: None, edges: None, ..*self }.shape(raw, fade_len, rng)
            }
            _ => x,
        }
    }

    fn shape(&self, raw: Vec<f32>, fade_len: usize, rng: &mut ChaCha8Rng) -> Vec<f32> {
        let mut x = match (self.clip_s, self.edges) {
            (Some(clip_s), edges) => short_loop(&raw, synth::samples(clip_s), fade_len, edges),
            (None, Some(edges)) => with_edges(raw, edges),
            (None, None) => synth::loop_crossfade(raw, fade_len),
        };
        if self.darken_db < 0.0 {
            // Two passes: a second-order fall above the corner, as a distant or covered source.
            high_shelf_looped(&mut x, self.corner_hz, self.darken_db);
            high_shelf_looped(&mut x, self.corner_hz, self.darken_db);
        }
        let rms = (synth::energy(&x) / x.len().max(1) as f32).sqrt();
        let floor = rms * 10f32.powf(self.floor_db / 20.0);
        let mut pink = PinkNoise::new();
        x.iter_mut().for_each(|v| *v += floor * pink.next(rng));
        let mut x = synth::normalise(x);
        let peak = x.iter().fold(0.0f32, |m, v| m.max(v.abs()));
        // normalise leaves the RMS at 0.1 (−20 dBFS), or less where the peak limits it.
        let rms = (synth::energy(&x) / x.len().max(1) as f32).sqrt().max(1e-12);
        let gain = (10f32.powf(self.level_dbfs / 20.0) / rms).min(0.95 / peak.max(1e-12));
        x.iter_mut().for_each(|v| *v *= gain);
        x
    }
}

/// `x` faded in and out (linear ramps) and followed by its gap of silence: a recording's edges,
/// which make the loop start with an onset (both ends are silent, so the loop point stays
/// continuous).
fn with_edges(mut x: Vec<f32>, edges: Edges) -> Vec<f32> {
    let n = x.len();
    if n == 0 {
        return x;
    }
    let attack = synth::samples(edges.attack_s).min(n / 2).max(1);
    let release = synth::samples(edges.release_s).min(n / 2).max(1);
    for (i, v) in x[..attack].iter_mut().enumerate() {
        *v *= i as f32 / attack as f32;
    }
    for (i, v) in x[n - release..].iter_mut().rev().enumerate() {
        *v *= i as f32 / release as f32;
    }
    let length_s = (n as f32 / SR).min(1.0);
    x.resize(n + (edges.gap_share * length_s * SR).round() as usize, 0.0);
    x
}

/// The `len` samples of `raw` from just before its loudest 10-ms frame (a recording of a short
/// event starts at its onset), made loop-seamless (or given `edges`) and repeated whole to at
/// least MIN_LOOP_S.
fn short_loop(raw: &[f32], len: usize, fade_len: usize, edges: Option<Edges>) -> Vec<f32> {
    let frame = synth::samples(0.01);
    let loudest = raw.chunks(frame).enumerate().fold((0, -1.0f32), |best, (i, c)| {
        let e = synth::energy(c);
        if e > best.1 {
            (i, e)
        } else {
            best
        }
    });
    let fade = if edges.is_some() { 0 } else { fade_len.min(len / 4) };
    let start = (loudest.0 * frame).saturating_sub(frame).min(raw.len().saturating_sub(len + fade));
    let end = (start + len + fade).min(raw.len());
    let clip = match edges {
        Some(edges) => with_edges(raw[start..end].to_vec(), edges),
        None => synth::loop_crossfade(raw[start..end].to_vec(), fade),
    };
    let repeats = synth::samples(MIN_LOOP_S).div_ceil(clip.len().max(1));
    clip.iter().copied().cycle().take(clip.len() * repeats).collect()
}

/// First-order high shelf (`gain_db` above `corner_hz`, 0 dB below) over the looped `x`: the
/// filter runs over the loop twice and keeps the second pass, so its state at the loop point is
/// the steady one and the loop stays seamless.
fn high_shelf_looped(x: &mut [f32], corner_hz: f32, gain_db: f32) {
    let a = 1.0 - (-TAU * corner_hz / SR).exp();
    let g = 10f32.powf(gain_db / 20.0);
    let mut low = 0.0f32;
    for &v in x.iter() {
        low += a * (v - low);
    }
    for v in x.iter_mut() {
        low += a * (*v - low);
        *v = low + g * (*v - low);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn draws_stay_in_their_ranges_and_vary() {
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let drawn: Vec<Character> = (0..200).map(|_| Character::draw(&mut rng, "music")).collect();
        assert!(drawn.iter().all(|c| (LEVEL_DBFS.0..LEVEL_DBFS.1).contains(&c.level_dbfs)));
        assert!(drawn.iter().all(|c| c.darken_db <= 0.0 && c.darken_db >= DARKEN_DB.0));
        let short = drawn.iter().filter(|c| c.clip_s.is_some()).count() as f32 / 200.0;
        assert!((SHORT_SHARE - 0.1..SHORT_SHARE + 0.1).contains(&short), "{short} short");
        let dark = drawn.iter().filter(|c| c.darken_db < 0.0).count() as f32 / 200.0;
        assert!((DARKEN_SHARE - 0.1..DARKEN_SHARE + 0.1).contains(&dark), "{dark} darkened");
        assert!((0..50).all(|_| Character::draw(&mut rng, "typing").darken_db == 0.0));
    }

    #[test]
    fn a_short_clip_loops_with_its_own_period_and_the_level_is_set() {
        let mut rng = ChaCha8Rng::seed_from_u64(2);
        let raw: Vec<f32> = (0..synth::samples(3.0)).map(|i| (i as f32 * 0.05).sin() * (i % 9000) as f32).collect();
        let c = Character {
            level_dbfs: -26.0,
            darken_db: -12.0,
            corner_hz: 1000.0,
            clip_s: Some(0.3),
            edges: None,
            floor_db: -90.0,
        };
        let x = c.apply(raw, synth::samples(0.02), &mut rng);
        let period = synth::samples(0.3);
        assert!(x.len() >= synth::samples(MIN_LOOP_S) && x.len() % period == 0, "{} samples", x.len());
        // Whole repeats: the second period equals the first but for the (tiny) noise floor.
        let diff = x[..period].iter().zip(&x[period..2 * period]).map(|(a, b)| (a - b).abs()).fold(0.0, f32::max);
        let peak = x.iter().fold(0.0f32, |m, v| m.max(v.abs()));
        assert!(diff < 1e-3 * peak, "repeats differ by {diff}");
        let rms_db = 10.0 * (synth::energy(&x) / x.len() as f32).log10();
        assert!((rms_db + 26.0).abs() < 0.1 || peak > 0.94, "level {rms_db} dBFS");
    }

    #[test]
    fn edges_fade_both_ends_and_leave_a_gap() {
        let x = with_edges(vec![1.0; 44_100], Edges { attack_s: 0.01, release_s: 0.1, gap_share: 0.2 });
        assert_eq!(x.len(), 44_100 + 8_820);
        assert_eq!(x[0], 0.0);
        assert!((x[441] - 1.0).abs() < 1e-6 && x[44_099] < 1e-3);
        assert!(x[44_100..].iter().all(|&v| v == 0.0));
    }

    #[test]
    fn the_shelf_cuts_highs_and_keeps_lows() {
        let tone = |f: f32| -> Vec<f32> { (0..44_100).map(|i| (TAU * f * i as f32 / SR).sin()).collect() };
        // A first-order shelf nears its depth only well above the corner: −14 dB at 15 kHz.
        for (f, lo_db, hi_db) in [(100.0, -0.5, 0.1), (4_000.0, -14.0, -8.0), (15_000.0, -18.0, -13.0)] {
            let mut x = tone(f);
            high_shelf_looped(&mut x, 1000.0, -18.0);
            let ratio_db = 10.0 * (synth::energy(&x) / synth::energy(&tone(f))).log10();
            assert!((lo_db..=hi_db).contains(&ratio_db), "{f} Hz: {ratio_db} dB");
        }
    }
}
