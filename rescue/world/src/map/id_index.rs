//! GML ids to the dense indices of a map's nodes, edges or areas. Maps number their nodes, edges and
//! areas in runs (from 1, or from some base), so a table indexed by the id's distance from the
//! first one holds nearly all of them, and ids far from the run go to a hash map. A table
//! look-up touches memory in the order the ids come, where a hash map spreads them over all of
//! it: with a million nodes, those cache misses were most of the builder's time.

use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hasher};

/// A GML id (the model's `GmlId`).
type GmlId = u32;

/// The hash map of the ids off the run. Std's SipHash guards against chosen keys, which local
/// map files need not fear; this hasher mixes the integer with the SplitMix64 finaliser instead
/// (still well spread for any id pattern).
type IdMap<V> = HashMap<GmlId, V, BuildHasherDefault<IdHasher>>;

#[derive(Default)]
struct IdHasher(u64);

impl Hasher for IdHasher {
    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 = (self.0 << 8) ^ u64::from(b) ^ (self.0 >> 56);
        }
    }

    fn write_u32(&mut self, n: u32) {
        self.0 = (self.0 << 32) ^ u64::from(n);
    }

    fn finish(&self) -> u64 {
        splitmix::mix(self.0.wrapping_add(splitmix::GOLDEN_GAMMA))
    }
}

/// See the module documentation. Every id within the table's range is in the table.
#[derive(Debug, Clone)]
pub(crate) struct IdIndex<V> {
    /// The id of `table[0]`.
    base: GmlId,
    table: Vec<Option<V>>,
    /// The ids outside the table's range.
    spread: IdMap<V>,
    len: usize,
}

impl<V> Default for IdIndex<V> {
    fn default() -> IdIndex<V> {
        IdIndex { base: 0, table: Vec::new(), spread: IdMap::default(), len: 0 }
    }
}

/// How much larger than the ids it holds the table may grow, beyond a small start.
const SLACK: usize = 2;
const START: usize = 1 << 10;

impl<V: Copy> IdIndex<V> {
    pub fn get(&self, id: GmlId) -> Option<V> {
        match self.slot(id) {
            Some(i) => self.table[i],
            None => self.spread.get(&id).copied(),
        }
    }

    /// Adds `id` with `value`, or gives the value it already has.
    pub fn insert_new(&mut self, id: GmlId, value: V) -> Result<(), V> {
        if self.table.is_empty() && self.len == 0 {
            self.base = id;
        }
        let offset = id.checked_sub(self.base).map(|o| o as usize);
        if let Some(offset) = offset.filter(|&o| o >= self.table.len() && o < SLACK * self.len + START) {
            self.grow(offset + 1);
        }
        match self.slot(id) {
            Some(i) => match self.table[i] {
                Some(first) => return Err(first),
                None => self.table[i] = Some(value),
            },
            None => {
                if let Some(&first) = self.spread.get(&id) {
                    return Err(first);
                }
                self.spread.insert(id, value);
            }
        }
        self.len += 1;
        Ok(())
    }

    /// The position of `id` in the table, if the table covers it.
    fn slot(&self, id: GmlId) -> Option<usize> {
        let offset = id.checked_sub(self.base)? as usize;
        (offset < self.table.len()).then_some(offset)
    }

    /// Widens the table to at least `len` slots (doubling, so that a run costs linear time),
    /// taking in the spread ids it comes to cover.
    fn grow(&mut self, len: usize) {
        let old = self.table.len();
        let new = len.max(old * 2).min(GmlId::MAX as usize - self.base as usize + 1);
        self.table.resize(new, None);
        let (base, end) = (u64::from(self.base) + old as u64, u64::from(self.base) + new as u64);
        let covered: Vec<GmlId> =
            self.spread.keys().copied().filter(|&id| (base..end).contains(&u64::from(id))).collect();
        for id in covered {
            if let Some(value) = self.spread.remove(&id) {
                self.table[(id - self.base) as usize] = Some(value);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn runs_and_strays_are_found_alike() {
        let mut index = IdIndex::default();
        // A stray far above the run, then the run, which comes to cover ids that were stray.
        let ids: Vec<GmlId> = [310_001, 5_000, 4_000_000_000, 0]
            .into_iter()
            .chain(310_002..312_000)
            .chain([GmlId::MAX, 309_000])
            .chain((312_000..320_000).rev())
            .collect();
        for (i, &id) in ids.iter().enumerate() {
            assert_eq!(index.insert_new(id, i), Ok(()), "id {id}");
        }
        for (i, &id) in ids.iter().enumerate() {
            assert_eq!(index.get(id), Some(i), "id {id}");
            assert_eq!(index.insert_new(id, 0), Err(i), "id {id} again");
        }
        for absent in [1, 4_999, 309_999, 320_000, 3_999_999_999, GmlId::MAX - 1] {
            assert_eq!(index.get(absent), None, "id {absent}");
        }
        assert!(index.table.len() < 4 * ids.len() + START, "the table stays close to the ids held");
    }
}
