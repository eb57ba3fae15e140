//! An on-disk store of traced acoustic fields, so that a second run with the same scenes and
//! configuration starts stepping without tracing them again
//! ([`EnvConfig::cache_dir`](crate::task::EnvConfig::cache_dir)).
//!
//! One file per field, `<dir>/fields/<hash of the key>.field`: a header (magic, format), the key in
//! full (a fingerprint of the code a field depends on, the acoustic configuration, the scene's
//! geometry and materials, the source and receiver positions), the field, and an FNV-1a checksum
//! of everything before it. A file is used only when it reads back whole, its checksum holds and its
//! key equals the query's byte for byte; anything else (truncated, corrupted, written by other code,
//! a hash collision) is traced again and the file replaced. Files are written under a temporary name
//! and renamed, so a reader never sees half a file; two writers of one key write the same bytes.

use super::direct::DirectPath;
use super::{AcousticConfig, AcousticField};
use crate::error::{Error, Result};
use crate::geometry::NUM_BANDS;
use crate::hash::{fnv1a, fnv1a_extend, FNV1A_OFFSET};
use crate::math::Vec3;
use crate::scene::Scene;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

const MAGIC: &[u8; 8] = b"AVSIMFLD";
/// Layout version of the file; bump it when the encoding below changes.
const FORMAT: u32 = 1;

/// Fingerprint of the sources a traced field depends on (tracer, field, direct path, receivers,
/// configuration, meshes, ray casting, materials, bands, seeding, vector maths): any edit of them retires
/// every stored field.
const CODE: u64 = {
    let sources: [&[u8]; 15] = [
        include_bytes!("../seed.rs"),
        include_bytes!("../math.rs"),
        include_bytes!("../geometry/mod.rs"),
        include_bytes!("../geometry/mesh.rs"),
        include_bytes!("tracer.rs"),
        include_bytes!("field.rs"),
        include_bytes!("direct.rs"),
        include_bytes!("receivers.rs"),
        include_bytes!("config.rs"),
        include_bytes!("../geometry/raycast.rs"),
        include_bytes!("../geometry/material.rs"),
        include_bytes!("../geometry/bvh/mod.rs"),
        include_bytes!("../geometry/bvh/build.rs"),
        include_bytes!("../geometry/bvh/lanes.rs"),
        include_bytes!("../geometry/bvh/packet.rs"),
    ];
    let mut hash = FNV1A_OFFSET;
    let mut i = 0;
    while i < sources.len() {
        hash = fnv1a_extend(hash, sources[i]);
        i += 1;
    }
    hash
};

/// What [`FieldStore::trace`] did.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Lookup {
    /// The field was read from its file.
    Hit,
    /// No file: traced and stored.
    Miss,
    /// A file was there but unusable (truncated, corrupted, stale): traced and replaced.
    Replaced,
}

/// Traced fields kept as files under one folder, with counts of the files read and traced.
#[derive(Debug)]
pub struct FieldStore {
    dir: PathBuf,
    hits: AtomicU64,
    misses: AtomicU64,
}

impl FieldStore {
    /// A store in `<dir>/fields/` (created when the first field is written).
    pub fn new(dir: &Path) -> FieldStore {
        FieldStore { dir: dir.join("fields"), hits: AtomicU64::new(0), misses: AtomicU64::new(0) }
    }

    /// (fields read from files, fields traced) so far, as [`SharedCache::stats`](crate::cache::SharedCache::stats).
    pub fn stats(&self) -> (u64, u64) {
        (self.hits.load(Ordering::Relaxed), self.misses.load(Ordering::Relaxed))
    }

    /// The file of the field with key `key`.
    fn path(&self, key: &[u8]) -> PathBuf {
        self.dir.join(format!("{:016x}.field", fnv1a(key)))
    }

