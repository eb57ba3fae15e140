//! A bounded LRU map shared by the envs of a batch, computing each missing value once.
//!
//! Values are computed outside the map's lock, so a slow computation (tracing an acoustic field,
//! building a scene) blocks only the threads that need that same key; a second thread asking for a
//! key already being computed waits for the first instead of doing the work again.

use lru::LruCache;
use parking_lot::Mutex;
use std::hash::Hash;
use std::num::NonZeroUsize;
use std::sync::{Arc, OnceLock};

/// A value being computed or computed: `None` inside once the computation failed.
type Slot<V> = Arc<OnceLock<Option<Arc<V>>>>;

/// LRU of `Arc<V>` keyed by `K`, with at most `capacity` entries.
pub struct SharedCache<K: Hash + Eq, V> {
    entries: Mutex<LruCache<K, Slot<V>>>,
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
        let cell = {
            let mut entries = self.entries.lock();
            match entries.get(key) {
                Some(cell) => cell.clone(),
                None => {
                    let cell = Arc::new(OnceLock::new());
                    entries.put(key.clone(), cell.clone());
                    cell
                }
            }
        };
        // One thread runs `compute` for this cell; others asking meanwhile block until it is set.
        let mut compute = Some(compute);
        let mut error = None;
        let value = cell.get_or_init(|| match compute.take().map(|f| f()) {
            Some(Ok(v)) => Some(Arc::new(v)),
            Some(Err(e)) => {
                error = Some(e);
                None
            }
            None => None,
        });
        if let Some(e) = error {
            self.entries.lock().pop(key);
            return Err(e);
        }
        match (value.as_ref(), compute) {
            (Some(v), None) => {
                self.misses.fetch_add(1, Relaxed);
                Ok(v.clone())
            }
            (Some(v), Some(_)) => {
                self.hits.fetch_add(1, Relaxed);
                Ok(v.clone())
            }
            // Another thread's computation failed: try ourselves, uncached.
            (None, Some(f)) => f().map(Arc::new),
            (None, None) => unreachable!("a failed computation of this thread returned above"),
        }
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
