//! A bounded LRU map shared by the envs of a batch.
//!
//! Values are computed with no lock held. A computation may itself run rayon work (tracing an
//! acoustic field, rendering a scene's frames), and while it waits the thread may pick up another
//! env's job asking for the same key: holding a lock or a once-cell across the computation would
//! deadlock there. Instead two threads may compute the same value at once; every value is a pure
//! function of its key, so the first one stored is kept and the other is dropped, and what an env
//! observes never depends on which thread won.

use lru::LruCache;
use parking_lot::Mutex;
use std::hash::Hash;
use std::num::NonZeroUsize;
use std::sync::Arc;

/// LRU of `Arc<V>` keyed by `K`, with at most `capacity` entries.
pub struct SharedCache<K: Hash + Eq, V> {
    entries: Mutex<LruCache<K, Arc<V>>>,
    hits: std::sync::atomic::AtomicU64,
    misses: std::sync::atomic::AtomicU64,
}

impl<K: Hash + Eq + Clone, V> SharedCache<K, V> {
    /// An empty cache holding at most `capacity` values (at least one).
    pub fn new(capacity: usize) -> Self {
        let capacity = NonZeroUsize::new(capacity.max(1)).unwrap_or(NonZeroUsize::MIN);
        SharedCache {
            entries: Mutex::new(LruCache::new(capacity)),
            hits: Default::default(),
            misses: Default::default(),
        }
    }

    /// The value for `key`, computed by `compute` if absent. Errors are not cached.
    pub fn get_or_try_insert<E>(&self, key: &K, compute: impl FnOnce() -> Result<V, E>) -> Result<Arc<V>, E> {
        use std::sync::atomic::Ordering::Relaxed;
        if let Some(value) = self.entries.lock().get(key) {
            self.hits.fetch_add(1, Relaxed);
            return Ok(value.clone());
        }
        let value = Arc::new(compute()?);
        self.misses.fetch_add(1, Relaxed);
        let mut entries = self.entries.lock();
        if let Some(first) = entries.get(key) {
            return Ok(first.clone());
        }
        entries.put(key.clone(), value.clone());
        Ok(value)
    }

    /// (hits, misses) since creation.
    pub fn stats(&self) -> (u64, u64) {
        use std::sync::atomic::Ordering::Relaxed;
        (self.hits.load(Relaxed), self.misses.load(Relaxed))
    }

    /// Number of entries held.
    pub fn len(&self) -> usize {
        self.entries.lock().len()
    }

    /// Whether the cache holds nothing.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}
