//! The map from GOCAD file ids (`VRTX`/`PVRTX`/`ATOM` ids, any non-negative integer,
//! any order, gaps allowed) to vertex indices (0-based, file order).

use std::collections::HashMap;

/// Map from file ids to vertex indices: a dense table while ids stay compact (at most
/// about twice the vertex count), a hash map for the others.
#[derive(Debug, Default)]
pub(super) struct IdMap {
    dense: Vec<u32>,
    sparse: HashMap<u64, usize>,
}

/// An empty slot of the dense table.
const NO_INDEX: u32 = u32::MAX;

impl IdMap {
    /// Map `id` to vertex `idx`, the object having `count` vertices so far (bounds the
    /// dense table). `false` if the id is already used; the map is then unchanged.
    pub(super) fn insert(&mut self, id: u64, idx: usize, count: usize) -> bool {
        let dense_ok = idx < NO_INDEX as usize;
        if (id as usize as u64) == id && (id as usize) < self.dense.len() {
            let slot = &mut self.dense[id as usize];
            if *slot != NO_INDEX {
                return false;
            }
            if dense_ok {
                *slot = idx as u32;
                return true;
            }
        }
        // Grow the dense table only while ids stay compact (at most ~2x the count).
        let bound = 2 * count as u64 + 1024;
        if dense_ok && id <= bound && !self.sparse.contains_key(&id) {
            let want = ((id as usize) + 1)
                .max(self.dense.len() * 2)
                .min(bound as usize + 1);
            self.dense.resize(want, NO_INDEX);
            self.dense[id as usize] = idx as u32;
            return true;
        }
        if self.get(id).is_some() {
            return false;
        }
        self.sparse.insert(id, idx);
        true
    }

    /// The vertex index of `id`, if declared.
    #[inline]
    pub(super) fn get(&self, id: u64) -> Option<usize> {
        if let Some(&v) = usize::try_from(id).ok().and_then(|i| self.dense.get(i)) {
            if v != NO_INDEX {
                return Some(v as usize);
            }
        }
        if self.sparse.is_empty() {
            None
        } else {
            self.sparse.get(&id).copied()
        }
    }

    /// Entries held in the dense table (for the tests: compact ids stay dense).
    #[cfg(test)]
    fn dense_len(&self) -> usize {
        self.dense.iter().filter(|&&v| v != NO_INDEX).count()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn idmap_dense_and_sparse_agree() {
        let mut m = IdMap::default();
        let ids = [0u64, 1, 5, 1_000_000_000_000, 7, 3, 2_000];
        for (i, &id) in ids.iter().enumerate() {
            assert!(m.insert(id, i, i), "insert {id}");
        }
        for (i, &id) in ids.iter().enumerate() {
            assert_eq!(m.get(id), Some(i), "id {id}");
            assert!(!m.insert(id, 99, 99), "duplicate {id} accepted");
            assert_eq!(m.get(id), Some(i), "id {id} changed by a refused duplicate");
        }
        assert_eq!(m.get(4), None);
        assert_eq!(m.get(u64::MAX), None);
    }

    #[test]
    fn idmap_compact_ids_stay_dense_huge_ones_go_sparse() {
        // 1-based sequential ids (what every writer produces): all in the table.
        let mut m = IdMap::default();
        for i in 0..10_000usize {
            assert!(m.insert(i as u64 + 1, i, i));
        }
        assert_eq!(m.dense_len(), 10_000);
        assert!(m.sparse.is_empty());
        assert_eq!(m.get(10_000), Some(9_999));
        assert_eq!(m.get(0), None);
        assert_eq!(m.get(10_001), None);
        // Ids far beyond twice the count: hashed, and the table does not grow to them.
        let mut m = IdMap::default();
        for (i, id) in [u64::MAX, 1 << 40, 1 << 33].into_iter().enumerate() {
            assert!(m.insert(id, i, i), "insert {id}");
        }
        assert_eq!(m.sparse.len(), 3);
        assert!(m.dense.len() < 2048, "dense table {} long", m.dense.len());
        assert_eq!(m.get(u64::MAX), Some(0));
        assert_eq!(m.get(1 << 33), Some(2));
    }

    #[test]
    fn idmap_aliases_share_an_index() {
        // An ATOM id is a second id of an existing vertex.
        let mut m = IdMap::default();
        assert!(m.insert(1, 0, 0));
        assert!(m.insert(2, 1, 1));
        assert!(m.insert(3, 0, 2), "alias of vertex 0");
        assert_eq!(m.get(3), m.get(1));
        assert!(!m.insert(3, 1, 2), "an alias id given twice");
    }
}
