//! The one cache type of avsim: a bounded LRU map shared between threads, bounded in entries and,
//! optionally, in weight (bytes).
//!
//! Values are computed with no lock held. A computation may itself run rayon work (tracing an
//! acoustic field, rendering a scene's frames), and while it waits the thread may pick up another
//! env's job asking for the same key: holding a lock or a once-cell across the computation would
//! deadlock there. Instead two threads may compute the same value at once; every value is a pure
//! function of its key, so the first one stored is kept and the other is dropped, and what an env
//! observes never depends on which thread won.

use crate::error::{Error, Result};
use lru::LruCache;
use parking_lot::Mutex;
use std::hash::Hash;
use std::sync::atomic::{AtomicU64, Ordering::Relaxed};
use std::sync::Arc;

/// LRU of `Arc<V>` keyed by `K`, holding at most `max_entries` values of total weight at most
/// `max_weight` (weights from the cache's weigh function, e.g. bytes).
pub struct SharedCache<K: Hash + Eq, V> {
    inner: Mutex<Inner<K, V>>,
    max_entries: usize,
    max_weight: usize,
    weigh: fn(&V) -> usize,
    hits: AtomicU64,
    misses: AtomicU64,
}

struct Inner<K: Hash + Eq, V> {
    lru: LruCache<K, Arc<V>>,
    weight: usize,
}

impl<K: Hash + Eq + Clone, V> SharedCache<K, V> {
    /// A cache of at most `max_entries` values (at least one), whatever they weigh.
    pub fn new(max_entries: usize) -> Self {
        SharedCache::build(max_entries.max(1), usize::MAX, |_| 0)
    }

    /// A cache of at most `max_entries` values whose `weigh`ts add up to at most `max_weight`.
    /// Both bounds must be at least 1 (use [`usize::MAX`] for "no bound" on one of them).
    pub fn weighted(max_entries: usize, max_weight: usize, weigh: fn(&V) -> usize) -> Result<Self> {
        if max_entries == 0 {
            return Err(Error::invalid("max_entries", max_entries, "expected at least 1 entry"));
        }
        if max_weight == 0 {
            return Err(Error::invalid("max_weight", max_weight, "expected at least 1"));
        }
        Ok(SharedCache::build(max_entries, max_weight, weigh))
    }

    fn build(max_entries: usize, max_weight: usize, weigh: fn(&V) -> usize) -> Self {
        SharedCache {
            inner: Mutex::new(Inner { lru: LruCache::unbounded(), weight: 0 }),
            max_entries,
            max_weight,
            weigh,
            hits: AtomicU64::new(0),
            misses: AtomicU64::new(0),
        }
    }

    /// The value stored under `key`, marking it most recently used; counts a hit or a miss.
    pub fn get(&self, key: &K) -> Option<Arc<V>> {
        let found = self.inner.lock().lru.get(key).cloned();
        let counter = if found.is_some() { &self.hits } else { &self.misses };
        counter.fetch_add(1, Relaxed);
        found
    }

    /// Stores `value` under `key` unless a value is stored there already (then that one is kept:
    /// both are the same pure function of the key), evicts least recently used values until both
    /// bounds hold, and returns the stored value. A value heavier than `max_weight` is returned
    /// but not stored.
    pub fn insert(&self, key: K, value: Arc<V>) -> Arc<V> {
        let weight = (self.weigh)(&value);
        if weight > self.max_weight {
            return value;
        }
        let mut inner = self.inner.lock();
        if let Some(first) = inner.lru.get(&key) {
            return first.clone();
        }
        inner.lru.put(key, value.clone());
        inner.weight += weight;
        while inner.lru.len() > self.max_entries || inner.weight > self.max_weight {
            match inner.lru.pop_lru() {
                Some((_, old)) => inner.weight -= (self.weigh)(&old),
                None => break,
            }
        }
        value
    }

