//! A coarse bit grid of the cells that a set of boxes touches: a cheap, conservative test of
//! whether another box may overlap one of them (never "no" when one does).
//!
//! A point's [`Cell`] per axis is 0 below the grid, `CELLS + 1` above it (exact comparisons
//! with the bounds), and `1 + ⌊(p − min) · scale⌋` (clamped) inside, which is monotone in
//! each coordinate even in floating point. So a box's cell range is that of its corners
//! (and a triangle's, the minima and maxima of its corners' cells), and if two boxes share a
//! point, the cell of that point, inside the grid, lies in both ranges: a marked box marked
//! it.

use glam::DVec3;

use crate::ccd::broad::Aabb;

/// Cells per axis.
const CELLS: usize = 64;

/// The cell of a point above the grid along an axis (below it: 0).
pub const CELLS_ABOVE: u8 = CELLS as u8 + 1;

/// A point's cell along each axis: 0 below the grid, `1..=CELLS` inside, `CELLS + 1` above.
pub type Cell = [u8; 3];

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
        Self::over(bounds, boxes)
    }

    /// The grid over `bounds`, which must hold every box of `boxes`, of the cells they touch.
    /// Grids over the same bounds give every point the same [`Cell`], so cells found once
    /// serve for all of them.
    pub fn over(bounds: Aabb, boxes: &[Aabb]) -> Self {
        let extent = (bounds.max - bounds.min).max(DVec3::splat(f64::MIN_POSITIVE));
        let mut grid = Self {
            bounds,
            scale: DVec3::splat(CELLS as f64) / extent,
            bits: vec![0; (CELLS * CELLS * CELLS).div_ceil(64)],
        };
        let ranges: Vec<_> = boxes
            .iter()
            .map(|b| (grid.cell_of(b.min), grid.cell_of(b.max)))
            .collect();
        for (lo, hi) in ranges {
            any_row(lo, hi, |row, mask| {
                grid.bits[row] |= mask;
                false
            });
        }
        grid
    }

    /// The cell of `p` (NaN counts as inside: the answers stay conservative).
    #[inline]
    pub fn cell_of(&self, p: DVec3) -> Cell {
        let offset = ((p - self.bounds.min) * self.scale).to_array();
        let axis = |k: usize| {
            // Clamped first (NaN and a rounded-down negative to 0), so the cast is a plain
            // truncation, and chosen without branches.
            let inside = 1 + offset[k].max(0.0).min((CELLS - 1) as f64) as u8;
            let below = p[k] < self.bounds.min[k];
            let above = p[k] > self.bounds.max[k];
            let cell = if above { CELLS as u8 + 1 } else { inside };
            if below { 0 } else { cell }
        };
        [axis(0), axis(1), axis(2)]
    }

    /// Whether `b` may overlap one of the boxes (it certainly does not when this is false).
    pub fn may_overlap(&self, b: &Aabb) -> bool {
        self.may_overlap_cells(self.cell_of(b.min), self.cell_of(b.max))
    }

    /// Whether the box of points lying in the cells `cells` may overlap one of the boxes
    /// (its cell range is theirs: the cell map is monotone).
    #[inline]
    pub fn may_overlap_points(&self, cells: &[Cell]) -> bool {
        let (mut lo, mut hi) = ([u8::MAX; 3], [0; 3]);
        for cell in cells {
            for k in 0..3 {
                lo[k] = lo[k].min(cell[k]);
                hi[k] = hi[k].max(cell[k]);
            }
        }
        self.may_overlap_cells(lo, hi)
    }

    /// Whether a box whose corners lie in the cells `lo` and `hi` may overlap one of the boxes.
    #[inline]
    pub fn may_overlap_cells(&self, lo: Cell, hi: Cell) -> bool {
        any_row(lo, hi, |row, mask| self.bits[row] & mask != 0)
    }
}

/// Whether `f` holds for one of the grid rows (runs of cells along x, one word of bits each)
/// crossed by the cells from `lo` to `hi`, clamped to the grid (none when the range misses
/// it), given the row's index and the mask of the range's cells in it, stopping at the
/// first. The same cells as `any_cell` (kept for the tests), a row at a time.
#[inline(always)]
fn any_row(lo: Cell, hi: Cell, mut f: impl FnMut(usize, u64) -> bool) -> bool {
    const _: () = assert!(CELLS == 64, "a row of cells is one word");
    if (0..3).any(|k| hi[k] == 0 || lo[k] as usize == CELLS + 1 || lo[k] > hi[k]) {
        return false;
    }
    let inside = |c: u8| (c.clamp(1, CELLS as u8) - 1) as usize;
    let (lo, hi) = (lo.map(inside), hi.map(inside));
    // Bits lo[0]..=hi[0] of a row.
    let mask = (u64::MAX >> (63 - hi[0])) & (u64::MAX << lo[0]);
    for z in lo[2]..=hi[2] {
        for y in lo[1]..=hi[1] {
            if f(z * CELLS + y, mask) {
                return true;
            }
        }
    }
    false
}

/// Whether `f` holds for one of the grid cells (flat indices) from `lo` to `hi`, clamped to
/// the grid (none when the range misses it), stopping at the first.
#[cfg(test)]
fn any_cell(lo: Cell, hi: Cell, mut f: impl FnMut(usize) -> bool) -> bool {
    if (0..3).any(|k| hi[k] == 0 || lo[k] as usize == CELLS + 1 || lo[k] > hi[k]) {
        return false;
    }
    let inside = |c: u8| (c.clamp(1, CELLS as u8) - 1) as usize;
    let (lo, hi) = (lo.map(inside), hi.map(inside));
    for z in lo[2]..=hi[2] {
        for y in lo[1]..=hi[1] {
            for x in lo[0]..=hi[0] {
                if f((z * CELLS + y) * CELLS + x) {
                    return true;
                }
            }
        }
    }
    false
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_rng::Lcg;

    fn cube(at: [f64; 3], size: f64) -> Aabb {
        let at = DVec3::from_array(at);
        Aabb {
            min: at,
            max: at + DVec3::splat(size),
        }
    }

    #[test]
    fn rows_hold_the_same_cells_as_single_cells() {
        let mut rng = Lcg(11);
        let mut cell = || rng.below(CELLS as u64 + 2) as u8;
        for _ in 0..2_000 {
            let lo = [cell(), cell(), cell()];
            let hi = [cell(), cell(), cell()];
            let mut single = vec![0u64; CELLS * CELLS];
            let some = any_cell(lo, hi, |c| {
                single[c / 64] |= 1 << (c % 64);
                false
            });
            let mut rows = vec![0u64; CELLS * CELLS];
            let any = any_row(lo, hi, |row, mask| {
                rows[row] |= mask;
                false
            });
            assert!(!some && !any);
            assert_eq!(single, rows, "{lo:?} {hi:?}");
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
        let mut rng = Lcg(7);
        let mut unit = || rng.unit() * 1.2 - 0.1;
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
        // Beyond the grid on one side along an axis: never.
        assert!(!grid.may_overlap(&cube([1.5, 0.0, 0.0], 1.0)));
        assert!(!grid.may_overlap(&cube([0.0, -2.0, 0.0], 1.0)));
    }
}
