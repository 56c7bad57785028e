//! GP's fitness cache: scores by a 128-bit hash of a tree's canonical string form,
//! at most a fixed number of them, the least recently used evicted first, so a run of any
//! length holds a bounded amount. Before, every distinct tree's string (about 2.5 KB with
//! its score) stayed for the whole run: 1.45 MB/s on `solve`.

use bt_core::prelude::*;
use lru::LruCache;
use std::num::NonZeroUsize;

/// The cache key: 128 bits of xxh3 over the canonical string form (a collision among even
/// 10^9 trees has a chance near 10^-21).
pub(crate) type Key = u128;

/// The key of a tree's canonical string form.
pub(crate) fn key_of(text: &str) -> Key {
    xxhash_rust::xxh3::xxh3_128(text.as_bytes())
}

/// Scores of trees already simulated; `capacity` 0 keeps none.
pub(crate) struct FitnessCache {
    scores: Option<LruCache<Key, Score>>,
    lookups: u64,
    hits: u64,
}

impl FitnessCache {
    /// A cache holding at most `capacity` scores.
    pub(crate) fn new(capacity: usize) -> Self {
        FitnessCache {
            scores: NonZeroUsize::new(capacity).map(LruCache::new),
            lookups: 0,
            hits: 0,
        }
    }

    /// The score of `key`; a hit becomes the most recently used.
    pub(crate) fn get(&mut self, key: Key) -> Option<Score> {
        self.scores.as_mut()?.get(&key).cloned()
    }

    /// Counts `trees` asked for, of which `hits` needed no episode.
    pub(crate) fn record(&mut self, trees: u64, hits: u64) {
        self.lookups += trees;
        self.hits += hits;
    }

    /// Whether `key` is held, without counting or promoting it.
    pub(crate) fn contains(&self, key: Key) -> bool {
        self.scores.as_ref().is_some_and(|s| s.contains(&key))
    }

    /// Keeps `score` for `key`, evicting the least recently used when full.
    pub(crate) fn insert(&mut self, key: Key, score: Score) {
        if let Some(s) = self.scores.as_mut() {
            s.put(key, score);
        }
    }

    /// Scores held.
    pub(crate) fn len(&self) -> usize {
        self.scores.as_ref().map_or(0, LruCache::len)
    }

    /// Share of the trees asked for since the start that needed no episode (0 before any).
    pub(crate) fn hit_rate(&self) -> f64 {
        match self.lookups {
            0 => 0.0,
            n => self.hits as f64 / n as f64,
        }
    }
}
