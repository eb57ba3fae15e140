//! The sound bank: 102 procedurally synthesised everyday sounds in 22 categories, with a fixed
//! train/val/test split (73/11/18, stratified across categories), plus user WAV files.
//!
//! Each category is synthesised to have the spectral content of real recordings of that thing,
//! because the agent hears direction only as level differences between its ears, which a head
//! casts above ~1.5 kHz: struck things (bells, tone bars, doors, floors, keys) are modal — a
//! strike excites the body's inharmonic modes (`modal.rs`) and its contact radiates a broadband
//! click —; electronic alerts are square-like waveforms through piezo or horn resonances;
//! voices are formant-filtered pulse trains with fricatives; machines, water and rain are tones
//! over broadband noise. `docs/BENCHMARKS.md` ("Sound bank") lists each category's spectral
//! centroid and energy above 2 kHz (`benchmarks/sound_bank_spectra.py`).
//!
//! Built-in sounds are synthesised lazily at 44.1 kHz (deterministically, from a ChaCha8 seed
//! derived from the sound's name), made loop-seamless, given a recording's character (level,
//! darkening, short clips, noise floor: `character.rs`; the heard `telephone` keeps RMS 0.1), then
//! resampled to whatever rate is requested; the bank caches the samples of the last
//! [`SAMPLE_CACHE_ENTRIES`] (sound, rate) pairs it was asked for (the one cache of sound samples:
//! the task's world asks its bank, `docs/ARCHITECTURE.md`, "Caches").

mod alerts;
mod character;
mod impacts;
mod machines;
mod modal;
mod music;
mod nature;
pub mod synth;
mod voices;

use crate::audio::check_sample_rate;
use crate::audio::resample::resample;
use crate::audio::wav::load_wav;
use crate::cache::SharedCache;
use crate::hash::fnv1a;
use crate::seed::{mix, SOUND_CHARACTER};
use crate::{Error, Result};
use character::Character;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::collections::HashMap;
use std::path::Path;
use std::sync::{Arc, OnceLock};

pub use crate::split::Split;

/// A synthesiser of one sound family: `(variant, rng) → samples at 44.1 kHz`.
type SynthFn = fn(usize, &mut ChaCha8Rng) -> Vec<f32>;

/// The built-in categories: (name, number of variants, synthesiser).
const CATEGORIES: [(&str, usize, SynthFn); 22] = [
    ("telephone", 5, alerts::telephone),
    ("alarm", 5, alerts::alarm),
    ("siren", 5, alerts::siren),
    ("doorbell", 5, alerts::doorbell),
    ("beeps", 5, alerts::beeps),
    ("knocking", 5, impacts::knocking),
    ("clock", 4, impacts::clock),
    ("typing", 4, impacts::typing),
    ("footsteps", 4, impacts::footsteps),
    ("speech", 5, voices::speech),
    ("baby_cry", 4, voices::baby_cry),
    ("dog", 5, voices::dog),
    ("bird", 5, voices::bird),
    ("music", 5, music::music),
    ("piano", 5, music::piano),
    ("guitar", 5, music::guitar),
    ("bells", 4, music::bells),
    ("water", 5, nature::water),
    ("rain", 4, nature::rain),
    ("fan", 4, machines::fan),
    ("engine", 5, machines::engine),
    ("vacuum", 4, machines::vacuum),
];

/// Number of built-in sounds in each split: train, val, test.
pub const SPLIT_SIZES: (usize, usize, usize) = (73, 11, 18);

/// The sound of the `heard` setting (in the train split).
pub const TELEPHONE: &str = "telephone";

/// Cross-fade at the loop point of built-in sounds, seconds.
const LOOP_FADE_S: f32 = 0.02;

/// Where a sound's samples come from.
#[derive(Clone, Debug)]
enum Source {
    Builtin { synth: SynthFn, variant: usize, seed: u64 },
    Samples { sample_rate_hz: u32, samples: Arc<[f32]> },
}

/// Name, category and split of a sound (cheap: no synthesis).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SoundInfo {
    /// Unique name, e.g. `telephone`, `siren_2`.
    pub name: String,
    /// Category, e.g. `siren`; `user` for added WAV files.
    pub category: String,
    /// Split membership.
    pub split: Split,
}

/// A sound with its samples at its native rate (44.1 kHz for built-ins, the file's rate for WAVs).
#[derive(Clone, Debug)]
pub struct Sound {
    /// Unique name.
    pub name: String,
    /// Category.
    pub category: String,
    /// Split membership.
    pub split: Split,
    /// Sample rate of `samples`, Hz.
    pub sample_rate_hz: u32,
    /// Mono samples in [−1, 1].
    pub samples: Arc<[f32]>,
}

/// How many (sound, sample rate) sample buffers a bank keeps: the 102 built-in sounds at their
/// synthesis rate and at one env rate fit.
pub const SAMPLE_CACHE_ENTRIES: usize = 256;