    /// The field of `source` heard at `receivers` in `scene`: read from its file when one holds it,
    /// else traced ([`AcousticField::trace`]) and written. A file that cannot be written (a
    /// read-only folder) is an error naming the path; nothing traced is lost by it.
    pub fn trace(
        &self,
        scene: &Scene,
        source: Vec3,
        receivers: &[Vec3],
        config: &AcousticConfig,
    ) -> Result<(AcousticField, Lookup)> {
        let key = key_bytes(scene, source, receivers, config);
        let path = self.path(&key);
        let lookup = match std::fs::read(&path) {
            Ok(bytes) => match decode(&bytes, &key, config, source, receivers) {
                Some(field) => {
                    self.hits.fetch_add(1, Ordering::Relaxed);
                    return Ok((field, Lookup::Hit));
                }
                None => Lookup::Replaced,
            },
            Err(_) => Lookup::Miss,
        };
        self.misses.fetch_add(1, Ordering::Relaxed);
        let field = AcousticField::trace(scene, source, receivers, config)?;
        self.write(&path, &encode(&key, &field))?;
        Ok((field, lookup))
    }

    fn write(&self, path: &Path, bytes: &[u8]) -> Result<()> {
        let io = |e: std::io::Error| Error::invalid("cache_dir", self.dir.display(), format!("cannot write: {e}"));
        std::fs::create_dir_all(&self.dir).map_err(io)?;
        // Unique per process and thread, so concurrent writers never share a temporary file.
        let tmp = path.with_extension(format!("tmp-{}-{:?}", std::process::id(), std::thread::current().id()));
        std::fs::write(&tmp, bytes).map_err(io)?;
        std::fs::rename(&tmp, path).map_err(|e| {
            let _ = std::fs::remove_file(&tmp);
            io(e)
        })
    }
}

/// Everything a traced field depends on besides the code, as bytes.
fn key_bytes(scene: &Scene, source: Vec3, receivers: &[Vec3], config: &AcousticConfig) -> Vec<u8> {
    let mut key = Vec::new();
    key.extend_from_slice(&CODE.to_le_bytes());
    // Debug prints every field, floats in their shortest round-trip form: exact.
    let config = format!("{config:?}");
    put_len(&mut key, config.len());
    key.extend_from_slice(config.as_bytes());
    let mesh = &scene.mesh;
    let mut geometry = FNV1A_OFFSET;
    for p in &mesh.positions {
        geometry = fnv1a_extend(geometry, &vec3_bytes(*p));
    }
    for (t, m) in mesh.triangles.iter().zip(&mesh.triangle_materials) {
        for i in t {
            geometry = fnv1a_extend(geometry, &i.to_le_bytes());
        }
        geometry = fnv1a_extend(geometry, &m.to_le_bytes());
    }
    for material in &mesh.materials {
        for x in material.absorption.iter().chain([&material.scattering]) {
            geometry = fnv1a_extend(geometry, &x.to_le_bytes());
        }
    }
    key.extend_from_slice(&geometry.to_le_bytes());
    key.extend_from_slice(&vec3_bytes(source));
    put_len(&mut key, receivers.len());
    for r in receivers {
        key.extend_from_slice(&vec3_bytes(*r));
    }
    key
}

fn vec3_bytes(v: Vec3) -> [u8; 12] {
    let mut out = [0u8; 12];
    for (chunk, x) in out.chunks_exact_mut(4).zip(v.to_array()) {
        chunk.copy_from_slice(&x.to_le_bytes());
    }
    out
}

fn put_len(out: &mut Vec<u8>, len: usize) {
    out.extend_from_slice(&(len as u64).to_le_bytes());
}

fn put_f32s(out: &mut Vec<u8>, values: &[f32]) {
    put_len(out, values.len());
    for v in values {
        out.extend_from_slice(&v.to_le_bytes());
    }
}

