//! A bounded, thread-safe LRU of acoustic fields per (scene, source, config), optionally backed by
//! a directory of files so that a pool of source nodes traced once is reused across runs.
//!
//! Concurrency: two threads asking for the same missing key do the work once — the second waits
//! for the first's result. File format (little-endian): magic `AVSFIELD`, format version (u32),
//! config hash (u64), config as JSON (u32 length + bytes), the field's arrays, and an FNV-1a
//! checksum (u64) of everything before it. A file that fails any check is ignored and rewritten.

use super::config::{AcousticConfig, Fnv64};
use super::direct::DirectPath;
use super::field::AcousticField;
use crate::error::{Error, Result};
use crate::geometry::NUM_BANDS;
use crate::math::Vec3;
use lru::LruCache;
use parking_lot::Mutex;
use std::collections::HashMap;
use std::num::NonZeroUsize;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, OnceLock};

const MAGIC: &[u8; 8] = b"AVSFIELD";
/// Version of the on-disk format; bump when the encoding or the tracer's output changes.
pub const FORMAT_VERSION: u32 = 1;

/// What identifies a field: the caller's scene key (e.g. a hash of the scene name), the source id
/// (e.g. its navigation node) and the hash of the config it is traced with.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct FieldKey {
    /// Caller-chosen scene identifier.
    pub scene: u64,
    /// Caller-chosen source identifier (a node id).
    pub source: u64,
    /// [`AcousticConfig::stable_hash`] of the config.
    pub config: u64,
}

impl FieldKey {
    /// The key of `source` in `scene` traced with `config`.
    pub fn new(scene: u64, source: u64, config: &AcousticConfig) -> Self {
        FieldKey { scene, source, config: config.stable_hash() }
    }

    fn file_name(&self) -> String {
        format!("{:016x}-{}-{:016x}.avf", self.scene, self.source, self.config)
    }
}

type Slot = Arc<OnceLock<std::result::Result<Arc<AcousticField>, String>>>;

/// Hit/miss counters of a [`FieldCache`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct CacheStats {
    /// Requests served from memory.
    pub memory_hits: u64,
    /// Requests served from disk.
    pub disk_hits: u64,
    /// Requests that traced.
    pub traces: u64,
}

/// Bounded LRU of fields (see the module docs).
pub struct FieldCache {
    lru: Mutex<LruCache<FieldKey, Arc<AcousticField>>>,
    pending: Mutex<HashMap<FieldKey, Slot>>,
    dir: Option<PathBuf>,
    counters: [AtomicU64; 3],
}

impl FieldCache {
    /// An in-memory cache of at most `capacity` fields (≥ 1).
    pub fn new(capacity: usize) -> Result<Self> {
        let cap = NonZeroUsize::new(capacity).ok_or_else(|| Error::invalid("capacity", capacity, "must be ≥ 1"))?;
        Ok(FieldCache {
            lru: Mutex::new(LruCache::new(cap)),
            pending: Mutex::new(HashMap::new()),
            dir: None,
            counters: Default::default(),
        })
    }

    /// A cache that also reads and writes fields as files in `dir` (created if missing).
    pub fn with_disk(capacity: usize, dir: impl AsRef<Path>) -> Result<Self> {
        let dir = dir.as_ref().to_path_buf();
        std::fs::create_dir_all(&dir).map_err(|e| Error::io(&dir, e))?;
        Ok(FieldCache { dir: Some(dir), ..FieldCache::new(capacity)? })
    }

    /// Number of fields in memory.
    pub fn len(&self) -> usize {
        self.lru.lock().len()
    }

    /// Whether no field is in memory.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Hit/miss counters so far.
    pub fn stats(&self) -> CacheStats {
        let c = |i: usize| self.counters[i].load(Ordering::Relaxed);
        CacheStats { memory_hits: c(0), disk_hits: c(1), traces: c(2) }
    }

    /// The field for `key` if it is in memory (marks it recently used).
    pub fn get(&self, key: &FieldKey) -> Option<Arc<AcousticField>> {
        self.lru.lock().get(key).cloned()
    }

