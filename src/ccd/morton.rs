//! Morton order: a cubic grid numbering its cells along a Z-order curve, and a radix sort of
//! items by their cells' numbers, so that items near each other in space end up (mostly) near
//! each other in the order.

use glam::Vec3A;
use rayon::prelude::*;

use crate::ccd::broad::Aabb;

/// Bits of the Morton code per axis.
const MORTON_BITS: u32 = 10;

/// Bits sorted per pass of the radix sort of the Morton codes (three passes).
const RADIX_BITS: u32 = 10;

/// A cubic grid of `2^10` cells per axis over a box, numbering its cells along a Morton
/// curve (nearby cells get nearby numbers, mostly).
#[derive(Clone, Copy, Debug)]
pub struct MortonGrid {
    origin: Vec3A,
    scale: f32,
}

impl MortonGrid {
    /// The grid over `bounds` (its longest side split in `2^10`).
    pub fn new(bounds: &Aabb) -> Self {
        let cells = f64::from(1u32 << MORTON_BITS);
        let extent = (bounds.max - bounds.min).max_element();
        Self {
            origin: bounds.min.as_vec3a(),
            scale: (cells / extent.max(f64::MIN_POSITIVE)) as f32,
        }
    }

    /// The Morton code (`3 × MORTON_BITS` bits) of the cell of `p`; points outside the grid
    /// (and NaN) go to an edge cell.
    #[inline]
    pub fn code(&self, p: Vec3A) -> u32 {
        // Saturating casts: below the grid (and NaN) is cell 0.
        let cell = ((p - self.origin) * self.scale)
            .to_array()
            .map(|c| c as u32);
        morton_code(cell)
    }
}

/// The indices of `codes` (Morton codes) in the order of their codes, ties by index.
pub fn order_by_code(codes: impl IndexedParallelIterator<Item = u32>) -> Vec<u32> {
    let keys: Vec<u64> = codes
        .enumerate()
        .map(|(i, code)| (u64::from(code) << 32) | i as u64)
        .collect();
    radix_sort(keys, 3 * MORTON_BITS)
        .into_iter()
        .map(|key| key as u32)
        .collect()
}

/// `keys` sorted by their high 32 bits, of which only the low `bits` may be set; ties keep
/// their order (a least-significant-digit radix sort, each pass moving whole keys).
fn radix_sort(mut keys: Vec<u64>, bits: u32) -> Vec<u64> {
    let mut next = vec![0u64; keys.len()];
    let digit_mask = (1u64 << RADIX_BITS) - 1;
    for shift in (32..32 + bits).step_by(RADIX_BITS as usize) {
        let digit = |key: u64| ((key >> shift) & digit_mask) as usize;
        let mut starts = vec![0usize; 1 << RADIX_BITS];
        for &key in &keys {
            starts[digit(key)] += 1;
        }
        let mut sum = 0;
        for s in &mut starts {
            (*s, sum) = (sum, sum + *s);
        }
        for &key in &keys {
            let d = digit(key);
            next[starts[d]] = key;
            starts[d] += 1;
        }
        std::mem::swap(&mut keys, &mut next);
    }
    keys
}

/// The Morton code of a cell (each coordinate clamped to [`MORTON_BITS`] bits).
fn morton_code(cell: [u32; 3]) -> u32 {
    let max = (1 << MORTON_BITS) - 1;
    let [x, y, z] = cell.map(|c| spread_bits(c.min(max)));
    (x << 2) | (y << 1) | z
}

/// The 10 low bits of `v` moved to every third bit.
fn spread_bits(v: u32) -> u32 {
    let v = (v | (v << 16)) & 0x0300_00ff;
    let v = (v | (v << 8)) & 0x0300_f00f;
    let v = (v | (v << 4)) & 0x030c_30c3;
    (v | (v << 2)) & 0x0924_9249
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn order_by_code_sorts_stably() {
        let codes = vec![5u32, 1, 5, 0, (1 << 30) - 1, 1, 1024, 3];
        let order = order_by_code(codes.clone().into_par_iter());
        let mut expected: Vec<u32> = (0..codes.len() as u32).collect();
        expected.sort_by_key(|&i| (codes[i as usize], i));
        assert_eq!(order, expected);
    }

    #[test]
    fn nearby_points_share_high_bits() {
        let grid = MortonGrid::new(&Aabb {
            min: glam::DVec3::ZERO,
            max: glam::DVec3::ONE,
        });
        let a = grid.code(Vec3A::splat(0.1));
        assert_eq!(a, grid.code(Vec3A::splat(0.1001)));
        assert_eq!(grid.code(Vec3A::splat(-5.0)), 0);
        assert_eq!(grid.code(Vec3A::splat(f32::NAN)), 0);
        assert_eq!(grid.code(Vec3A::splat(7.0)), (1 << 30) - 1);
    }
}
