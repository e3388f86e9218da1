//! An open list: entries come out lowest key first, and in the order they went in among equal
//! keys, which makes searches deterministic.

use std::collections::{BTreeMap, VecDeque};

/// Entries bucketed by key, first in first out within a bucket.
#[derive(Debug, Clone)]
pub struct OpenList<K, T> {
    buckets: BTreeMap<K, VecDeque<T>>,
    len: usize,
}

impl<K: Ord, T> OpenList<K, T> {
    pub fn new() -> OpenList<K, T> {
        OpenList { buckets: BTreeMap::new(), len: 0 }
    }

    pub fn push(&mut self, key: K, entry: T) {
        self.buckets.entry(key).or_default().push_back(entry);
        self.len += 1;
    }

    /// The earliest entry of the lowest key.
    pub fn pop(&mut self) -> Option<T> {
        let mut bucket = self.buckets.first_entry()?;
        let entry = bucket.get_mut().pop_front().expect("empty buckets are removed");
        if bucket.get().is_empty() {
            bucket.remove();
        }
        self.len -= 1;
        Some(entry)
    }

    pub fn is_empty(&self) -> bool {
        self.len == 0
    }
}