    /// The field for `key`: from memory, else from disk, else by calling `trace` (once, even when
    /// several threads ask at the same time; the others wait for it). A failed trace is not cached.
    pub fn get_or_trace(
        &self,
        key: FieldKey,
        trace: impl FnOnce() -> Result<AcousticField>,
    ) -> Result<Arc<AcousticField>> {
        if let Some(f) = self.get(&key) {
            self.counters[0].fetch_add(1, Ordering::Relaxed);
            return Ok(f);
        }
        let slot: Slot = self.pending.lock().entry(key).or_default().clone();
        let mut error = None;
        let result = slot.get_or_init(|| {
            // Another thread may have finished between our miss and taking the slot.
            if let Some(f) = self.get(&key) {
                return Ok(f);
            }
            if let Some(f) = self.load(&key) {
                self.counters[1].fetch_add(1, Ordering::Relaxed);
                return Ok(Arc::new(f));
            }
            self.counters[2].fetch_add(1, Ordering::Relaxed);
            match trace() {
                Ok(f) => {
                    self.store(&key, &f);
                    Ok(Arc::new(f))
                }
                Err(e) => {
                    let msg = e.to_string();
                    error = Some(e);
                    Err(msg)
                }
            }
        });
        let out = match result {
            Ok(f) => {
                self.lru.lock().put(key, f.clone());
                Ok(f.clone())
            }
            Err(msg) => Err(error.take().unwrap_or_else(|| Error::State(msg.clone()))),
        };
        let mut pending = self.pending.lock();
        if pending.get(&key).is_some_and(|s| Arc::ptr_eq(s, &slot)) {
            pending.remove(&key);
        }
        out
    }

    fn path(&self, key: &FieldKey) -> Option<PathBuf> {
        self.dir.as_ref().map(|d| d.join(key.file_name()))
    }

    fn load(&self, key: &FieldKey) -> Option<AcousticField> {
        let bytes = std::fs::read(self.path(key)?).ok()?;
        decode(&bytes, key.config).ok()
    }

    /// Writes the field next to its final name, then renames (readers never see half a file).
    /// Failures only cost a later recomputation, so they are ignored.
    fn store(&self, key: &FieldKey, field: &AcousticField) {
        let Some(path) = self.path(key) else { return };
        let tmp = path.with_extension(format!("tmp{}", std::process::id()));
        if std::fs::write(&tmp, encode(field)).is_ok() && std::fs::rename(&tmp, &path).is_err() {
            let _ = std::fs::remove_file(&tmp);
        }
    }
}

/// Encodes a field in the cache's file format.
pub fn encode(field: &AcousticField) -> Vec<u8> {
    let mut out = Vec::with_capacity(field.bytes() + 256);
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
    out.extend_from_slice(&field.config.stable_hash().to_le_bytes());
    let json = serde_json::to_vec(&field.config).unwrap_or_default();
    out.extend_from_slice(&(json.len() as u32).to_le_bytes());
    out.extend_from_slice(&json);
    let f32s = |out: &mut Vec<u8>, v: &[f32]| {
        out.extend_from_slice(&(v.len() as u64).to_le_bytes());
        v.iter().for_each(|x| out.extend_from_slice(&x.to_le_bytes()));
    };
    f32s(&mut out, &field.source.to_array());
    let receivers: Vec<f32> = field.receivers.iter().flat_map(|p| p.to_array()).collect();
    f32s(&mut out, &receivers);
    let direct: Vec<f32> = field
        .direct
        .iter()
        .flat_map(|d| [d.distance_m, d.from[0], d.from[1], d.from[2], if d.visible { 1.0 } else { 0.0 }])
        .collect();
    f32s(&mut out, &direct);
    f32s(&mut out, &field.length_s);
    f32s(&mut out, &field.early);
    f32s(&mut out, &field.late);
    out.extend_from_slice(&field.reflections.to_le_bytes());
    let mut h = Fnv64::new();
    h.write(&out);
    out.extend_from_slice(&h.finish().to_le_bytes());
    out
}