struct Entry {
    info: SoundInfo,
    source: Source,
}

/// A named collection of sounds with a train/val/test split; synthesises and resamples lazily.
pub struct SoundBank {
    entries: Vec<Entry>,
    index: HashMap<String, usize>,
    /// Samples by (entry, sample rate in Hz), filled on first request.
    samples: SharedCache<(usize, u32), Arc<[f32]>>,
}

impl std::fmt::Debug for SoundBank {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SoundBank").field("num_sounds", &self.entries.len()).finish()
    }
}

fn sound_name(category: &str, variant: usize) -> String {
    if category == TELEPHONE && variant == 0 {
        TELEPHONE.to_string()
    } else {
        format!("{category}_{variant}")
    }
}

/// The fixed split: sounds in round-robin order over categories (variant-major, categories in
/// catalogue order rotated per variant), `telephone` excluded; the first 18 go to test, the next
/// 11 to val, the rest (and `telephone`) to train. Each held-out sound thus comes from a
/// different category where possible.
fn split_of(category_index: usize, variant: usize) -> Split {
    let num = CATEGORIES.len();
    let mut rank = 0usize;
    let max_variants = CATEGORIES.iter().map(|c| c.1).max().unwrap_or(0);
    for v in 0..max_variants {
        for k in 0..num {
            let c = (k + 7 * v) % num;
            if v >= CATEGORIES[c].1 || (c == 0 && v == 0) {
                continue;
            }
            if c == category_index && v == variant {
                return if rank < SPLIT_SIZES.2 {
                    Split::Test
                } else if rank < SPLIT_SIZES.2 + SPLIT_SIZES.1 {
                    Split::Val
                } else {
                    Split::Train
                };
            }
            rank += 1;
        }
    }
    Split::Train
}

impl Default for SoundBank {
    fn default() -> Self {
        SoundBank::new()
    }
}

impl SoundBank {
    /// The built-in bank (nothing is synthesised until requested).
    pub fn new() -> SoundBank {
        let mut bank = SoundBank::without_builtins();
        for (c, &(category, variants, synth)) in CATEGORIES.iter().enumerate() {
            for variant in 0..variants {
                let name = sound_name(category, variant);
                let info =
                    SoundInfo { name: name.clone(), category: category.to_string(), split: split_of(c, variant) };
                // Seeded by the name, so a sound does not change when the catalogue is reordered.
                let seed = fnv1a(name.as_bytes());
                bank.push(info, Source::Builtin { synth, variant, seed });
            }
        }
        bank
    }

    /// A bank without the built-in sounds, for sounds that must keep their own names (a
    /// SoundSpaces `telephone` is not ours).
    pub fn without_builtins() -> SoundBank {
        SoundBank { entries: Vec::new(), index: HashMap::new(), samples: SharedCache::new(SAMPLE_CACHE_ENTRIES) }
    }