    /// The value for `key`, computed by `compute` (with no lock held) if absent, then stored.
    /// Errors are not cached.
    pub fn get_or_try_insert<E>(&self, key: &K, compute: impl FnOnce() -> Result<V, E>) -> Result<Arc<V>, E> {
        if let Some(value) = self.get(key) {
            return Ok(value);
        }
        let value = Arc::new(compute()?);
        Ok(self.insert(key.clone(), value))
    }

    /// (hits, misses) of lookups since creation.
    pub fn stats(&self) -> (u64, u64) {
        (self.hits.load(Relaxed), self.misses.load(Relaxed))
    }

    /// Number of values held.
    pub fn len(&self) -> usize {
        self.inner.lock().lru.len()
    }

    /// Whether the cache holds nothing.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Total weight of the values held.
    pub fn weight(&self) -> usize {
        self.inner.lock().weight
    }

    /// Drops every value (the counters keep counting).
    pub fn clear(&self) {
        let mut inner = self.inner.lock();
        inner.lru.clear();
        inner.weight = 0;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn weighted(max_entries: usize, max_weight: usize) -> SharedCache<u32, Vec<u8>> {
        SharedCache::weighted(max_entries, max_weight, Vec::len).unwrap()
    }

    #[test]
    fn evicts_least_recently_used_first() {
        let cache = SharedCache::new(2);
        cache.insert(1, Arc::new(1));
        cache.insert(2, Arc::new(2));
        assert!(cache.get(&1).is_some()); // 1 is now more recent than 2
        cache.insert(3, Arc::new(3));
        assert!(cache.get(&2).is_none(), "2 was the least recently used");
        assert!(cache.get(&1).is_some() && cache.get(&3).is_some());
        assert_eq!(cache.len(), 2);
    }

    #[test]
    fn the_weight_bound_holds_and_the_first_value_stored_is_kept() {
        let cache = weighted(100, 40);
        for k in 0..10 {
            cache.insert(k, Arc::new(vec![0; 12]));
            assert!(cache.weight() <= 40);
        }
        assert_eq!((cache.len(), cache.weight()), (3, 36));
        cache.insert(99, Arc::new(vec![0; 44])); // heavier than the whole bound: never stored
        assert_eq!(cache.len(), 3);
        let kept = cache.insert(9, Arc::new(vec![1; 4]));
        assert_eq!(*kept, vec![0; 12], "an equal key keeps its first value");
        assert!(cache.get(&0).is_none());
        let mut computed = 0;
        for _ in 0..3 {
            let v = cache
                .get_or_try_insert(&42, || {
                    computed += 1;
                    Ok::<_, Error>(vec![4; 2])
                })
                .unwrap();
            assert_eq!(*v, vec![4; 2]);
        }
        assert_eq!(computed, 1);
        let (hits, misses) = cache.stats();
        assert_eq!((hits, misses), (2, 2));
        assert!(cache.get_or_try_insert(&77, || Err(Error::State("no".into()))).is_err());
        assert!(cache.get(&77).is_none(), "errors are not cached");
        cache.clear();
        assert!(cache.is_empty() && cache.weight() == 0);
        assert!(SharedCache::<u8, Vec<u8>>::weighted(0, 1, Vec::len).is_err());
        assert!(SharedCache::<u8, Vec<u8>>::weighted(1, 0, Vec::len).is_err());
    }

    #[test]
    fn shared_between_threads() {
        let cache = Arc::new(SharedCache::new(8));
        std::thread::scope(|s| {
            for t in 0..4u32 {
                let cache = cache.clone();
                s.spawn(move || {
                    for k in 0..100u32 {
                        cache.get_or_try_insert(&(t, k % 2), || Ok::<_, Error>(t * 10 + k % 2)).unwrap();
                    }
                });
            }
        });
        assert_eq!(cache.len(), 8);
        let (hits, misses) = cache.stats();
        assert_eq!(hits + misses, 400);
        assert_eq!(misses, 8);
    }
}
