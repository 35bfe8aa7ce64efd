//! Sorting integer keys of a known width: a least-significant-digit radix sort that reads its
//! input from several chunks (the per-task lists of a parallel search) without joining them
//! first.

/// Widest digit of one pass, in bits (a table of `2^12` counts).
const MAX_DIGIT_BITS: u32 = 12;

/// The keys of every chunk, sorted; every key must be below `2^bits`. Passes in which every
/// key has the same digit are skipped.
pub fn sort_chunks(chunks: &[Vec<u64>], bits: u32) -> Vec<u64> {
    let total = chunks.iter().map(Vec::len).sum();
    let passes = bits.div_ceil(MAX_DIGIT_BITS).max(1);
    let width = bits.div_ceil(passes).max(1);
    let mut keys = Vec::with_capacity(total);
    let mut next = vec![0u64; total];
    let mut sorted_into_keys = false;
    for pass in 0..passes {
        let digit = Digit {
            shift: pass * width,
            mask: (1 << width) - 1,
        };
        if !sorted_into_keys {
            // The first pass that moves anything scatters from the chunks.
            let source = || chunks.iter().flatten().copied();
            if let Some(starts) = digit.starts(source(), total) {
                digit.scatter(source(), starts, &mut next);
                keys = std::mem::take(&mut next);
                next = vec![0u64; total];
                sorted_into_keys = true;
            }
            continue;
        }
        if let Some(starts) = digit.starts(keys.iter().copied(), total) {
            digit.scatter(keys.iter().copied(), starts, &mut next);
            std::mem::swap(&mut keys, &mut next);
        }
    }
    if !sorted_into_keys {
        // Every key alike on every digit: the order is already sorted.
        keys.extend(chunks.iter().flatten());
    }
    keys
}

/// One digit of the keys: `(key >> shift) & mask`.
#[derive(Clone, Copy, Debug)]
struct Digit {
    shift: u32,
    mask: u64,
}

impl Digit {
    /// The digit of `key`.
    #[inline]
    fn of(&self, key: u64) -> usize {
        ((key >> self.shift) & self.mask) as usize
    }

    /// Where each digit's run starts in the output, or `None` when all `total` keys share one
    /// digit (the pass would not move them).
    fn starts(&self, keys: impl Iterator<Item = u64>, total: usize) -> Option<Vec<usize>> {
        let mut counts = vec![0usize; self.mask as usize + 1];
        for key in keys {
            counts[self.of(key)] += 1;
        }
        if counts.contains(&total) {
            return None;
        }
        let mut sum = 0;
        for c in &mut counts {
            (*c, sum) = (sum, sum + *c);
        }
        Some(counts)
    }

    /// Moves `keys` into `out` by digit, keeping the order of equal digits.
    fn scatter(&self, keys: impl Iterator<Item = u64>, mut starts: Vec<usize>, out: &mut [u64]) {
        for key in keys {
            let slot = &mut starts[self.of(key)];
            out[*slot] = key;
            *slot += 1;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_rng::Lcg;

    #[test]
    fn sorts_like_the_standard_sort() {
        let mut rng = Lcg(11);
        let mut next = |bits: u32| (rng.next_u64() >> 20) & ((1u64 << bits) - 1);
        for bits in [1, 5, 12, 13, 33, 36, 44] {
            let chunks: Vec<Vec<u64>> = (0..5)
                .map(|c| (0..c * 300).map(|_| next(bits)).collect())
                .collect();
            let mut expected = chunks.concat();
            expected.sort_unstable();
            assert_eq!(sort_chunks(&chunks, bits), expected, "{bits} bits");
        }
        // Keys differing only in a high digit; all keys equal; no key.
        let chunks = vec![vec![5 << 30, 5, 1 << 30], vec![5]];
        assert_eq!(sort_chunks(&chunks, 33), vec![5, 5, 1 << 30, 5 << 30]);
        assert_eq!(sort_chunks(&[vec![7, 7], vec![7]], 3), vec![7, 7, 7]);
        assert!(sort_chunks(&[], 20).is_empty());
    }
}
