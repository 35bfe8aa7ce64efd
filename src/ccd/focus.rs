//! The items of a search for overlapping pairs restricted to pairs with at least one flagged
//! item: the flagged ones, and the others that may meet them by an [`Occupancy`] grid.

use rayon::prelude::*;

use crate::ccd::broad::Aabb;
use crate::ccd::occupancy::Occupancy;

/// The items of a search restricted to pairs with at least one flagged item: the flagged
/// items (`near`, with their boxes) and the other items that may meet one of them (`far`, by
/// a coarse [`Occupancy`] grid of the near boxes). The pairs are those of `near` against
/// itself and against `far`: past a few bit tests per item, the cost follows the number of
/// flagged items.
#[derive(Clone, Debug)]
pub struct FocusSplit {
    /// The flagged items.
    pub near: Vec<u32>,
    /// Their boxes.
    pub near_boxes: Vec<Aabb>,
    /// The other items that may overlap a flagged one.
    pub far: Vec<u32>,
}

impl FocusSplit {
    /// Splits the items `0..count`: `flagged(i)`, box `item_box(i)` (made for the flagged
    /// ones). An unflagged item is far when `may_meet(grid, &prepared, i)` says it may meet the
    /// near boxes of `grid` (never false when it does); `prepare(grid)` is made once first.
    pub fn new<P: Sync>(
        count: u32,
        flagged: impl Fn(u32) -> bool + Sync,
        item_box: impl Fn(u32) -> Aabb + Sync,
        prepare: impl FnOnce(&Occupancy) -> P,
        may_meet: impl Fn(&Occupancy, &P, u32) -> bool + Sync,
    ) -> Self {
        let flags: Vec<bool> = (0..count).into_par_iter().map(&flagged).collect();
        let near: Vec<u32> = (0..count)
            .into_par_iter()
            .filter(|&i| flags[i as usize])
            .collect();
        let near_boxes: Vec<Aabb> = near.par_iter().map(|&i| item_box(i)).collect();
        let grid = Occupancy::new(&near_boxes);
        let prepared = prepare(&grid);
        let far = (0..count)
            .into_par_iter()
            .filter(|&i| !flags[i as usize] && may_meet(&grid, &prepared, i))
            .collect();
        Self {
            near,
            near_boxes,
            far,
        }
    }
}
