//! A coarse bit grid of the cells that a set of boxes touches: a cheap, conservative test of
//! whether another box may overlap one of them (never "no" when one does).
//!
//! A point's cell is `⌊(p − min) · scale⌋` clamped to the grid, which is monotone in each
//! coordinate even in floating point; so if two boxes share a point, the cell of that point
//! lies in both boxes' cell ranges, and a box marked its whole range.

use glam::DVec3;

use crate::ccd::broad::Aabb;

/// Cells per axis.
const CELLS: usize = 64;

/// The inclusive range of cells of a box, per axis.
type CellRange = [[usize; 3]; 2];

/// The cells of a regular grid over the boxes' bounds that hold part of some box.
#[derive(Clone, Debug)]
pub struct Occupancy {
    /// The union of the boxes.
    bounds: Aabb,
    /// Cells per unit length along each axis.
    scale: DVec3,
    /// One bit per cell, x fastest.
    bits: Vec<u64>,
}

impl Occupancy {
    /// The grid of the cells touched by `boxes`.
    pub fn new(boxes: &[Aabb]) -> Self {
        let bounds = boxes.iter().fold(Aabb::EMPTY, |u, b| u.union(b));
        let extent = (bounds.max - bounds.min).max(DVec3::splat(f64::MIN_POSITIVE));
        let mut grid = Self {
            bounds,
            scale: DVec3::splat(CELLS as f64) / extent,
            bits: vec![0; (CELLS * CELLS * CELLS).div_ceil(64)],
        };
        let ranges: Vec<CellRange> = boxes.iter().filter_map(|b| grid.cell_range(b)).collect();
        for range in ranges {
            for cell in cells(range) {
                grid.bits[cell / 64] |= 1 << (cell % 64);
            }
        }
        grid
    }

    /// Whether `b` may overlap one of the boxes (it certainly does not when this is false).
    pub fn may_overlap(&self, b: &Aabb) -> bool {
        self.cell_range(b)
            .is_some_and(|range| cells(range).any(|c| self.bits[c / 64] & (1 << (c % 64)) != 0))
    }

    /// The cells of `b`, if it meets the bounds at all.
    fn cell_range(&self, b: &Aabb) -> Option<CellRange> {
        if !b.overlaps(&self.bounds) {
            return None;
        }
        // Saturating casts: below the grid (and NaN) is cell 0.
        let cell = |p: DVec3| {
            ((p - self.bounds.min) * self.scale)
                .to_array()
                .map(|c| (c as usize).min(CELLS - 1))
        };
        Some([cell(b.min), cell(b.max)])
    }
}

/// The flat indices of the cells of `range`.
fn cells([lo, hi]: CellRange) -> impl Iterator<Item = usize> {
    (lo[2]..=hi[2]).flat_map(move |z| {
        (lo[1]..=hi[1]).flat_map(move |y| (lo[0]..=hi[0]).map(move |x| (z * CELLS + y) * CELLS + x))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cube(at: [f64; 3], size: f64) -> Aabb {
        let at = DVec3::from_array(at);
        Aabb {
            min: at,
            max: at + DVec3::splat(size),
        }
    }

    #[test]
    fn never_misses_an_overlap() {
        let marked = [
            cube([0.0, 0.0, 0.0], 0.01),
            cube([0.5, 0.9, 0.2], 0.1),
            cube([1.0, 1.0, 1.0], 0.0),
        ];
        let grid = Occupancy::new(&marked);
        let mut s = 7u64;
        let mut unit = || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (s >> 11) as f64 / (1u64 << 53) as f64 * 1.2 - 0.1
        };
        let mut rejected = 0;
        for _ in 0..20_000 {
            let q = cube([unit(), unit(), unit()], unit().abs() * 0.05);
            let overlaps = marked.iter().any(|m| m.overlaps(&q));
            let may = grid.may_overlap(&q);
            assert!(may || !overlaps, "{q:?}");
            rejected += usize::from(!may);
        }
        assert!(rejected > 15_000, "{rejected}");
        // Touching at a corner counts.
        assert!(grid.may_overlap(&cube([1.0, 1.0, 1.0], 3.0)));
        assert!(grid.may_overlap(&cube([-1.0, -1.0, -1.0], 1.0)));
        assert!(!Occupancy::new(&[]).may_overlap(&cube([0.0; 3], 1.0)));
    }
}
