//! A bounded LRU cache of rendered frames, shared between threads.
//!
//! Poses are discrete (node × 4 headings), so steady-state stepping re-renders the same frames;
//! keyed by e.g. `(scene id, node, heading, CameraSpec, Sensors)` the cache makes them nearly free.
//! Bounded both in frames and in bytes; the least recently used frames go first.

use super::renderer::Frame;
use crate::error::{Error, Result};
use lru::LruCache;
use parking_lot::Mutex;
use std::hash::Hash;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;

/// Thread-safe LRU of frames with hit/miss counters.
pub struct FrameCache<K: Hash + Eq> {
    inner: Mutex<Inner<K>>,
    max_frames: usize,
    max_bytes: usize,
    hits: AtomicU64,
    misses: AtomicU64,
}

struct Inner<K: Hash + Eq> {
    lru: LruCache<K, Arc<Frame>>,
    bytes: usize,
}

impl<K: Hash + Eq> FrameCache<K> {
    /// A cache holding at most `max_frames` frames and `max_bytes` bytes of image data.
    /// Both must be at least 1 (use [`usize::MAX`] for "no bound" on one of them).
    pub fn new(max_frames: usize, max_bytes: usize) -> Result<Self> {
        if max_frames == 0 {
            return Err(Error::invalid("max_frames", max_frames, "expected at least 1 frame"));
        }
        if max_bytes == 0 {
            return Err(Error::invalid("max_bytes", max_bytes, "expected at least 1 byte"));
        }
        Ok(FrameCache {
            inner: Mutex::new(Inner { lru: LruCache::unbounded(), bytes: 0 }),
            max_frames,
            max_bytes,
            hits: AtomicU64::new(0),
            misses: AtomicU64::new(0),
        })
    }

    /// The frame stored under `key`, marking it most recently used; counts a hit or a miss.
    pub fn get(&self, key: &K) -> Option<Arc<Frame>> {
        let found = self.inner.lock().lru.get(key).cloned();
        let counter = if found.is_some() { &self.hits } else { &self.misses };
        counter.fetch_add(1, Ordering::Relaxed);
        found
    }

    /// Stores `frame` under `key` (replacing any previous one), then evicts least recently used
    /// frames until both bounds hold. A frame larger than `max_bytes` is not stored.
    pub fn insert(&self, key: K, frame: Arc<Frame>) {
        let size = frame.bytes();
        if size > self.max_bytes {
            return;
        }
        let mut inner = self.inner.lock();
        if let Some(old) = inner.lru.put(key, frame) {
            inner.bytes -= old.bytes();
        }
        inner.bytes += size;
        while inner.lru.len() > self.max_frames || inner.bytes > self.max_bytes {
            match inner.lru.pop_lru() {
                Some((_, old)) => inner.bytes -= old.bytes(),
                None => break,
            }
        }
    }

    /// The cached frame for `key`, or `render()`'s result, stored before it is returned.
    /// Rendering runs without the lock held, so two threads may render the same frame once each.
    pub fn get_or_render(&self, key: K, render: impl FnOnce() -> Result<Frame>) -> Result<Arc<Frame>> {
        if let Some(frame) = self.get(&key) {
            return Ok(frame);
        }
        let frame = Arc::new(render()?);
        self.insert(key, frame.clone());
        Ok(frame)
    }

    /// Number of lookups that found a frame.
    pub fn hits(&self) -> u64 {
        self.hits.load(Ordering::Relaxed)
    }

    /// Number of lookups that found nothing.
    pub fn misses(&self) -> u64 {
        self.misses.load(Ordering::Relaxed)
    }

    /// Frames currently stored.
    pub fn len(&self) -> usize {
        self.inner.lock().lru.len()
    }

    /// Whether no frame is stored.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Bytes of image data currently stored.
    pub fn bytes(&self) -> usize {
        self.inner.lock().bytes
    }

    /// Drops every frame (the counters keep counting).
    pub fn clear(&self) {
        let mut inner = self.inner.lock();
        inner.lru.clear();
        inner.bytes = 0;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frame(pixels: usize) -> Arc<Frame> {
        Arc::new(Frame { depth: Some(vec![pixels as f32; pixels]), rgb: None })
    }

    #[test]
    fn evicts_least_recently_used_first() {
        let cache = FrameCache::new(2, usize::MAX).unwrap();
        cache.insert(1, frame(1));
        cache.insert(2, frame(2));
        assert!(cache.get(&1).is_some()); // 1 is now more recent than 2
        cache.insert(3, frame(3));
        assert!(cache.get(&2).is_none(), "2 was the least recently used");
        assert!(cache.get(&1).is_some() && cache.get(&3).is_some());
        assert_eq!(cache.len(), 2);
    }

    #[test]
    fn byte_bound_holds_and_counters_count() {
        let cache = FrameCache::new(100, 40).unwrap(); // 10 depth pixels
        for k in 0..10 {
            cache.insert(k, frame(3)); // 12 bytes each
            assert!(cache.bytes() <= 40);
        }
        assert_eq!(cache.len(), 3);
        assert_eq!(cache.bytes(), 36);
        cache.insert(99, frame(11)); // 44 bytes: never stored
        assert_eq!(cache.len(), 3);
        cache.insert(9, frame(1)); // replacing updates the byte count
        assert_eq!(cache.bytes(), 28);
        assert!(cache.get(&0).is_none());
        assert!(cache.get(&9).is_some());
        assert_eq!((cache.hits(), cache.misses()), (1, 1));
        let mut renders = 0;
        for _ in 0..3 {
            let f = cache
                .get_or_render(42, || {
                    renders += 1;
                    Ok(Frame { depth: Some(vec![4.2]), rgb: None })
                })
                .unwrap();
            assert_eq!(f.depth.as_deref(), Some(&[4.2][..]));
        }
        assert_eq!(renders, 1);
        assert_eq!((cache.hits(), cache.misses()), (3, 2));
        cache.clear();
        assert!(cache.is_empty() && cache.bytes() == 0);
        assert!(FrameCache::<u8>::new(0, 1).is_err() && FrameCache::<u8>::new(1, 0).is_err());
    }

    #[test]
    fn shared_between_threads() {
        let cache = Arc::new(FrameCache::new(8, usize::MAX).unwrap());
        std::thread::scope(|s| {
            for t in 0..4 {
                let cache = cache.clone();
                s.spawn(move || {
                    for k in 0..100 {
                        cache.get_or_render((t, k % 4), || Ok((*frame(2)).clone())).unwrap();
                    }
                });
            }
        });
        assert_eq!(cache.len(), 8);
        assert_eq!(cache.hits() + cache.misses(), 400);
        assert_eq!(cache.misses(), 16);
    }
}