    /// A process-wide shared built-in bank (its caches are shared too).
    pub fn builtin() -> &'static SoundBank {
        static BANK: OnceLock<SoundBank> = OnceLock::new();
        BANK.get_or_init(SoundBank::new)
    }

    fn push(&mut self, info: SoundInfo, source: Source) {
        self.index.insert(info.name.clone(), self.entries.len());
        self.entries.push(Entry { info, source });
    }

    fn entry(&self, name: &str) -> Result<&Entry> {
        self.entry_index(name).map(|i| &self.entries[i])
    }

    /// The index into `entries` of the sound `name`.
    fn entry_index(&self, name: &str) -> Result<usize> {
        self.index
            .get(name)
            .copied()
            .filter(|&i| i < self.entries.len())
            .ok_or_else(|| Error::invalid("sound", format!("'{name}'"), "no sound of that name (see sound_names())"))
    }

    /// Number of sounds.
    pub fn len(&self) -> usize {
        self.entries.len()
    }

    /// True when the bank holds no sound.
    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }

    /// All sound names, in catalogue order.
    pub fn names(&self) -> Vec<&str> {
        self.entries.iter().map(|e| e.info.name.as_str()).collect()
    }

    /// Names of the sounds in `split`, in catalogue order.
    pub fn split(&self, split: Split) -> Vec<&str> {
        self.entries.iter().filter(|e| e.info.split == split).map(|e| e.info.name.as_str()).collect()
    }

    /// Name, category and split of `name`.
    pub fn info(&self, name: &str) -> Result<SoundInfo> {
        Ok(self.entry(name)?.info.clone())
    }

    /// The sound `name` at its native rate (synthesised on first use).
    pub fn get(&self, name: &str) -> Result<Sound> {
        let entry = self.entry(name)?;
        let rate = match &entry.source {
            Source::Builtin { .. } => synth::SYNTH_RATE_HZ,
            Source::Samples { sample_rate_hz, .. } => *sample_rate_hz,
        };
        let samples = self.samples(name, rate)?;
        let info = entry.info.clone();
        Ok(Sound { name: info.name, category: info.category, split: info.split, sample_rate_hz: rate, samples })
    }

    /// Mono samples of `name` at `sample_rate_hz` (8 kHz – 192 kHz), synthesised and resampled on
    /// first use and cached (the last [`SAMPLE_CACHE_ENTRIES`] pairs of sound and rate).
    pub fn samples(&self, name: &str, sample_rate_hz: u32) -> Result<Arc<[f32]>> {
        check_sample_rate(sample_rate_hz)?;
        let index = self.entry_index(name)?;
        let samples = self.samples.get_or_try_insert(&(index, sample_rate_hz), || {
            let (native_rate, native): (u32, Arc<[f32]>) = match &self.entries[index].source {
                Source::Samples { sample_rate_hz, samples } => (*sample_rate_hz, samples.clone()),
                Source::Builtin { synth, variant, seed } => {
                    let rate = synth::SYNTH_RATE_HZ;
                    let native = self.samples.get_or_try_insert(&(index, rate), || {
                        let mut rng = ChaCha8Rng::seed_from_u64(*seed);
                        let raw = synth(*variant, &mut rng);
                        let fade = synth::samples(LOOP_FADE_S);
                        let info = &self.entries[index].info;
                        let sound: Arc<[f32]> = if info.name == TELEPHONE {
                            synth::normalise(synth::loop_crossfade(raw, fade)).into()
                        } else {
                            let mut rng = ChaCha8Rng::seed_from_u64(mix(*seed, 0, SOUND_CHARACTER));
                            Character::draw(&mut rng, &info.category).apply(raw, fade, &mut rng).into()
                        };
                        Ok::<_, Error>(sound)
                    })?;
                    (rate, Arc::clone(&native))
                }
            };
            Ok::<_, Error>(if native_rate == sample_rate_hz {
                native
            } else {
                resample(&native, native_rate, sample_rate_hz).into()
            })
        })?;
        Ok(Arc::clone(&samples))
    }

    /// Adds the WAV file at `path` (any rate, mixed to mono) as sound `name` in `split`, category
    /// `user`. Errors if the name is taken or the file cannot be loaded.
    pub fn add_wav(&mut self, name: &str, path: impl AsRef<Path>, split: Split) -> Result<()> {
        if self.index.contains_key(name) || name.is_empty() {
            return Err(Error::invalid("name", format!("'{name}'"), "a sound of that name exists (or it is empty)"));
        }
        let (samples, rate) = load_wav(path)?;
        self.add_samples(name, samples, rate, split)
    }

    /// Adds every WAV file of `root/train/`, `root/val/` and `root/test/` (a missing subfolder adds
    /// nothing) with [`SoundBank::add_wav`], named by file stem, in file-name order. Returns the
    /// names added per split, in [`Split::ALL`] order. Errors name the folder or the file: `root`
    /// is not a folder, no WAV file in any subfolder, a file that does not load, a name taken twice.
    pub fn add_wav_dir(&mut self, root: impl AsRef<Path>) -> Result<[Vec<String>; 3]> {
        let root = root.as_ref();
        if !root.is_dir() {
            return Err(Error::invalid("sound_dir", root.display(), "is not a folder"));
        }
        let mut added: [Vec<String>; 3] = Default::default();
        for (split, names) in Split::ALL.into_iter().zip(added.iter_mut()) {
            let folder = root.join(split.as_str());
            if !folder.is_dir() {
                continue;
            }
            let mut files: Vec<_> = std::fs::read_dir(&folder)
                .map_err(|e| Error::io(&folder, e))?
                .filter_map(|entry| entry.ok().map(|e| e.path()))
                .filter(|p| p.extension().is_some_and(|x| x.eq_ignore_ascii_case("wav")))
                .collect();
            files.sort();
            for path in files {
                let name = path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
                if self.index.contains_key(&name) {
                    return Err(Error::invalid("sound_dir", path.display(), "another sound has this name"));
                }
                self.add_wav(&name, &path, split)?;
                names.push(name);
            }
        }
        if added.iter().all(Vec::is_empty) {
            return Err(Error::invalid("sound_dir", root.display(), "holds no .wav file in train/, val/ or test/"));
        }
        Ok(added)
    }

    /// Adds mono `samples` at `sample_rate_hz` as sound `name` in `split`, category `user`.
    pub fn add_samples(&mut self, name: &str, samples: Vec<f32>, sample_rate_hz: u32, split: Split) -> Result<()> {
        if self.index.contains_key(name) || name.is_empty() {
            return Err(Error::invalid("name", format!("'{name}'"), "a sound of that name exists (or it is empty)"));
        }
        if samples.is_empty() {
            return Err(Error::invalid("samples", 0, "a sound needs at least one sample"));
        }
        check_sample_rate(sample_rate_hz)?;
        let info = SoundInfo { name: name.to_string(), category: "user".into(), split };
        self.push(info, Source::Samples { sample_rate_hz, samples: samples.into() });
        Ok(())
    }
}