/// The file's bytes: magic, format, key, field, checksum.
fn encode(key: &[u8], field: &AcousticField) -> Vec<u8> {
    let mut out = Vec::with_capacity(key.len() + 4 * (field.early.len() + field.late.len()) + 1024);
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&FORMAT.to_le_bytes());
    put_len(&mut out, key.len());
    out.extend_from_slice(key);
    put_len(&mut out, field.direct.len());
    for d in &field.direct {
        out.extend_from_slice(&d.distance_m.to_le_bytes());
        for x in d.from {
            out.extend_from_slice(&x.to_le_bytes());
        }
        out.push(u8::from(d.visible));
    }
    put_f32s(&mut out, &field.early);
    put_f32s(&mut out, &field.late);
    put_f32s(&mut out, &field.length_s);
    out.extend_from_slice(&field.reflections.to_le_bytes());
    let checksum = fnv1a(&out);
    out.extend_from_slice(&checksum.to_le_bytes());
    out
}

/// Reads a little-endian file front to back; every read is bounds-checked.
struct Reader<'a> {
    bytes: &'a [u8],
}

impl<'a> Reader<'a> {
    fn take(&mut self, n: usize) -> Option<&'a [u8]> {
        if n > self.bytes.len() {
            return None;
        }
        let (head, rest) = self.bytes.split_at(n);
        self.bytes = rest;
        Some(head)
    }

    fn array<const N: usize>(&mut self) -> Option<[u8; N]> {
        self.take(N)?.try_into().ok()
    }

    fn len(&mut self) -> Option<usize> {
        usize::try_from(u64::from_le_bytes(self.array()?)).ok()
    }

    fn f32(&mut self) -> Option<f32> {
        Some(f32::from_le_bytes(self.array()?))
    }

    fn f32s(&mut self) -> Option<Vec<f32>> {
        let n = self.len()?;
        let bytes = self.take(n.checked_mul(4)?)?;
        Some(bytes.chunks_exact(4).map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]])).collect())
    }
}