/// Decodes a field; any inconsistency (magic, version, config hash, lengths, checksum) is an error.
pub fn decode(bytes: &[u8], expected_config_hash: u64) -> Result<AcousticField> {
    let bad = |m: &str| Error::format("acoustic field", "<cache>", m.to_string());
    if bytes.len() < 8 + 4 + 8 + 4 + 8 {
        return Err(bad("truncated header"));
    }
    let (body, tail) = bytes.split_at(bytes.len() - 8);
    let mut h = Fnv64::new();
    h.write(body);
    if tail != h.finish().to_le_bytes() {
        return Err(bad("checksum mismatch"));
    }
    let mut r = Reader { bytes: body, at: 0 };
    if r.take(8)? != MAGIC {
        return Err(bad("not an avsim field file"));
    }
    if r.u32()? != FORMAT_VERSION {
        return Err(bad("format version differs"));
    }
    if r.u64()? != expected_config_hash {
        return Err(bad("config hash differs"));
    }
    let json_len = r.u32()? as usize;
    let config: AcousticConfig = serde_json::from_slice(r.take(json_len)?).map_err(|e| bad(&e.to_string()))?;
    config.validate()?;
    if config.stable_hash() != expected_config_hash {
        return Err(bad("config does not match its hash"));
    }
    let source = r.f32s()?;
    let receivers = r.f32s()?;
    let direct = r.f32s()?;
    let length_s = r.f32s()?;
    let early = r.f32s()?;
    let late = r.f32s()?;
    let reflections = r.u64()?;
    let n = receivers.len() / 3;
    let sectors = config.azimuth_sectors as usize;
    if source.len() != 3
        || receivers.len() != 3 * n
        || n == 0
        || direct.len() != 5 * n
        || length_s.len() != n
        || early.len() != n * config.num_early_bins() * sectors * NUM_BANDS
        || late.len() != n * config.num_late_bins() * NUM_BANDS
        || r.at != body.len()
    {
        return Err(bad("array lengths do not match the config"));
    }
    if !source.iter().chain(&receivers).chain(&direct).chain(&length_s).all(|x| x.is_finite()) {
        return Err(bad("non-finite values"));
    }
    let rir_ok = length_s.iter().all(|&l| l > 0.0 && l <= config.max_duration_s);
    if !rir_ok || direct.chunks_exact(5).any(|d| d[0] <= 0.0) {
        return Err(bad("values out of range"));
    }
    Ok(AcousticField {
        source: Vec3::new(source[0], source[1], source[2]),
        receivers: receivers.chunks_exact(3).map(|c| Vec3::new(c[0], c[1], c[2])).collect(),
        direct: direct
            .chunks_exact(5)
            .map(|d| DirectPath { distance_m: d[0], from: [d[1], d[2], d[3]], visible: d[4] != 0.0 })
            .collect(),
        length_s,
        early,
        late,
        reflections,
        config,
    })
}

struct Reader<'a> {
    bytes: &'a [u8],
    at: usize,
}

impl<'a> Reader<'a> {
    fn take(&mut self, n: usize) -> Result<&'a [u8]> {
        let end = self.at.checked_add(n).filter(|&e| e <= self.bytes.len());
        let end = end.ok_or_else(|| Error::format("acoustic field", "<cache>", "truncated"))?;
        let s = &self.bytes[self.at..end];
        self.at = end;
        Ok(s)
    }
    fn u32(&mut self) -> Result<u32> {
        let mut b = [0u8; 4];
        b.copy_from_slice(self.take(4)?);
        Ok(u32::from_le_bytes(b))
    }
    fn u64(&mut self) -> Result<u64> {
        let mut b = [0u8; 8];
        b.copy_from_slice(self.take(8)?);
        Ok(u64::from_le_bytes(b))
    }
    fn f32s(&mut self) -> Result<Vec<f32>> {
        let n = self.u64()? as usize;
        let raw = self.take(n.checked_mul(4).ok_or_else(|| Error::format("acoustic field", "<cache>", "length"))?)?;
        Ok(raw.chunks_exact(4).map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]])).collect())
    }
}
