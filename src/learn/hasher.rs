//! A fast, fixed hash for maps and sets keyed by friq's own numbers (snapped indices, the bits
//! of rule positions). A hash only decides where a key sits in the table, which shows in
//! iteration order alone; the collections using it are only looked up, never iterated, so any
//! hash gives the same results. This one costs a few cycles per key instead of SipHash's
//! rounds, and has no per-process random keys.

/// [`KeyHasher`] for hash maps and sets.
pub(crate) type BuildKeyHasher = std::hash::BuildHasherDefault<KeyHasher>;

/// A multiply-rotate hash over the words of a key, mixed once at the end so that the low bits
/// the table indexes by depend on every word.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct KeyHasher(u64);

impl KeyHasher {
    const K: u64 = 0x9e37_79b9_7f4a_7c15;

    #[inline]
    fn add(&mut self, word: u64) {
        self.0 = (self.0.rotate_left(5) ^ word).wrapping_mul(Self::K);
    }
}

impl std::hash::Hasher for KeyHasher {
    #[inline]
    fn write(&mut self, bytes: &[u8]) {
        let mut words = bytes.chunks_exact(8);
        for w in &mut words {
            self.add(u64::from_le_bytes(w.try_into().expect("8 bytes")));
        }
        let rest = words.remainder();
        if !rest.is_empty() {
            let mut last = [0u8; 8];
            last[..rest.len()].copy_from_slice(rest);
            self.add(u64::from_le_bytes(last) ^ ((rest.len() as u64) << 59));
        }
    }

    #[inline]
    fn write_u64(&mut self, n: u64) {
        self.add(n);
    }

    #[inline]
    fn write_usize(&mut self, n: usize) {
        self.add(n as u64);
    }

    #[inline]
    fn finish(&self) -> u64 {
        let h = self.0;
        (h ^ (h >> 32)).wrapping_mul(Self::K) ^ (h >> 29)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::hash::BuildHasher;

    #[test]
    fn small_keys_spread_over_the_low_bits() {
        // Snapped keys as the cache makes them: a few small universe indices.
        let build = BuildKeyHasher::default();
        let mut buckets = std::collections::HashSet::new();
        for a in 0..10usize {
            for b in 0..10usize {
                for c in 0..10usize {
                    let key: Box<[usize]> = vec![500 + a, 480 + b, 510 - c, 3].into();
                    buckets.insert(build.hash_one(&key) & 1023);
                }
            }
        }
        // 1000 keys into 1024 buckets: a uniform hash fills about 632.
        assert!(buckets.len() > 550, "{} buckets", buckets.len());
        let same: Box<[usize]> = vec![1, 2].into();
        assert_eq!(build.hash_one(&same), build.hash_one(same.clone()));
        assert_ne!(
            build.hash_one(&[1usize, 2][..]),
            build.hash_one(&[2usize, 1][..])
        );
    }
}