/// The field in `bytes`, or `None` unless the file is whole, its checksum holds and its key is `key`.
fn decode(
    bytes: &[u8],
    key: &[u8],
    config: &AcousticConfig,
    source: Vec3,
    receivers: &[Vec3],
) -> Option<AcousticField> {
    let (body, checksum) = bytes.split_at_checked(bytes.len().checked_sub(8)?)?;
    if u64::from_le_bytes(checksum.try_into().ok()?) != fnv1a(body) {
        return None;
    }
    let mut r = Reader { bytes: body };
    if r.take(MAGIC.len())? != MAGIC || u32::from_le_bytes(r.array()?) != FORMAT {
        return None;
    }
    let key_len = r.len()?;
    if r.take(key_len)? != key {
        return None;
    }
    let n = r.len()?;
    if n != receivers.len() {
        return None;
    }
    let direct = (0..n)
        .map(|_| {
            let distance_m = r.f32()?;
            let from = [r.f32()?, r.f32()?, r.f32()?];
            let visible = r.array::<1>()?[0] != 0;
            Some(DirectPath { distance_m, from, visible })
        })
        .collect::<Option<Vec<_>>>()?;
    let (early, late, length_s) = (r.f32s()?, r.f32s()?, r.f32s()?);
    let reflections = u64::from_le_bytes(r.array()?);
    // The lengths `AcousticField::early` / `late` slice by: a file that passed its checksum with
    // other lengths is still not trusted.
    let early_len = n * config.num_early_bins() * config.azimuth_sectors as usize * NUM_BANDS;
    let late_len = n * config.num_late_bins() * NUM_BANDS;
    if !r.bytes.is_empty() || length_s.len() != n || early.len() != early_len || late.len() != late_len {
        return None;
    }
    Some(AcousticField {
        config: config.clone(),
        source,
        receivers: receivers.to_vec(),
        direct,
        early,
        late,
        length_s,
        reflections,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A store in a fresh folder and a small room to trace in.
    struct Fixture {
        dir: tempfile::TempDir,
        store: FieldStore,
        scene: Scene,
        source: Vec3,
        receivers: Vec<Vec3>,
        config: AcousticConfig,
    }

    fn fixture() -> Fixture {
        let dir = tempfile::tempdir().unwrap();
        let store = FieldStore::new(dir.path());
        let scene = Scene::shoebox([4.0, 2.5, 3.0], &[0.2]).unwrap();
        let receivers = vec![Vec3::new(1.0, 1.25, 1.0), Vec3::new(3.0, 1.25, 2.0), Vec3::new(2.0, 1.25, 2.5)];
        Fixture { dir, store, scene, source: Vec3::new(2.0, 1.25, 1.0), receivers, config: AcousticConfig::fast() }
    }

    fn only_file(dir: &Path) -> PathBuf {
        let files: Vec<PathBuf> = std::fs::read_dir(dir.join("fields")).unwrap().map(|e| e.unwrap().path()).collect();
        assert_eq!(files.len(), 1, "{files:?}");
        files[0].clone()
    }

    #[test]
    fn a_stored_field_reads_back_equal_to_a_fresh_trace() {
        let Fixture { store, scene, source, receivers, config, .. } = fixture();
        let (first, lookup) = store.trace(&scene, source, &receivers, &config).unwrap();
        assert_eq!(lookup, Lookup::Miss);
        let (again, lookup) = store.trace(&scene, source, &receivers, &config).unwrap();
        assert_eq!(lookup, Lookup::Hit);
        assert_eq!(again, first);
        assert_eq!(first, AcousticField::trace(&scene, source, &receivers, &config).unwrap());
    }

    #[test]
    fn corrupted_or_truncated_files_are_traced_again_and_replaced() {
        let Fixture { dir, store, scene, source, receivers, config } = fixture();
        let (fresh, _) = store.trace(&scene, source, &receivers, &config).unwrap();
        let path = only_file(dir.path());
        let good = std::fs::read(&path).unwrap();
        let mut flipped = good.clone();
        let middle = flipped.len() / 2;
        flipped[middle] ^= 0x10;
        for bad in [flipped, good[..good.len() - 5].to_vec(), Vec::new(), b"AVSIMFLD".to_vec()] {
            std::fs::write(&path, &bad).unwrap();
            let (field, lookup) = store.trace(&scene, source, &receivers, &config).unwrap();
            assert_eq!(lookup, Lookup::Replaced);
            assert_eq!(field, fresh);
            assert_eq!(std::fs::read(&path).unwrap(), good, "the file is rewritten whole");
        }
    }

    #[test]
    fn another_key_never_reads_a_file_written_for_one() {
        let Fixture { dir, store, scene, source, receivers, config } = fixture();
        store.trace(&scene, source, &receivers, &config).unwrap();
        let path = only_file(dir.path());
        // A moved source, under the first key's file name (as a hash collision would put it).
        let moved = Vec3::new(2.5, 1.25, 1.0);
        let other = store.path(&key_bytes(&scene, moved, &receivers, &config));
        std::fs::copy(&path, &other).unwrap();
        let (field, lookup) = store.trace(&scene, moved, &receivers, &config).unwrap();
        assert_eq!(lookup, Lookup::Replaced);
        assert_eq!(field, AcousticField::trace(&scene, moved, &receivers, &config).unwrap());
        // Other configurations and geometry give other keys.
        let mut seeded = config.clone();
        seeded.seed += 1;
        assert_ne!(key_bytes(&scene, source, &receivers, &seeded), key_bytes(&scene, source, &receivers, &config));
        let wider = Scene::shoebox([4.5, 2.5, 3.0], &[0.2]).unwrap();
        assert_ne!(key_bytes(&wider, source, &receivers, &config), key_bytes(&scene, source, &receivers, &config));
    }

    #[test]
    fn an_unwritable_folder_is_an_error_naming_it() {
        let Fixture { dir, scene, source, receivers, config, .. } = fixture();
        let blocker = dir.path().join("file");
        std::fs::write(&blocker, b"").unwrap();
        let err = FieldStore::new(&blocker).trace(&scene, source, &receivers, &config).unwrap_err();
        assert!(err.to_string().contains("cache_dir"), "{err}");
    }
}
